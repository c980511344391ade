#!/usr/bin/env bash
# Pipeline test 4: bad input. Every bad parameter file, scale file, input artifact or
# command line makes the stage exit non-zero (1: bad input, 2: bad command line) with a message
# on stderr naming the file and the key (or dataset), and leaves no output file.
# Usage: test_bad_input.sh STAGE_BIN_DIR SOURCE_DIR [GROUP]
#   GROUP: params | scale | artifacts | cli (default: all of them)
# shellcheck disable=SC2046,SC2034  # $(pack_args ...) splits into words on purpose (see pack_args);
# the case arrays are read by name (refused_cases)
GROUP=${3:-all}
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "bad_input${3:+_$3}" "${1:-}" "${2:-}"
case $GROUP in params | scale | artifacts | cli | all) ;; *) echo "unknown group $GROUP" >&2; exit 2 ;; esac
want() { [ "$GROUP" = all ] || [ "$GROUP" = "$1" ]; }

# A good agglomerate, for bond's parameter cases and to spoil (bar: bond reads bonding.bar.size_m).
fresh_params
if want params || want scale || want artifacts; then
  check "a good tiny bar agglomerate" quiet "$STAGES/fragsim-pack" $(pack_args bar) -o "$TMP/good.h5"
  rm -f "$TMP/good.xmf"
fi

# ---- parameter files ------------------------------------------------------------------------
if want params; then
fresh_params
line=$(grep -n '^steps = ' "$P/packing.toml" | head -1 | cut -d: -f1)
sed -i 's/^steps = \(.*\)/steps = = \1/' "$P/packing.toml"
refused "malformed TOML (packing.toml line $line: 'steps = = ...')" 1 "$P/packing.toml:$line" pack $(pack_args sphere)

# Each case: FILE SED_EXPR DESC NEEDLES (refused_cases), refused with exit status 1.
pack_edits=(
  "$P/packing.toml" '/^\[gas\]/a stepz = 3'
  "unknown key gas.stepz in packing.toml" "$P/packing.toml|gas.stepz"
  "$P/packing.toml" 's/^speed_m_s = .*/speed_m_s = "fast"/'
  "wrong type: gas.speed_m_s = \"fast\"" "$P/packing.toml|gas.speed_m_s"
  "$P/packing.toml" '/^\[sphere\]/,/^\[/{/^seed = /d}'
  "missing key sphere.seed in packing.toml" "$P/packing.toml|sphere.seed"
  "$P/particles.toml" 's/^density_kg_m3 = .*/density_kg_m3 = -3000.0/'
  "out of range: spheres.density_kg_m3 = -3000" "$P/particles.toml|spheres.density_kg_m3"
  "$P/particles.toml" 's/^density_kg_m3 = .*/density_kg_m3 = nan/'
  "NaN: spheres.density_kg_m3 = nan" "$P/particles.toml|spheres.density_kg_m3"
  "$P/packing.toml" 's/^box_volume_factor = .*/box_volume_factor = inf/'
  "infinity: gas.box_volume_factor = inf" "$P/packing.toml|gas.box_volume_factor"
)
refused_cases refused_with_edit pack_edits pack $(pack_args sphere)

bond_edits=(
  "$P/beams.toml" 's/^diameter_m = .*/diameter_m = 0.0/'
  "out of range (bond): elastic.diameter_m = 0 in beams.toml" "$P/beams.toml|elastic.diameter_m"
  # Model variants: an unknown name fails naming the file and the key.
  "$P/beams.toml" 's/^bending_variant = .*/bending_variant = "printd"/'
  "unknown beam law: elastic.bending_variant = \"printd\"" "$P/beams.toml|elastic.bending_variant|printed"
  "$P/beams.toml" 's/^strain_term = .*/strain_term = "cubed"/'
  "unknown (P5) reading: thresholds.strain_term = \"cubed\"" "$P/beams.toml|thresholds.strain_term|squared"
  "$P/particles.toml" 's/^damping_law = .*/damping_law = "tsujii"/'
  "unknown damping law: contacts.damping_law = \"tsujii\"" "$P/particles.toml|contacts.damping_law|viscous"
  "$P/particles.toml" 's/^hertz_between_bonded = .*/hertz_between_bonded = "yes"/'
  "wrong type: contacts.hertz_between_bonded = \"yes\"" "$P/particles.toml|contacts.hertz_between_bonded"
)
refused_cases refused_with_edit bond_edits bond $(bond_args bar "$TMP/good.h5")

