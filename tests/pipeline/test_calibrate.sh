#!/usr/bin/env bash
# Pipeline test of the calibrate stage: pack -> bond the tiny bar, calibrate it, then
# assert from the artifact that the loop reached the SPEC §3 targets, that the update rule was the
# documented one, that the two-rate quasi-static check ran and its figures are recorded; draw the
# figure; and check that a loop that cannot converge fails without leaving an artifact.
# Usage: test_calibrate.sh STAGE_BIN_DIR SOURCE_DIR
set -euo pipefail

if [ $# -ne 2 ]; then
  echo "usage: $0 STAGE_BIN_DIR SOURCE_DIR" >&2
  exit 2
fi
STAGES=$(cd "$1" && pwd)
SRC=$(cd "$2" && pwd)
PY=/usr/bin/python3
for exe in fragsim-pack fragsim-bond fragsim-calibrate; do
  [ -x "$STAGES/$exe" ] || { echo "FAIL: no executable $STAGES/$exe"; exit 1; }
done
TMP=$(mktemp -d "${TMPDIR:-/tmp}/fragsim-calibrate.XXXXXX")
trap 'rc=$?; [ "${KEEP_TMP:-0}" = 1 ] && echo "(kept $TMP)" || rm -rf "$TMP"; exit $rc' EXIT

D=$TMP/data/tiny
mkdir -p "$D"
TINY=$SRC/params/scale/tiny.toml
P=$SRC/params
CAL_PARAMS=(--params "$P/particles.toml" --params "$P/beams.toml" --params "$P/calibrate.toml")

echo "-- pack, bond the tiny bar"
"$STAGES/fragsim-pack" --params "$P/particles.toml" --params "$P/packing.toml" --scale "$TINY" \
  --threads 1 --specimen bar -o "$D/agglomerate_bar.h5" 2> "$TMP/pack.log"
"$STAGES/fragsim-bond" --params "$P/particles.toml" --params "$P/beams.toml" --params "$P/bonding.toml" \
  --scale "$TINY" --threads 1 --specimen bar --in "$D/agglomerate_bar.h5" -o "$D/specimen_bar.h5" 2> "$TMP/bond.log"

echo "-- calibrate"
t0=$(date +%s)
"$STAGES/fragsim-calibrate" "${CAL_PARAMS[@]}" --scale "$TINY" --threads 1 --in "$D/specimen_bar.h5" \
  -o "$D/calibration.h5" 2> "$TMP/calibrate.log" || { cat "$TMP/calibrate.log"; echo "FAIL: calibrate exited non-zero"; exit 1; }
grep -v '%  ' "$TMP/calibrate.log" | sed 's/^/   /'
echo "   (calibrate: $(($(date +%s) - t0)) s)"

echo "-- assertions on calibration.h5"
"$PY" "$SRC/tests/pipeline/checks/calibration_artifact.py" "$D/calibration.h5" "$D/specimen_bar.h5" "$P/beams.toml"

echo "-- figure"
"$PY" "$SRC/pipeline/figures/fig02_stress_strain.py" --out "$D/fig_stress_strain" "$D/calibration.h5"
for ext in pdf png; do
  [ -s "$D/fig_stress_strain.$ext" ] || { echo "FAIL: no fig_stress_strain.$ext"; exit 1; }
done
head -c 8 "$D/fig_stress_strain.png" | od -An -tx1 | grep -q "89 50 4e 47" || { echo "FAIL: not a PNG"; exit 1; }
echo "   ok: fig_stress_strain.pdf and .png"

echo "-- a loop that cannot converge fails and writes nothing"
printf '[calibrate]\nloop.max_iterations = 1\ntargets.youngs_modulus_tol_Pa = 1.0\n' > "$TMP/no_converge.toml"
set +e
"$STAGES/fragsim-calibrate" "${CAL_PARAMS[@]}" --scale "$TMP/no_converge.toml" --threads 1 --in "$D/specimen_bar.h5" \
  -o "$D/never.h5" 2> "$TMP/never.log"
rc=$?
set -e
if [ $rc -ne 1 ] || ! grep -q "did not converge in 1 iterations" "$TMP/never.log" || ls "$D" | grep -q never; then
  cat "$TMP/never.log"
  echo "FAIL: non-converging calibration: exit $rc, or no message, or an artifact left"
  exit 1
fi
echo "   ok: exit 1, '$(grep -o 'calibration did not converge[^:]*' "$TMP/never.log")', no artifact"
echo "PASS"
