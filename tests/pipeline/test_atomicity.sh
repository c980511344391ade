#!/usr/bin/env bash
# Pipeline test 3: atomic artifacts. A stage killed (SIGKILL, SIGTERM) while it computes
# or while it writes never leaves its target (at most a *.tmp.<pid>), and never damages a target
# that was already there; a stage that fails leaves no target and no temporary.
# Usage: test_atomicity.sh STAGE_BIN_DIR SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" atomicity "$@"

# A long compute phase: the tiny sphere with 10^7 gas steps (~15 min), killed after 1 s.
sed 's/^gas.steps = .*/gas.steps = 10000000/' "$TINY" > "$TMP/long.toml"
# A long write phase: 300 000 spheres and no steps, ~24 MB written in ~0.3 s.
scale_overlay "$TMP/big.toml" packing.gas.steps=0 packing.compaction.min_steps=0 packing.compaction.max_steps=1 \
  packing.sphere.count=300000

# An existing, complete target to protect (made at the tiny scale).
check "tiny pack for the reference target" quiet run_pack sphere "$TMP/old.h5"
rm -f "$TMP/old.xmf"

# start_pack SCALE DIR: starts the pack stage itself (no timeout wrapper, so that the signal
# reaches the stage) in the background, writing DIR/agglomerate_sphere.h5; sets PID.
start_pack() {
  mkdir -p "$2"
  "$STAGES/fragsim-pack" "${PACK_PARAMS[@]}" --scale "$1" --threads 1 --specimen sphere \
    -o "$2/agglomerate_sphere.h5" 2> "$2.log" &
  PID=$!
}
# wait_status PID: sets RC to its exit status, without tripping set -e.
wait_status() { RC=0; wait "$1" 2> /dev/null || RC=$?; }

# wait_for_partial_temporary DIR: returns once DIR/agglomerate_sphere.h5.tmp.* holds more than
# 1 MiB (datasets half written: the final file has ~24 MB), or the stage ended. Busy-waits with
# shell builtins until the temporary appears (it lives ~0.3 s), then polls its size.
wait_for_partial_temporary() {
  while kill -0 $PID 2> /dev/null && ! compgen -G "$1/agglomerate_sphere.h5.tmp.*" > /dev/null; do :; done
  while kill -0 $PID 2> /dev/null && compgen -G "$1/agglomerate_sphere.h5.tmp.*" > /dev/null &&
    [ -z "$(find "$1" -name 'agglomerate_sphere.h5.tmp.*' -size +1M)" ]; do :; done
}

for sig in KILL TERM; do
  num=$(kill -l $sig)
  echo "-- SIG$sig during the compute phase (after 1 s)"
  d=$TMP/compute_$sig
  start_pack "$TMP/long.toml" "$d"
  sleep 1
  alive=0
  kill -0 $PID 2> /dev/null && alive=1
  expect "the stage is still running after 1 s" [ $alive = 1 ]
  kill -$sig $PID 2> /dev/null || true
  wait_status $PID; rc=$RC
  expect "killed by SIG$sig (exit $rc, want $((128 + num)))" [ "$rc" = $((128 + num)) ]
  left=$(listing "$d")
  echo "     left in the folder: '${left}'"
  expect "no target agglomerate_sphere.h5 (nor sidecar)" \
    [ ! -e "$d/agglomerate_sphere.h5" -a ! -e "$d/agglomerate_sphere.xmf" ]
  expect "nothing but *.tmp.* files" bash -c '! ls "$1" | grep -v "\.tmp\.[0-9]*$" | grep -q .' _ "$d"

  echo "-- SIG$sig during the write phase (as soon as the temporary appears), over an existing target"
  for attempt in 1 2 3; do
    d=$TMP/write_${sig}_$attempt
    mkdir -p "$d"
    cp -p "$TMP/old.h5" "$d/agglomerate_sphere.h5"
    start_pack "$TMP/big.toml" "$d"
    wait_for_partial_temporary "$d"
    kill -$sig $PID 2> /dev/null || true
    wait_status $PID; rc=$RC
    tmp_left=$(compgen -G "$d/agglomerate_sphere.h5.tmp.*" || true)
    if [ -n "$tmp_left" ]; then break; fi
    echo "     (attempt $attempt: the temporary was already renamed when SIG$sig landed, exit $rc; again)"
  done
  echo "     exit $rc; left in the folder: '$(listing "$d")'"
  expect "the signal landed while the temporary existed (exit $rc, want $((128 + num)))" \
    [ -n "$tmp_left" -a "$rc" = $((128 + num)) ]
  expect "the existing target is byte-identical to before (not replaced by a partial file)" \
    cmp -s "$TMP/old.h5" "$d/agglomerate_sphere.h5"
  if [ -n "$tmp_left" ]; then
    echo "     info: SIG$sig leaves the temporary $(basename "$tmp_left") ($(stat -c %s "$tmp_left") bytes):" \
      "no signal handler removes it (docs/artifacts.md section 4 allows this)"
  fi
done

echo "-- SIGKILL during the write phase with no previous target: no target appears"
d=$TMP/write_fresh
start_pack "$TMP/big.toml" "$d"
wait_for_partial_temporary "$d"
kill -KILL $PID 2> /dev/null || true
wait_status $PID; rc=$RC
echo "     exit $rc; left in the folder: '$(listing "$d")'"
if compgen -G "$d/agglomerate_sphere.h5.tmp.*" > /dev/null; then
  expect "no target while the temporary exists" [ ! -e "$d/agglomerate_sphere.h5" ]
else
  # killed after the rename (in the sidecar write): then the target must be complete
  echo "     info: the kill landed after the rename; checking the target is complete"
  py_check valid "$d/agglomerate_sphere.h5"
fi

echo "-- a stage that fails leaves no target and no temporary"
d=$TMP/fail
mkdir -p "$d"
head -c 20000 "$TMP/old.h5" > "$d/truncated.h5"
rc=0
run_bond sphere "$d/truncated.h5" "$d/specimen_sphere.h5" 2> "$d.log" || rc=$?
expect "bond on a truncated agglomerate exits 1 (got $rc)" [ $rc = 1 ]
expect "no specimen_sphere.h5, no temporary, no sidecar: '$(listing "$d")'" [ "$(listing "$d")" = "truncated.h5 " ]
cp -p "$TMP/old.h5" "$d/specimen_sphere.h5"
rc=0
run_bond sphere "$d/truncated.h5" "$d/specimen_sphere.h5" 2> "$d.log" || rc=$?
expect "over an existing target, it exits 1 (got $rc)" [ $rc = 1 ]
expect "and leaves that target byte-identical" cmp -s "$TMP/old.h5" "$d/specimen_sphere.h5"

echo "-- a failure after the temporary was written (rename onto a folder) removes the temporary"
d=$TMP/fail_rename
mkdir -p "$d/agglomerate_sphere.h5"
rc=0
run_pack sphere "$d/agglomerate_sphere.h5" 2> "$d.log" || rc=$?
grep 'error' "$d.log" | sed 's/^/     /' || true
expect "pack -o <a folder> exits 1 (got $rc)" [ $rc = 1 ]
expect "its stderr names the target" grep -q "$d/agglomerate_sphere.h5" "$d.log"
expect "no temporary left, the folder untouched: '$(listing "$d")'" [ "$(listing "$d")" = "agglomerate_sphere.h5 " ]

finish
