#!/usr/bin/env bash
# Pipeline test: damaged or wrong input artifacts at the tiny scale.
#  1. A checkpoint changed after it was written (one bit of /state/position_m flipped after a
#     SIGTERM) is discarded with a message and the run restarts from step 0: the result is
#     bit-identical to an uninterrupted run and fragsim-verify passes it.
#  2. Every stage verifies each input's stored content hash before using it, and checks the physical
#     ranges of what it reads: bit flips, a tampered content_hash, and -- with the content hash
#     recomputed, as a faulty writer would leave them -- a +1 km position, a zero quaternion, a
#     negative radius, a zero or negative mass (specimen, impact, fragments), a negative shape_x_m,
#     rotation thresholds of 100 rad or 4 rad.
#  3. Wrong kinds: the impact refuses the bar, bond refuses a bar's agglomerate for the sphere, fit
#     refuses one fragments file given twice.
# Each refusal: exit 1, stderr names the file (and the dataset or attribute where one is at
# fault), no output file. One set of artifacts (pack, bond, calibrate, one impact, label) is
# made once and copied per case (~15 s in all).
# Usage: test_bad_artifacts.sh STAGE_BIN_DIR SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" bad_inputs_hashed "${1:-}" "${2:-}"
for exe in fragsim-calibrate fragsim-impact fragsim-label fragsim-fit fragsim-verify; do
  if [ ! -x "$STAGES/$exe" ]; then
    echo "FAIL: $TEST_NAME: no executable $STAGES/$exe"
    exit 1
  fi
done
P=$SRC/params
cd "$TMP"

echo "-- the artifacts, once ($(elapsed) s)"
check "pack and bond the tiny sphere" quiet run_pack sphere agg_sphere.h5
check "bond the sphere" quiet run_bond sphere agg_sphere.h5 sphere.h5
check "pack the tiny bar" quiet run_pack bar agg_bar.h5
check "bond the bar" quiet run_bond bar agg_bar.h5 bar.h5
check "calibrate on the bar" quiet timeout 300 "$STAGES/fragsim-calibrate" --params "$P/particles.toml" \
  --params "$P/beams.toml" --params "$P/calibrate.toml" --scale "$TINY" --threads 1 --in bar.h5 -o calibration.h5
interruptible_impact_scale scale.toml
impact_args() { # SPECIMEN CALIBRATION
  echo --params "$P/particles.toml" --params "$P/impact.toml" --scale scale.toml --specimen "$1" \
    --calibration "$2" --speed 120 --realization 0 --threads 1
}
check "an uninterrupted impact" quiet timeout 300 "$STAGES/fragsim-impact" $(impact_args sphere.h5 calibration.h5) \
  -o straight.h5
check "label it" quiet timeout 300 "$STAGES/fragsim-label" --params "$P/analysis.toml" --in straight.h5 -o frag.h5
attr() { "$PY" "$CHECKS" attr "$1" "$2" "$3"; }

# bad DESC NEEDLES STAGE ARGS...: lib.sh's refusal check with exit status 1.
bad() {
  local desc=$1 needles=$2
  shift 2
  refused "$desc" 1 "$needles" "$@"
}
# spoil SRC OUT PYTHON [restamp]: copies SRC to OUT, runs PYTHON on it (f: the file opened r+);
# with "restamp", stores the content hash of the result (a file as a faulty writer would leave it:
# consistent hash, implausible values -- only the range checks can catch it).
spoil() {
  cp "$1" "$2"
  "$PY" -c "import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], 'r+')
$3
f.close()" "$2"
  if [ "${4:-}" = restamp ]; then
    local h
    h=$("$PY" "$CHECKS" hash "$2")
    "$PY" -c "import sys, h5py
with h5py.File(sys.argv[1], 'r+') as f: f['provenance'].attrs['content_hash'] = sys.argv[2]" "$2" "$h"
  fi
}

# ---- 1. a damaged checkpoint ----------------------------------------------------------------
echo "-- 1. SIGTERM mid-run, flip one bit of /state/position_m in the checkpoint, rerun ($(elapsed) s)"
rm -f term.h5 term.h5.ckpt
"$STAGES/fragsim-impact" $(impact_args sphere.h5 calibration.h5) -o term.h5 2> term.log &
pid=$!
for _ in $(seq 1 500); do [ -e term.h5.ckpt ] && break; sleep 0.01; done
kill -TERM "$pid" 2> /dev/null || true
rc=0; wait "$pid" || rc=$?
expect "SIGTERM: exit $rc (non-zero), a checkpoint and no target" [ "$rc" -ne 0 -a -e term.h5.ckpt -a ! -e term.h5 ]
step=$(attr term.h5.ckpt state step_index)
"$PY" -c 'import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "r+") as f:
    d = f["state/position_m"]; a = d[()]; bits = a.view(np.uint64)
    bits[3, 0] ^= np.uint64(1) << np.uint64(40)  # a mantissa bit: a plausible, wrong position
    d[...] = a' term.h5.ckpt
