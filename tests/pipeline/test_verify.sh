#!/usr/bin/env bash
# Pipeline test: fragsim-verify on a pack -> bond chain at the tiny scale, made in
# the scratch folder with relative paths (as make records them). Checks: the intact chain passes
# (from its folder, and from elsewhere with --root; one artifact checked once however many
# consumers read it); each of these fails (exit 1) with a message naming the bad file:
# an upstream artifact replaced by another valid artifact (a rebuild after its consumer), a
# truncated file, a missing input, a dataset modified in place (h5py), in an input and in the
# artifact given; a chain that mixes code versions passes with a warning; a bad command line
# exits 2.
# Usage: test_verify.sh STAGE_BIN_DIR SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" verify "$@"

VERIFY=$STAGES/fragsim-verify
[ -x "$VERIFY" ] || { echo "FAIL: $TEST_NAME: no executable $VERIFY"; exit 1; }

D=$TMP/chain
mkdir -p "$D/data"
echo "-- pack + bond (tiny), sphere and bar, paths relative to $D"
(
  cd "$D"
  for shape in sphere bar; do
    quiet run_pack "$shape" "data/agglomerate_$shape.h5" &&
      quiet run_bond "$shape" "data/agglomerate_$shape.h5" "data/specimen_$shape.h5"
  done
) > "$TMP/stages.log" 2>&1 || {
  cat "$TMP/stages.log"
  echo "FAIL: $TEST_NAME: the stages that make the chain failed"
  exit 1
}
expect "the specimen records its agglomerate by a relative path" \
  "$PY" -c "import h5py, sys; i = h5py.File(sys.argv[1], 'r')['provenance'].attrs['inputs']; sys.exit(i.split()[1] != 'data/agglomerate_sphere.h5')" \
  "$D/data/specimen_sphere.h5"

# verify_in DIR ARGS...: runs fragsim-verify in DIR; stdout+stderr in $TMP/v.log, exit code in $RC.
verify_in() {
  local dir=$1
  shift
  RC=0
  (cd "$dir" && "$VERIFY" "$@") > "$TMP/v.log" 2>&1 || RC=$?
}
# count PATTERN: lines of the last log matching PATTERN (0 when none; grep's exit 1 would trip ERR)
count() { grep -c -- "$1" "$TMP/v.log" || true; }
# fails DESC TEXT ARGS...: verify (in $W) exits 1 and an error line starts with TEXT (the file first).
fails() {
  local desc=$1 file=$2
  shift 2
  verify_in "$W" "$@"
  local msg ok=0
  msg=$(grep -m1 'error:' "$TMP/v.log" | cut -c1-200)
  [ "$RC" = 1 ] && grep -qF "error: $file" "$TMP/v.log" && ok=1
  expect "$desc: exit $RC (want 1), names the file: $msg" [ $ok = 1 ]
  [ $ok = 1 ] || sed 's/^/     /' "$TMP/v.log"
}
# fresh: a copy of the intact chain in $W (a new folder each time)
N=0
fresh() {
  N=$((N + 1))
  W=$TMP/case$N
  cp -rp "$D" "$W"
}

echo "-- the intact chain"
verify_in "$D" data/specimen_sphere.h5
expect "passes (exit $RC)" [ "$RC" = 0 ]
expect "checks 2 artifacts: $(grep -m1 'artifact(s) checked' "$TMP/v.log")" grep -q '^verify: 2 artifact(s) checked (0 missing' "$TMP/v.log"
expect "names the stages pack and bond" grep -q 'stage(s): pack 1, bond 1;' "$TMP/v.log"
expect "lists each artifact checked" [ "$(count '^  ok: ')" = 2 ]
expect "one code version, no warning" [ "$(count 'warning')" = 0 -a "$(count '1 code version(s)')" = 1 ]
verify_in "$D" --quiet data/specimen_sphere.h5 data/specimen_bar.h5 data/agglomerate_sphere.h5
expect "two chains (+ a shared artifact given twice): 4 artifacts, each once, exit $RC" \
  [ "$RC" = 0 -a "$(count '^verify: 4 artifact(s) checked')" = 1 ]
