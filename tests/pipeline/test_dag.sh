#!/usr/bin/env bash
# Pipeline test 5: the DAG, through the project's Makefile (SCALE=tiny, a scratch
# DATA_ROOT, BUILD = the build folder under test). `make specimens` builds the four artifacts; a
# second make runs no stage; touched parameter files (contents unchanged) or an edited comment
# rerun nothing (stages depend on stamps of the values they read: Makefile, fragsim-params); an
# edited value reruns exactly the stages that read it and everything downstream; `make -j2` from clean gives the same artifacts; a make killed during a
# bond resumes with only what is missing. (The dry-run `make -n` is test_make_dryrun.sh.)
# Usage: test_dag.sh STAGE_BIN_DIR SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" dag "$@"
source "$(dirname "${BASH_SOURCE[0]}")/make_lib.sh"

ALL="bond bar,bond sphere,pack bar,pack sphere"
BONDS="bond bar,bond sphere"

make_from_clean specimens "$TMP/make1.log"
cmds=$(stage_cmds "$TMP/make1.log")
expect "it ran the four stage commands ($cmds)" [ "$cmds" = "$ALL" ]
expect "the four artifacts exist: $(listing "$DATA" | tr -d '\n')" \
  bash -c 'for a in agglomerate_sphere specimen_sphere agglomerate_bar specimen_bar; do [ -f "$1/$a.h5" ] || exit 1; done' _ "$DATA"
py_quiet "all four artifacts valid (schema, units, provenance, content hash, sidecar)" valid \
  "$DATA/agglomerate_sphere.h5" "$DATA/specimen_sphere.h5" "$DATA/agglomerate_bar.h5" "$DATA/specimen_bar.h5"