rc=0
timeout 300 "$STAGES/fragsim-impact" $(impact_args sphere.h5 calibration.h5) -o term.h5 2> rerun.log || rc=$?
grep 'discarding' rerun.log | cut -c1-300 | sed 's/^/     stderr: /'
expect "the checkpoint (step $step) with a flipped bit is discarded and the run restarts from step 0 (exit $rc)" \
  [ "$rc" = 0 ]
expect "the message names the checkpoint, the cause and the restart" \
  grep -qF "discarding the damaged checkpoint (term.h5.ckpt: content hash" rerun.log
expect "and says it starts from step 0" grep -qF "starting from step 0" rerun.log
expect "it did not resume" bash -c '! grep -q "resumed from" rerun.log && ! grep -q resumed_from_step term.h5.cost'
expect "the result is bit-identical to the uninterrupted run (content hash)" \
  [ "$(attr term.h5 provenance content_hash)" = "$(attr straight.h5 provenance content_hash)" ]
expect "no checkpoint is left" [ ! -e term.h5.ckpt ]
expect "fragsim-verify passes the result" quiet "$STAGES/fragsim-verify" term.h5

# ---- 2. input hashes and physical ranges ------------------------------------------------------
echo "-- 2. content hashes and ranges ($(elapsed) s)"
IMPACT_OF() { impact_args "$1" calibration.h5; }
# Bit flips in the specimen's data, at seeded random places in every dataset: refused, naming the file.
flips=$("$PY" "$SRC/tests/pipeline/checks/bit_flip_sites.py" sphere.h5)
k=0
while read -r ds idx bit; do
  k=$((k + 1))
  spoil sphere.h5 "flip$k.h5" "d = f['$ds']; a = d[()]; b = a.reshape(-1).view(np.uint8)
