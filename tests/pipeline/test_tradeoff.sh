#!/usr/bin/env bash
# Pipeline test (issue 11): `make SCALE=tiny tradeoff` from clean in a scratch DATA_ROOT runs the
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

warm_up_build
echo "-- make tradeoff (from clean)"
rc=0
mk tradeoff > "$TMP/make1.log" 2>&1 || rc=$?
expect "make tradeoff exits 0 (got $rc)" [ $rc = 0 ]
[ $rc = 0 ] || tail -30 "$TMP/make1.log" | sed 's/^/     /'
rebase_exe_stamp
T=$DATA/tradeoff.h5
expect "tradeoff.h5 written" [ -f "$T" ]
expect "figure 12 written" test -f "$DATA/figures/fig12_tradeoff.pdf" -a -f "$DATA/figures/fig12_tradeoff.png"
expect "the report section written" test -f "$DATA/report/tradeoff.tex" -a -f "$DATA/report/tradeoff.md"

cat > "$TMP/check.py" << 'PYEOF'
import sys
import h5py
import numpy as np

path, data = sys.argv[1], sys.argv[2]
ok = True
def check(cond, what):
    global ok
    print(("ok:   " if cond else "FAIL: ") + what)
    ok &= bool(cond)

with h5py.File(path) as f:
    check(f.attrs["fragsim_schema"] in (b"fragsim.tradeoff", "fragsim.tradeoff"), "schema fragsim.tradeoff")
    el = {k: f["elastic"][k][()] for k in f["elastic"]}
    en = {k: f["ensemble"][k][()] for k in f["ensemble"]}
    names = f["ensemble"].attrs["knob_names"]
    names = (names.decode() if isinstance(names, bytes) else names).split(",")
    floor = f["elastic"].attrs["floor_force_rms_error"]
    # tiny [tradeoff]: Verlet 0.3, 0.95 and the default dt_s; Gear 0.5; ensembles: reference, dt 0.95,
    # quiet 1, skin 0.6 and the presets other than the default (fast, reference)
    check(len(el["integrator"]) == 4, f"4 elastic rows ({len(el['integrator'])})")
    rows = sorted(zip(el["integrator"], np.round(el["dt_fraction"], 6)))
    default = [k for k in range(4) if el["integrator"][k] == 0 and round(float(el["dt_fraction"][k]), 6) not in (0.3, 0.95)]
    check(rows[1:] == [(0, 0.3), (0, 0.95), (1, 0.5)] and len(default) == 1 and el["dt_s"][default[0]] == 1e-8,
          f"elastic rows (integrator, dt fraction) {rows}, one Verlet at the default dt_s = 1e-8 s")
    for k in ("cpu_s", "force_rms_error", "com_max_error_D", "contact_time_error", "peak_elastic_error"):
        check(np.all(np.isfinite(el[k])) and np.all(el[k] >= 0), f"elastic {k} finite, >= 0: {el[k]}")
    # the reference resolves Verlet's errors (Gear PC6's lie below its floor: reported as such)
    verlet = el["integrator"] == 0
    check(np.all(el["force_rms_error"][verlet] > 10 * floor),
          f"Verlet's force errors {el['force_rms_error'][verlet]} above 10x the reference floor {floor:.3g}")
    v = {round(float(d), 6): e for i, d, e in zip(el["integrator"], el["dt_fraction"], el["force_rms_error"]) if i == 0}
    check(v[0.3] < v[0.95], f"Verlet's force error falls with dt: {v[0.3]:.3g} at 0.3 < {v[0.95]:.3g} at 0.95")
    check(names[0] == "reference" and en["knob"][0] == 0, f"ensemble row 0 is the reference ({names})")
    check(sorted(names[1:]) == ["dt_fraction", "neighbor_skin_diameters", "preset_fast", "preset_reference",
                                "quiet_contact_times"], f"knobs {names}")
    check(np.all(en["realizations"] == 2), f"2 realizations per setting ({en['realizations']})")
    check(np.all(en["cpu_s_per_impact"] > 0), "costs > 0")
    ref = 0
    skin = int(np.flatnonzero(en["knob"] == names.index("neighbor_skin_diameters"))[0])
    for q in ("largest", "broken_fraction", "fragments", "dissipated_fraction"):
        check(en[q + "_mean"][skin] == en[q + "_mean"][ref] and en[q + "_se"][skin] == en[q + "_se"][ref],
              f"skin 0.6: {q} identical to the reference ({en[q + '_mean'][skin]!r} vs {en[q + '_mean'][ref]!r})")
    check(en["max_abs_z"][skin] == 0.0 and en["histogram_distance"][skin] == 0.0, "skin 0.6: z = 0, F(m) distance 0")
    check(en["max_abs_z"][ref] == 0.0, "the reference against itself: z = 0")
    re = f["realizations"]
    check(list(re["count"][()]) == [2], f"realization curve counts {list(re['count'][()])}")
    # the tensile test (tiny [tradeoff]: rates 100, 400 at mass scale 1; mass scale 16 at 100; reference 25)
    te = {k: f["tensile"][k][()] for k in f["tensile"]}
    check(list(te["knob"]) == [0, 0, 1] and list(te["value"]) == [100.0, 400.0, 16.0],
          f"tensile rows (knob, value) {list(zip(te['knob'], te['value']))}")
    check(f["tensile"].attrs["reference_strain_rate_1_s"] == 25.0 and f["tensile"].attrs["reference_mass_scale"] == 1.0,
          "tensile reference: 25 /s, mass scale 1")
    for k in ("youngs_modulus_error", "poisson_ratio_error", "strength_error", "failure_strain_error", "cpu_s"):
        check(np.all(np.isfinite(te[k])) and np.all(te[k] >= 0), f"tensile {k} finite, >= 0: {te[k]}")
    check(np.all(te["failed"] == 1), "every tensile test broke the bar")
    check(te["strength_error"][1] > te["strength_error"][0],
          f"a faster rate lies further from the reference: strength error {te['strength_error'][1]:.3g} at 400 /s "
          f"> {te['strength_error'][0]:.3g} at 100 /s")
    check(te["steps"][2] == te["steps"][1] and abs(te["dt_s"][2] / te["dt_s"][1] - 4.0) < 1e-12,
          f"mass scale 16 at 100 /s: the steps of 400 /s ({te['steps'][2]} vs {te['steps'][1]}), dt x 4")
    for k in ("youngs_modulus_Pa", "poisson_ratio", "strength_Pa", "failure_strain"):
        rel = abs(te[k][2] - te[k][1]) / abs(te[k][1])
        check(rel < 1e-6, f"mass scale 16 at 100 /s = 400 /s at mass scale 1: {k} within {rel:.1e}")
    # the scan: 5 realizations of the design's one speed, the subset [5]
    sc = {k: f["scan"][k][()] for k in f["scan"] if isinstance(f["scan"][k], h5py.Dataset)}
    check(list(sc["realizations"]) == [5] and sc["cpu_s"][0] > 0, f"scan rows {list(sc['realizations'])}, cpu {sc['cpu_s']}")
    rs = {k: f["resolution"][k][()] for k in f["resolution"]}
    check(list(rs["elements_across"]) == [6.0, 5.0] and list(rs["realizations"]) == [2, 2],
          f"resolution rows: elements across {list(rs['elements_across'])}, realizations {list(rs['realizations'])}")
    check(rs["particles"][1] < rs["particles"][0], f"5 across has fewer spheres than 6 ({list(rs['particles'])})")
    for k in ("cpu_s_per_impact", "calibration_cpu_s", "beam_youngs_modulus_Pa", "fixed_micro_youngs_modulus_Pa",
              "calibrated_youngs_modulus_Pa", "largest_mean"):
        check(np.all(np.isfinite(rs[k])) and np.all(rs[k] > 0), f"resolution {k} finite, > 0: {rs[k]}")
    check(rs["z_largest"][0] == 0.0, "the scale's own resolution against itself: z = 0")
    sp = {k: f["scan/speeds"][k][()] for k in f["scan/speeds"]}
    check(list(sp["speed_m_s"]) == [120.0] and 0 < sp["largest_mean"][0] <= 1 and sp["largest_se"][0] > 0,
          f"scan at 120 m/s: m_1 {sp['largest_mean']} +- {sp['largest_se']}")

# the --set overrides reached the elastic runs
with h5py.File(f"{data}/tradeoff/elastic/gear_pc6/dt0.5.h5") as g:
    txt = g["provenance"].attrs["params_toml"]
    txt = txt.decode() if isinstance(txt, bytes) else txt
    check('impact.scene.breaking = false' in txt, "the elastic run's parameters say breaking = false")
    check('impact.scene.integrator = "gear_pc6"' in txt, "... integrator gear_pc6")
    check(abs(g.attrs["dt_s"] / g.attrs["dt_critical_s"] - 0.5) < 1e-12, "... dt = 0.5 of its critical step")
    check(g.attrs["n_broken"] == 0, "... and nothing broke")
sys.exit(0 if ok else 1)
PYEOF
check "tradeoff.h5 and the elastic runs (the lines above)" /usr/bin/python3 "$TMP/check.py" "$T" "$DATA"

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