fresh_params
printf '[beams.elastic]\nbending_varient = "printed"\n' > "$P/variant.toml"
refused "a variant file's key that overrides nothing" 1 "$P/variant.toml|bending_varient" bond \
  $(bond_args bar "$TMP/good.h5") --variant "$P/variant.toml"

fresh_params
refused "survey: unknown --bending-variant" 1 "--bending-variant|beams.elastic.bending_variant|printed" survey \
  --params "$P/particles.toml" --params "$P/beams.toml" --params "$P/calibrate.toml" --scale "$P/scale/tiny.toml" \
  --in "$TMP/good.h5" --bending-variant printd --strain-term squared --hertz-between-bonded 0

# fragsim-params (the DAG's parameter stamps): a file it cannot read is named, and no stamp is left.
fresh_params
line=$(grep -n '^steps = ' "$P/packing.toml" | head -1 | cut -d: -f1)
sed -i 's/^steps = \(.*\)/steps = = \1/' "$P/packing.toml"
refused "params stamp: malformed TOML (packing.toml line $line)" 1 "fragsim-params|$P/packing.toml:$line" params \
  --stage pack --specimen sphere --params "$P/particles.toml" --params "$P/packing.toml" --scale "$P/scale/tiny.toml"
fresh_params
refused "params stamp: unknown stage 'packk'" 1 "packk|expected pack, bond" params --stage packk --params "$P/packing.toml"
refused "params stamp: pack without its specimen" 1 "sphere or bar" params --stage pack --params "$P/packing.toml"
refused "params stamp: a parameter file that does not exist" 1 "$P/nothere.toml|no such file" params \
  --stage calibrate --params "$P/nothere.toml"

fi

# ---- scale files ------------------------------------------------------------------------------
if want scale; then
refused_with_edit "$P/scale/tiny.toml" '/^\[packing\]/a gas.stepz = 5' \
  "unknown key packing.gas.stepz in the scale file" 1 "$P/scale/tiny.toml|gas.stepz" pack $(pack_args sphere)

refused_with_edit "$P/scale/tiny.toml" 's/^sphere.count = .*/sphere.count = "many"/' \
  "wrong type in the scale file: packing.sphere.count = \"many\"" 1 "$P/scale/tiny.toml|sphere.count" pack \
  $(pack_args sphere)

# A scale-file section that names no parameter file (a typo of [packing]) overrides nothing:
# "a scale file may only replace keys that exist" -- some stage must say so.
fresh_params
printf '\n[packnig]\nsphere.count = 10\n' >> "$P/scale/tiny.toml"
refused "unknown section [packnig] in the scale file (pack)" 1 "$P/scale/tiny.toml|packnig" pack $(pack_args sphere)
refused "unknown section [packnig] in the scale file (bond)" 1 "$P/scale/tiny.toml|packnig" bond \
  $(bond_args bar "$TMP/good.h5")

# An array element out of range, from the scale file: the message must name the scale file.
refused_with_edit "$P/scale/tiny.toml" 's/^bar.size_m = .*/bar.size_m = [1.5e-3, -3.0e-3, 1.5e-3]/' \
  "array element out of range in the scale file: bonding.bar.size_m[1] < 0" 1 \
  "$P/scale/tiny.toml|bar.size_m" bond $(bond_args bar "$TMP/good.h5")

refused_with_edit "$P/scale/tiny.toml" 's/^bar.size_m = .*/bar.size_m = [1.5e-3, 3.0e-3]/' \
  "wrong length in the scale file: bonding.bar.size_m with 2 edges" 1 "$P/scale/tiny.toml|bar.size_m" bond \
  $(bond_args bar "$TMP/good.h5")

fi

# ---- input artifacts --------------------------------------------------------------------------
if want artifacts; then
fresh_params
refused "missing input artifact" 1 "$TMP/missing.h5" bond $(bond_args bar "$TMP/missing.h5")

size=$(stat -c %s "$TMP/good.h5")
cp "$TMP/good.h5" "$TMP/truncated.h5"
truncate -s $((size / 2)) "$TMP/truncated.h5"
refused "truncated input artifact (truncate -s $((size / 2)) of $size bytes)" 1 "$TMP/truncated.h5|truncated" bond \
  $(bond_args bar "$TMP/truncated.h5")