b[$idx * a.dtype.itemsize + $bit // 8] ^= np.uint8(1 << ($bit % 8)); d[...] = a"
  bad "bit $bit of element $idx of /$ds flipped" "flip$k.h5" impact $(IMPACT_OF "flip$k.h5")
done <<< "$flips"
spoil sphere.h5 tampered_hash.h5 "f['provenance'].attrs['content_hash'] = '0' * 64"
bad "a tampered content_hash attribute" "tampered_hash.h5|content hash|differs from the one stored" impact \
  $(IMPACT_OF tampered_hash.h5)
spoil sphere.h5 nudged.h5 'd = f["particles/position_m"]; a = d[()]; a[0, 0] += 1e-9; d[...] = a'
bad "a position nudged by 1 nm after commit (plausible: only the hash sees it)" "nudged.h5|content hash" impact \
  $(IMPACT_OF nudged.h5)
spoil agg_bar.h5 agg_nudged.h5 'd = f["particles/radius_m"]; a = d[()]; a[1] *= 1.0000001; d[...] = a'
bad "bond: an agglomerate's radius changed after commit" "agg_nudged.h5|content hash" bond \
  "${BOND_PARAMS[@]}" --scale "$TINY" --threads 1 --specimen bar --in agg_nudged.h5
spoil calibration.h5 cal_nudged.h5 'f["beams"].attrs["youngs_modulus_Pa"] *= 1.01'
bad "impact: a calibration changed after commit" "cal_nudged.h5|content hash" impact \
  $(impact_args sphere.h5 cal_nudged.h5)
spoil frag.h5 frag_nudged.h5 'f.attrs["speed_m_s"] = 121.0'
bad "fit: a fragments file changed after commit" "frag_nudged.h5|content hash" fit --params "$P/analysis.toml" \
  --in frag_nudged.h5
spoil straight.h5 impact_nudged.h5 'f.attrs["speed_m_s"] = 121.0'
bad "label: an impact changed after commit" "impact_nudged.h5|content hash" label --params "$P/analysis.toml" \
  --in impact_nudged.h5
spoil bar.h5 bar_nudged.h5 'd = f["beams/strain_threshold"]; a = d[()]; a[0] *= 2; d[...] = a'
bad "calibrate: a bar changed after commit" "bar_nudged.h5|content hash" calibrate --params "$P/particles.toml" \
  --params "$P/beams.toml" --params "$P/calibrate.toml" --scale "$TINY" --threads 1 --in bar_nudged.h5

# Implausible values with a consistent hash: the range checks name the dataset and row.
spoil sphere.h5 outlier.h5 'd = f["particles/position_m"]; a = d[()]; a[3, 2] += 1000.0; d[...] = a' restamp
bad "a +1 km position outlier (row 3), hash recomputed" "outlier.h5|/particles/position_m|row 3|outside" impact \
  $(IMPACT_OF outlier.h5)
spoil sphere.h5 zero_q.h5 'd = f["particles/orientation"]; a = d[()]; a[5] = 0; d[...] = a' restamp
bad "a zero quaternion (row 5), hash recomputed" "zero_q.h5|/particles/orientation|row 5|unit quaternion" impact \
  $(IMPACT_OF zero_q.h5)
spoil sphere.h5 coincident.h5 'd = f["particles/position_m"]; a = d[()]; a[7] = a[6]; d[...] = a' restamp
bad "two spheres at one position (rows 6 and 7), hash recomputed" \
  "coincident.h5|/particles/position_m|row 7|closer than half" impact $(IMPACT_OF coincident.h5)
spoil agg_bar.h5 agg_coincident.h5 'd = f["particles/position_m"]; a = d[()]; a[3] = a[2]; d[...] = a' restamp
bad "bond: two spheres at one position in the agglomerate, hash recomputed" \
  "agg_coincident.h5|/particles/position_m|row 3|closer than half" bond \
  "${BOND_PARAMS[@]}" --scale "$TINY" --threads 1 --specimen bar --in agg_coincident.h5
spoil sphere.h5 neg_r.h5 'd = f["particles/radius_m"]; a = d[()]; a[2] = -a[2]; d[...] = a' restamp
bad "a negative radius (row 2), hash recomputed" "neg_r.h5|/particles/radius_m|row 2|> 0" impact \
  $(IMPACT_OF neg_r.h5)
spoil sphere.h5 zero_m.h5 'd = f["particles/mass_kg"]; a = d[()]; a[4] = 0.0; d[...] = a' restamp
bad "a zero mass (row 4), hash recomputed" "zero_m.h5|/particles/mass_kg|row 4|> 0" impact $(IMPACT_OF zero_m.h5)
spoil sphere.h5 neg_shape.h5 'f.attrs["shape_x_m"] = -f.attrs["shape_x_m"]' restamp
bad "a negative shape_x_m, hash recomputed" "neg_shape.h5|shape_x_m" impact $(IMPACT_OF neg_shape.h5)
spoil sphere.h5 rot4.h5 'd = f["beams/rotation_threshold_rad"]; a = d[()]; a[0] = 4.0; d[...] = a' restamp
bad "a beam rotation threshold of 4 rad (> pi), hash recomputed" "rot4.h5|/beams/rotation_threshold_rad|row 0|pi" \
  impact $(IMPACT_OF rot4.h5)
spoil sphere.h5 frame.h5 'd = f["beams/rest_frame_j"]; a = d[()]; a[7] *= 1.001; d[...] = a' restamp
bad "a rest frame of norm 1.001, hash recomputed" "frame.h5|/beams/rest_frame_j|row 7" impact $(IMPACT_OF frame.h5)
spoil calibration.h5 cal_rot.h5 'f["beams"].attrs["rotation_threshold_scale_rad"] = 100.0' restamp
bad "a calibrated rotation threshold of 100 rad, hash recomputed" "cal_rot.h5|rotation_threshold_scale_rad|pi" \
  impact $(impact_args sphere.h5 cal_rot.h5)
spoil agg_bar.h5 agg_outlier.h5 'd = f["particles/position_m"]; a = d[()]; a[0, 0] += 1000.0; d[...] = a' restamp
bad "bond: a +1 km outlier in the agglomerate, hash recomputed" "agg_outlier.h5|/particles/position_m|row 0|outside" \
  bond "${BOND_PARAMS[@]}" --scale "$TINY" --threads 1 --specimen bar --in agg_outlier.h5
spoil straight.h5 impact_neg_m.h5 'd = f["particles/mass_kg"]; a = d[()]; a[6] = -a[6]; d[...] = a' restamp
bad "label: a negative mass in the impact (row 6), hash recomputed" "impact_neg_m.h5|/particles/mass_kg|row 6|> 0" \
  label --params "$P/analysis.toml" --in impact_neg_m.h5
spoil frag.h5 frag_zero_m.h5 'd = f["particles/mass_kg"]; a = d[()]; a[1] = 0.0; d[...] = a' restamp
bad "fit: a zero particle mass in the fragments (row 1), hash recomputed" "frag_zero_m.h5|/particles/mass_kg|row 1|> 0" \
  fit --params "$P/analysis.toml" --in frag_zero_m.h5

# ---- 3. wrong kinds ---------------------------------------------------------------------------
echo "-- 3. wrong artifact kinds ($(elapsed) s)"
bad "impact on the bar specimen" "bar.h5|shape|sphere" impact $(IMPACT_OF bar.h5)
bad "bond --specimen sphere --in agglomerate of the bar" "agg_bar.h5|packed for the bar|--specimen sphere" bond \
  "${BOND_PARAMS[@]}" --scale "$TINY" --threads 1 --specimen sphere --in agg_bar.h5
bad "fit --in F --in F" "frag.h5|given twice" fit --params "$P/analysis.toml" --in frag.h5 --in frag.h5
cp frag.h5 frag_copy.h5
bad "fit --in F --in a copy of F" "frag_copy.h5|frag.h5|count twice" fit --params "$P/analysis.toml" \
  --in frag.h5 --in frag_copy.h5
expect "the agglomerate records its shape (schema version 3)" \
  [ "$(attr agg_bar.h5 / shape) $(attr agg_bar.h5 / fragsim_schema_version)" = "bar 3" ]

echo "($(elapsed) s)"
finish
