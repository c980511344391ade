#!/usr/bin/env bash
# Pipeline test: `make SCALE=tiny tradeoff` from clean in a scratch DATA_ROOT runs the
# speed-accuracy map of the tiny scale's [tradeoff] (params/scale/tiny.toml): the elastic scene per
# integrator and dt plus the two reference runs, the breaking impact's ensembles, the tradeoff
# stage, figure 12 and the report's section. Checks:
# - tradeoff.h5: one elastic row per (integrator, dt), one ensemble row per setting (the reference
#   first), finite costs and errors; the elastic runs broke nothing and the reference's floor lies
#   10x below Verlet's errors (it resolves them);
# - Verlet's force error falls with dt (0.3 against 0.95 of the critical step);
# - the neighbour skin changes no result: its ensemble equals the reference bit for bit (z = 0,
#   F(m) distance 0), the scene's skip of a cost-only knob measured, not assumed;
# - the elastic scene's --set overrides reached the runs (breaking off, dt fraction, integrator);
# - figure 12 and tradeoff.tex / tradeoff.md exist; a second `make tradeoff` runs nothing;
# - the calibration's tensile test (survey stage, one knob per run): finite errors against the
#   reference rate, a faster rate is further from it, and mass scale M at rate R equals rate
#   R sqrt(M) at mass scale 1 (a time rescaling: same steps, results within rounding);
# - the scan with more realizations: the design's r0 reused, r1..r4 run under the main layout, one
#   row per subset with its cost;
# - resolution: the tiny scale's own (6 across) and 5 across, the latter in a sub-make with its own
#   overlay (D1 = 0.6 mm, counts x 0.579), specimens, calibration and ensemble under resolution/n5;
#   fewer spheres, and its tensile test with the study's micro parameters;
# - a malformed --set is refused naming the option and the key.
# Usage: test_tradeoff.sh STAGE_BIN_DIR SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" tradeoff "$@"
source "$(dirname "${BASH_SOURCE[0]}")/make_lib.sh"

make_from_clean tradeoff "$TMP/make1.log"
T=$DATA/tradeoff.h5
expect "tradeoff.h5 written" [ -f "$T" ]
expect "figure 12 written" test -f "$DATA/figures/fig12_tradeoff.pdf" -a -f "$DATA/figures/fig12_tradeoff.png"
expect "the report section written" test -f "$DATA/report/tradeoff.tex" -a -f "$DATA/report/tradeoff.md"

check "tradeoff.h5 and the elastic runs (the lines above)" /usr/bin/python3 "$SRC/tests/pipeline/checks/tradeoff_artifact.py" "$T" "$DATA"

expect "the scan's r0 is the design's impact, run once ($(grep -c -- "-o $DATA/impact/v120/r0.h5" "$TMP/make1.log") runs)" \
  [ "$(grep -c -- "fragsim-impact .*-o $DATA/impact/v120/r0.h5" "$TMP/make1.log")" = 1 ]
for r in 1 2 3 4; do
  expect "the scan ran realization $r under the main layout" grep -q -- "fragsim-impact .*--realization $r --weibull-shape 3 -o $DATA/impact/v120/r$r.h5" "$TMP/make1.log"
done

expect "the resolution's overlay: D1 = d = 0.6 mm (d / D1 held), the counts x (5/6)^3 (250 -> 145)" \
  bash -c "grep -q '^spheres.diameter_large_m = 0.0006' '$DATA/tradeoff/resolution/n5.toml' &&
           grep -q '^elastic.diameter_m = 0.0006' '$DATA/tradeoff/resolution/n5.toml' &&
           grep -q '^sphere.count = 145$' '$DATA/tradeoff/resolution/n5.toml'"
expect "the resolution ran its own pack, bond and calibration under resolution/n5" \
  grep -q -- "fragsim-calibrate .*--variant $DATA/tradeoff/resolution/n5.toml .*-o $DATA/resolution/n5/calibration.h5" "$TMP/make1.log"

echo "-- a second make tradeoff runs nothing"
mk tradeoff > "$TMP/make2.log" 2>&1 || true
expect "no stage ran ($(grep -c 'fragsim-[a-z]* --params' "$TMP/make2.log" || true) commands)" \
  [ "$(grep -c 'fragsim-[a-z]* --params' "$TMP/make2.log" || true)" = 0 ]