: > "$TMP/empty.h5"
refused "empty input file" 1 "$TMP/empty.h5" bond $(bond_args bar "$TMP/empty.h5")

echo "not an artifact" > "$TMP/text.h5"
refused "a text file as input" 1 "$TMP/text.h5" bond $(bond_args bar "$TMP/text.h5")

"$PY" -c 'import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "w") as f:
    f["particles/position_m"] = np.zeros((4, 3)); f["particles/position_m"].attrs["units"] = "m"' "$TMP/foreign.h5"
refused "a foreign HDF5 file (h5py, no fragsim_schema) as input to bond" 1 "$TMP/foreign.h5|fragsim_schema" bond \
  $(bond_args bar "$TMP/foreign.h5")

# Another schema: a specimen where an agglomerate is expected.
check "a tiny bar specimen (another schema)" quiet "$STAGES/fragsim-bond" $(bond_args bar "$TMP/good.h5") \
  -o "$TMP/specimen.h5"
rm -f "$TMP/specimen.xmf"
refused "another schema (a specimen) as input to bond" 1 "$TMP/specimen.h5|fragsim.specimen" bond \
  $(bond_args bar "$TMP/specimen.h5")

# Spoiled datasets (edited in place with h5py: the reader's own checks must catch them).
spoil() {  # spoil OUT PYTHON-STATEMENTS (f: the file opened r+)
  cp "$TMP/good.h5" "$1"
  "$PY" -c "import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], 'r+')
$2
f.close()" "$1"
}
spoil "$TMP/nan.h5" 'd = f["particles/radius_m"]; a = d[()]; a[7] = np.nan; d[...] = a'
refused "NaN in an input dataset (particles/radius_m row 7)" 1 "$TMP/nan.h5|particles/radius_m|7" bond \
  $(bond_args bar "$TMP/nan.h5")
spoil "$TMP/units.h5" 'f["particles/radius_m"].attrs["units"] = "mm"'
refused "wrong units on an input dataset (radius_m in 'mm')" 1 "$TMP/units.h5|particles/radius_m|mm" bond \
  $(bond_args bar "$TMP/units.h5")
spoil "$TMP/nomass.h5" 'del f["particles/mass_kg"]'
refused "a dataset missing from the input (particles/mass_kg)" 1 "$TMP/nomass.h5|particles/mass_kg" bond \
  $(bond_args bar "$TMP/nomass.h5")
spoil "$TMP/rows.h5" 'x = f["particles/radius_m"][()]; del f["particles/radius_m"]; f["particles/radius_m"] = x[:-1]; f["particles/radius_m"].attrs["units"] = "m"'
refused "a dataset with a wrong row count (particles/radius_m one short)" 1 "$TMP/rows.h5|particles/radius_m" bond \
  $(bond_args bar "$TMP/rows.h5")

# A value changed after commit (the stored content hash no longer matches): every stage verifies
# its inputs' content hashes before using them (more cases in test_bad_artifacts.sh).
spoil "$TMP/tampered.h5" 'd = f["particles/position_m"]; a = d[()]; a[0, 0] += 1e-9; d[...] = a'
refused "a position changed after commit (content hash mismatch)" 1 "$TMP/tampered.h5|content hash" bond \
  $(bond_args bar "$TMP/tampered.h5")

fi

# ---- command lines: exit 2 --------------------------------------------------------------------
if want cli; then
fresh_params
refused "unknown option --bogus" 2 "--bogus" pack $(pack_args sphere) --bogus
refused "missing --specimen" 2 "--specimen" pack --params "$P/particles.toml" --params "$P/packing.toml"
refused "--specimen cube" 2 "cube" pack $(pack_args cube)
refused "a --params file that does not exist" 2 "$P/nothere.toml" pack --params "$P/nothere.toml" --specimen sphere
refused "--threads -1" 2 "--threads" pack $(pack_args sphere) --threads -1
refused "bond without --in" 2 "--in" bond --params "$P/particles.toml" --params "$P/beams.toml" \
  --params "$P/bonding.toml" --specimen bar
N=$((N + 1))
rc=0
"$STAGES/fragsim-pack" $(pack_args sphere) > /dev/null 2> "$TMP/stderr$N" || rc=$?
echo "-- $N. missing -o"
expect "exit status $rc (want 2)" [ $rc = 2 ]
expect "stderr names --out" grep -q -- '--out' "$TMP/stderr$N"
fi

finish