py_check inputs "$DATA/specimen_sphere.h5" "$DATA/agglomerate_sphere.h5"
py_check inputs "$DATA/specimen_bar.h5" "$DATA/agglomerate_bar.h5"
mkdir -p "$TMP/serial"
cp -p "$DATA"/*.h5 "$TMP/serial/"

echo "-- make specimens again (after touching params/scale/smoke.toml, no prerequisite at SCALE=tiny):"
echo "   nothing to do for the stages"
before=$(snapshot)
bump "$W/params/scale/smoke.toml"
rc=0
mk specimens > "$TMP/make2.log" 2>&1 || rc=$?
cmds=$(stage_cmds "$TMP/make2.log")
expect "exits 0 (got $rc) and runs no stage command (ran: '$cmds')" [ $rc = 0 -a -z "$cmds" ]
after=$(snapshot)
expect "no artifact rewritten (rewritten: '$(rebuilt "$before" "$after")')" [ "$before" = "$after" ]

# make_case WHAT EXPECTED_COMMANDS EXPECTED_REBUILT: make specimens after a change, compare.
make_case() {
  local what=$1 want_cmds=$2 want_rebuilt=$3 rc=0
  echo "-- $what, make specimens"
  mk specimens > "$TMP/touch.log" 2>&1 || rc=$?
  cmds=$(stage_cmds "$TMP/touch.log")
  after=$(snapshot)
  expect "exits 0 (got $rc)" [ $rc = 0 ]
  expect "ran exactly '$want_cmds' (ran: '$cmds')" [ "$cmds" = "$want_cmds" ]
  expect "rewrote exactly '$want_rebuilt' (rewrote: '$(rebuilt "$before" "$after")')" \
    [ "$(rebuilt "$before" "$after")" = "$want_rebuilt" ]
}
cp -rp "$W/params" "$TMP/params.orig"
before=$(snapshot)
bump "$W"/params/*.toml "$W/params/scale/tiny.toml"
make_case "touch every parameter file (contents unchanged)" "" ""
# edit_case FILE SED_EXPR WHAT EXPECTED_COMMANDS EXPECTED_REBUILT: edit FILE in the work tree, then make_case.
edit_case() {
  before=$(snapshot)
  edit "$W/$1" "$2"
  make_case "$3" "$4" "$5"
}
FOUR=agglomerate_sphere,specimen_sphere,agglomerate_bar,specimen_bar
edit_case params/packing.toml 's/^\[gas\]/[gas]  # an edited comment/' "edit a comment in params/packing.toml" "" ""
edit_case params/bonding.toml 's/^max_length_factor = 1.4 /max_length_factor = 1.45 /' \
  "edit bonding.delaunay.max_length_factor" "$BONDS" specimen_sphere,specimen_bar
edit_case params/bonding.toml 's/^threshold_seed = 102/threshold_seed = 103/' \
  "edit bonding.bar.threshold_seed (the sphere's bond does not read it)" "bond bar" specimen_bar
edit_case params/beams.toml 's/^strain_scale = 0.02 /strain_scale = 0.021 /' \
  "edit beams.thresholds.strain_scale (pack does not read beams.toml)" "$BONDS" specimen_sphere,specimen_bar
edit_case params/packing.toml 's/^acceleration_m_s2 = 2.0e4/acceleration_m_s2 = 2.1e4/' \
  "edit packing.compaction.acceleration_m_s2" "$ALL" "$FOUR"
edit_case params/packing.toml 's/^seed = 12/seed = 13/' "edit packing.bar.seed" "bond bar,pack bar" agglomerate_bar,specimen_bar
edit_case params/particles.toml 's/^viscous_tangential_1_s = 0.05/viscous_tangential_1_s = 0.06/' \
  "edit particles.contacts.viscous_tangential_1_s" "$ALL" "$FOUR"
edit_case params/scale/tiny.toml 's/^gas.steps = 1000/gas.steps = 1100/' "edit the tiny scale's packing.gas.steps" "$ALL" "$FOUR"
rm -rf "$W/params" && cp -rp "$TMP/params.orig" "$W/params"  # the parameters the serial make used

echo "-- make -j2 specimens from clean"
rm -rf "$W/data"
rc=0
mk -j2 specimens > "$TMP/makej2.log" 2>&1 || rc=$?
cmds=$(stage_cmds "$TMP/makej2.log")
expect "exits 0 (got $rc) after the four stage commands ($cmds)" [ $rc = 0 -a "$cmds" = "$ALL" ]
for a in "${ARTIFACTS[@]}"; do
  if [ -f "$DATA/$a.h5" ]; then
    py_quiet "$a.h5 from make -j2 is bit-identical to the serial make's (but for created_utc)" same \
      "$TMP/serial/$a.h5" "$DATA/$a.h5"
  else
    echo "  FAIL: make -j2 did not make $a.h5"
    FAILS=$((FAILS + 1))
  fi
done
expect "no temporary left: $(listing "$DATA")" bash -c '! ls "$1" | grep -q "\.tmp\."' _ "$DATA"

echo "-- a make killed (SIGTERM to its process group) while bond runs, then make again"
rm -rf "$W/data"
# setsid: make leads its own process group (this shell has no job control, so the child is no
# group leader and setsid execs make in place: $! is make's pid and the group's id).
setsid make -C "$W" --no-print-directory BUILD="$BUILD" SCALE=tiny DATA_ROOT="$W/data" JOBS=1 THREADS=1 \
  specimens > "$TMP/make_killed.log" 2>&1 &
MPID=$!
MAKE_PGID=$MPID  # for lib.sh's cleanup, until it is reaped
seen=0
for _ in $(seq 3000); do  # up to ~60 s
  if pgrep -g "$MPID" -f 'fragsim-bond --params' > /dev/null; then seen=1; break; fi
  ps -o stat= -p "$MPID" | grep -q '^[^Z]' || break  # make ended (or is a zombie)
  sleep 0.02
done
expect "caught a bond running under make" [ $seen = 1 ]
kill -TERM -- "-$MPID" 2> /dev/null || true
rc=0
wait "$MPID" 2> /dev/null || rc=$?
MAKE_PGID=""
running=$(stage_cmds "$TMP/make_killed.log")
echo "     make exited $rc after starting: '$running'; left: $(listing "$DATA")"
expect "make did not finish (exit $rc != 0)" [ $rc != 0 ]
expect "agglomerate_sphere.h5 exists, specimen_sphere.h5 and the bar's artifacts do not" \
  bash -c '[ -f "$1/agglomerate_sphere.h5" ] && [ ! -e "$1/specimen_sphere.h5" ] && [ ! -e "$1/agglomerate_bar.h5" ] && [ ! -e "$1/specimen_bar.h5" ]' _ "$DATA"
tmps=$(cd "$DATA" && ls | grep '\.tmp\.' || true)
echo "     info: temporaries left by the killed bond: '${tmps}'"
before=$(snapshot)
rc=0
mk specimens > "$TMP/make_resume.log" 2>&1 || rc=$?
cmds=$(stage_cmds "$TMP/make_resume.log")
after=$(snapshot)
expect "the next make exits 0 (got $rc)" [ $rc = 0 ]
expect "and runs only what is missing: 'bond bar,bond sphere,pack bar' (ran: '$cmds')" \
  [ "$cmds" = "bond bar,bond sphere,pack bar" ]
expect "agglomerate_sphere.h5 kept (rewrote: '$(rebuilt "$before" "$after")')" \
  [ "$(rebuilt "$before" "$after")" = "specimen_sphere,agglomerate_bar,specimen_bar" ]
py_quiet "all four artifacts valid after the resume" valid \
  "$DATA/agglomerate_sphere.h5" "$DATA/specimen_sphere.h5" "$DATA/agglomerate_bar.h5" "$DATA/specimen_bar.h5"

finish
