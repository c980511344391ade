# Called by test_tradeoff.sh: TRADEOFF_H5 DATA_ROOT. Checks tradeoff.h5 and its elastic runs.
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