expect "--quiet lists no artifact" [ "$(count '^  ok: ')" = 0 ]
verify_in "$TMP" --quiet --root "$D" "$D/data/specimen_sphere.h5"
expect "from another folder with --root: exit $RC" [ "$RC" = 0 ]
verify_in "$TMP" --quiet "$D/data/specimen_sphere.h5"
expect "from another folder without --root the relative input is missing: exit $RC" \
  [ "$RC" = 1 -a "$(count 'data/agglomerate_sphere.h5: missing (input of')" = 1 ]

echo "-- broken chains"
fresh
cp -p "$W/data/agglomerate_bar.h5" "$W/data/agglomerate_sphere.h5"
fails "an input replaced by another valid artifact" "data/specimen_sphere.h5: records input data/agglomerate_sphere.h5" \
  data/specimen_sphere.h5
fresh
size=$(stat -c %s "$W/data/agglomerate_sphere.h5")
truncate -s $((size / 2)) "$W/data/agglomerate_sphere.h5"
fails "a truncated input" "data/agglomerate_sphere.h5" data/specimen_sphere.h5
fresh
truncate -s $((size / 2)) "$W/data/specimen_sphere.h5"
fails "a truncated artifact given" "data/specimen_sphere.h5" data/specimen_sphere.h5
fresh
rm "$W/data/agglomerate_sphere.h5"
fails "a missing input" "data/agglomerate_sphere.h5: missing (input of data/specimen_sphere.h5)" data/specimen_sphere.h5
fresh
fails "a missing artifact given" "data/nothing.h5: missing" data/nothing.h5
fresh
"$PY" -c "import h5py, sys; f = h5py.File(sys.argv[1], 'r+'); d = f['particles/radius_m']; d[0] = d[0] * 1.001" \
  "$W/data/agglomerate_sphere.h5"
fails "a dataset of an input modified in place" "data/agglomerate_sphere.h5: content hash" data/specimen_sphere.h5
fresh
"$PY" -c "import h5py, sys; f = h5py.File(sys.argv[1], 'r+'); d = f['beams/strain_threshold']; d[3] = 0.5" \
  "$W/data/specimen_sphere.h5"
fails "a dataset of the artifact given modified in place" "data/specimen_sphere.h5: content hash" data/specimen_sphere.h5
fresh
"$PY" -c "import h5py, sys; f = h5py.File(sys.argv[1], 'r+'); f.attrs['solid_fraction'] = 0.7" "$W/data/specimen_sphere.h5"
fails "a summary attribute modified in place" "data/specimen_sphere.h5: content hash" data/specimen_sphere.h5
fresh
cp -p "$W/data/agglomerate_bar.h5" "$W/data/agglomerate_sphere.h5"
rm "$W/data/agglomerate_bar.h5"
verify_in "$W" data/specimen_sphere.h5 data/specimen_bar.h5
expect "every failure is reported, not only the first (exit $RC, $(count 'error:') errors)" \
  [ "$RC" = 1 -a "$(count 'error:')" = 2 -a "$(count 'FAILED: 2 problem')" = 1 ]

echo "-- a chain that mixes code versions: a warning, not a failure"
# The agglomerate re-stamped as built by other code, its hash and the specimen's record of it
# (and so the specimen's own hash) recomputed with artifact_checks.content_hash: a consistent chain.
fresh
expect "re-stamped the chain" "$PY" "$SRC/tests/pipeline/checks/restamp.py" "$(dirname "$CHECKS")" "$W/data/agglomerate_sphere.h5" \
  "$W/data/specimen_sphere.h5"
verify_in "$W" --quiet data/specimen_sphere.h5
expect "passes (exit $RC) with a warning naming 2 code versions: $(grep -m1 warning "$TMP/v.log" | cut -c1-80)" \
  [ "$RC" = 0 -a "$(count 'warning: the chain mixes 2 code versions')" = 1 -a "$(count 'other-code-version (1: pack)')" = 1 ]

echo "-- command line"
verify_in "$D"
expect "no artifact: exit $RC (want 2)" [ "$RC" = 2 ]
verify_in "$D" --root "$TMP/nowhere" data/specimen_sphere.h5
expect "--root that does not exist: exit $RC (want 2)" [ "$RC" = 2 ]

finish