echo "-- a malformed --set is refused"
rc=0
"$STAGES/fragsim-tradeoff" --params "$SRC/params/tradeoff.toml" --set tradeoff.analysis.nope=1 \
  --elastic-reference "$DATA/tradeoff/elastic/reference/dt0.01.h5" "$DATA/tradeoff/elastic/reference/dt0.005.h5" \
  --elastic "$DATA/tradeoff/elastic/verlet/dt0.3.h5" --reference "$DATA/tradeoff/ensemble/reference/fragments/r0.h5" \
  -o "$TMP/bad.h5" > "$TMP/bad.log" 2>&1 || rc=$?
names_key() { [ "$1" = 1 ] && grep -q -- "$2" "$3" && grep -q -- "$4" "$3"; }
expect "an unknown --set key exits 1 naming it (rc $rc: $(head -c 200 "$TMP/bad.log"))" \
  names_key $rc "tradeoff.analysis.nope" "$TMP/bad.log" "--set"
expect "and writes no artifact" [ ! -e "$TMP/bad.h5" ]
rc=0
"$STAGES/fragsim-tradeoff" --params "$SRC/params/tradeoff.toml" --set "tradeoff.analysis.significance" \
  --elastic-reference "$DATA/tradeoff/elastic/reference/dt0.01.h5" "$DATA/tradeoff/elastic/reference/dt0.005.h5" \
  --elastic "$DATA/tradeoff/elastic/verlet/dt0.3.h5" --reference "$DATA/tradeoff/ensemble/reference/fragments/r0.h5" \
  -o "$TMP/bad.h5" > "$TMP/bad2.log" 2>&1 || rc=$?
expect "a --set without '=' exits 1 saying so (rc $rc)" names_key $rc "expected dotted.key=value" "$TMP/bad2.log" "--set"

echo "-- the design reader refuses bad [tradeoff] values naming the file and key"
design_refuses() {  # DESC TOML_LINE KEY
  printf '[tradeoff]\n%s\n' "$2" > "$TMP/bad_scale.toml"
  local rc=0
  "$STAGES/fragsim-params" --tradeoff-design \
    $(for f in tradeoff particles beams packing bonding calibrate; do echo "--params $SRC/params/$f.toml"; done) \
    --scale "$TMP/bad_scale.toml" --resolution-dir "$TMP/bad_resolution" -o "$TMP/bad_design.mk" > "$TMP/design.log" 2>&1 || rc=$?
  expect "$1: exit 1 naming $3 ($(head -c 160 "$TMP/design.log"))" names_key $rc "$3" "$TMP/design.log" "bad_scale.toml"
}
design_refuses "one realization" "ensemble.realizations = 1" "ensemble.realizations"
design_refuses "dt fractions out of order" "elastic.verlet_dt_fractions = [0.5, 0.3]" "elastic.verlet_dt_fractions"
design_refuses "a dt fraction of 1" "ensemble.verlet_dt_fractions = [1.0]" "ensemble.verlet_dt_fractions"
design_refuses "an unknown key" "ensemble.realisations = 4" "ensemble.realisations"
design_refuses "the base files' own resolution (D 16 mm / D1 0.5 mm) as a row" "resolution.elements_across = [32.0]" "resolution.elements_across"
design_refuses "resolutions out of order" "resolution.elements_across = [14.0, 9.0]" "resolution.elements_across"

echo "-- presets (params/preset/): make PRESET=<name> applies the file after the scale, under its own folder"
mk -n PRESET=fast impacts > "$TMP/preset.log" 2>&1 || true
expect "PRESET=fast: the impact runs with --variant params/preset/fast.toml" \
  grep -q -- "fragsim-impact .*--variant params/preset/fast.toml.* -o $DATA/preset/fast/impact/v120/r0.h5" "$TMP/preset.log"
expect "PRESET=fast: its calibration too, under data/tiny/preset/fast" \
  grep -q -- "fragsim-calibrate .*--variant params/preset/fast.toml.* -o $DATA/preset/fast/calibration.h5" "$TMP/preset.log"
expect "PRESET=fast: the specimens stay the scale's (nothing to pack)" bash -c "! grep -q 'fragsim-pack' '$TMP/preset.log'"
rc=0
mk -n PRESET=nope impacts > "$TMP/preset_bad.log" 2>&1 || rc=$?
expect "PRESET=nope: make refuses, naming the missing file (rc $rc)" grep -q "no preset file params/preset/nope.toml" "$TMP/preset_bad.log"
finish
