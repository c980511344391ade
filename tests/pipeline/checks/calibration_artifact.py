# Called by test_calibrate.sh: CALIBRATION_H5 SPECIMEN_BAR_H5 BEAMS_TOML. Assertions on
# calibration.h5.
import math, sys, tomllib
import h5py, numpy as np

cal_path, spec_path, beams_toml = sys.argv[1:4]
beams = tomllib.load(open(beams_toml, "rb"))  # the law and (P5) reading the calibration must keep
fails = 0
def check(desc, ok):
    global fails
    print(("   ok: " if ok else "   FAIL: ") + desc)
    fails += not ok

f = h5py.File(cal_path, "r")
spec = h5py.File(spec_path, "r")
check("schema fragsim.calibration v1", f.attrs["fragsim_schema"] == "fragsim.calibration"
      and int(f.attrs["fragsim_schema_version"]) == 1)
prov = f["provenance"].attrs
params = dict(line.split(" = ", 1) for line in prov["params_toml"].splitlines())
stop_fraction = float(params["calibrate.test.stop_fraction"])
check("provenance: stage calibrate, input = the bar specimen by its content hash",
      prov["stage"] == "calibrate" and prov["inputs"].split()[0] == spec["provenance"].attrs["content_hash"])
check("converged flag set", int(f.attrs["converged"]) == 1)

# Targets of SPEC §3, independent of params/calibrate.toml.
E_T, E_TOL, S_T, S_TOL, NU_T, NU_TOL = 7.4e9, 0.5e9, 110e6, 10e6, 0.2, 0.03
t = f["targets"].attrs
check("recorded targets are SPEC §3's", (t["youngs_modulus_Pa"], t["youngs_modulus_tol_Pa"], t["strength_Pa"],
      t["strength_tol_Pa"], t["poisson_ratio"], t["poisson_ratio_tol"]) == (E_T, E_TOL, S_T, S_TOL, NU_T, NU_TOL)
      and t["poisson_knob"] == "beam_diameter")
m = f["macroscopic"].attrs
print(f"   E = {m['youngs_modulus_Pa']/1e9:.4f} +- {m['youngs_modulus_se_Pa']/1e9:.4f} GPa, nu = {m['poisson_ratio']:.4f}"
      f" +- {m['poisson_ratio_se']:.4f}, strength = {m['strength_Pa']/1e6:.2f} MPa, eps_f = {m['failure_strain']:.5f}")
check("E within 7.4 +- 0.5 GPa", abs(m["youngs_modulus_Pa"] - E_T) <= E_TOL)
check("strength within 110 +- 10 MPa", abs(m["strength_Pa"] - S_T) <= S_TOL)
check("nu within 0.20 +- 0.03", abs(m["poisson_ratio"] - NU_T) <= NU_TOL)
check("the bar failed (curve fell below the stop fraction after its peak)", int(m["failed"]) == 1)
check("uncertainties positive and finite", all(0 < m[k] < math.inf for k in
      ("youngs_modulus_se_Pa", "poisson_ratio_se", "strength_se_Pa", "failure_strain_se")))

it = f["iterations"]
n = int(f.attrs["n_iterations"])
E, S = it["youngs_modulus_Pa"][()], it["strength_Pa"][()]
Eb, Gb = it["beam_youngs_modulus_Pa"][()], it["beam_shear_modulus_Pa"][()]
e0, th0 = it["strain_threshold_scale"][()], it["rotation_threshold_scale_rad"][()]
d, nu = it["beam_diameter_m"][()], it["poisson_ratio"][()]
within = it["within_targets"][()]
check(f"iterations table: {n} rows in every column", n >= 1 and all(it[k].shape == (n,) for k in it))
check("only the last iteration is within the targets", within[-1] == 1 and not within[:-1].any())
check("iteration 1 ran the study's micro parameters (E_b = G_b = 6 GPa, eps0 = 0.02, theta0 = 3 deg)",
      Eb[0] == 6e9 and Gb[0] == 6e9 and e0[0] == 0.02 and abs(th0[0] - math.radians(3.0)) < 1e-15)
print(f"   iteration 1 vs targets: E {100*(E[0]/E_T-1):+.1f} %, strength {100*(S[0]/S_T-1):+.1f} %")
ia = it.attrs
check("initial deviations recorded", abs(ia["initial_youngs_modulus_rel_deviation"] - (E[0]/E_T - 1)) < 1e-12
      and abs(ia["initial_strength_rel_deviation"] - (S[0]/S_T - 1)) < 1e-12)
ok_rule = True
def alpha_of(v):  # lattice model of tensile.hpp: nu = (1 - alpha)/(4 + alpha)
    return (1 - 4 * v) / (1 + v)
def shape(a):
    return (2 + 3 * a) / (4 + a)
for k in range(n - 1):
    a = max(alpha_of(nu[k]), 1e-3)
    step = min(max(math.sqrt(alpha_of(NU_T) / a), 0.5), 2.0)
    fe = E_T / (E[k] * step**2 * shape(a * step**2) / shape(a))
    fs = S_T / (S[k] * E_T / E[k])
    ok_rule &= math.isclose(d[k+1], d[k]*step, rel_tol=1e-12)
    ok_rule &= math.isclose(Eb[k+1], Eb[k]*fe, rel_tol=1e-12) and math.isclose(Gb[k+1], Gb[k]*fe, rel_tol=1e-12)
    ok_rule &= math.isclose(e0[k+1], e0[k]*fs, rel_tol=1e-12) and math.isclose(th0[k+1], th0[k]*fs, rel_tol=1e-12)
check("update rule: d *= sqrt(alpha_t/alpha(nu)); E_b, G_b *= E_t/E(d'); eps0, theta0 *= sigma_t/(sigma E_t/E)", ok_rule)
check("last row = macroscopic figures", E[-1] == m["youngs_modulus_Pa"] and S[-1] == m["strength_Pa"])
b = f["beams"].attrs
check("calibrated /beams = last iteration's micro parameters",
      (b["youngs_modulus_Pa"], b["shear_modulus_Pa"], b["strain_threshold_scale"], b["rotation_threshold_scale_rad"])
      == (Eb[-1], Gb[-1], e0[-1], th0[-1]) and b["weibull_shape"] == 3.0 and b["diameter_m"] == d[-1]
      and d[0] == 5e-4 and b["bending_variant"] == beams["elastic"]["bending_variant"]
      and b["strain_term"] == beams["thresholds"]["strain_term"])

# Curves and the quasi-static check.
nr = int(f["curves"].attrs["n_rates"])
rates = f["rate_check/strain_rate_1_s"][()]
check(f"{nr} rates recorded (>= 2), the check rates slower than the calibration rate",
      nr >= 2 and len(rates) == nr and all(r < rates[0] for r in rates[1:]))
curves = [f[f"curves/rate_{k}"] for k in range(nr)]
units_ok = all(g[d].attrs["units"] == u for g in curves for d, u in
               (("time_s", "s"), ("strain", "1"), ("stress_Pa", "Pa"), ("strain_lateral", "1"), ("broken_beams", "1")))
check("curve datasets carry their units", units_ok)
for k, g in enumerate(curves):
    a = g.attrs
    s, e, w = g["stress_Pa"][()], g["strain"][()], g["in_window"][()].astype(bool)
    tm = g["time_s"][()]
    p = int(np.argmax(s))
    check(f"rate {a['strain_rate_1_s']:g}: >= 50 records, time increasing, strain ~ rate t",
          len(s) >= 50 and np.all(np.diff(tm) > 0) and np.allclose(e[1:], a["strain_rate_1_s"] * tm[1:], rtol=1e-6))
    check(f"rate {a['strain_rate_1_s']:g}: stopped after the peak below the stop fraction, beams broken",
          int(a["failed"]) == 1 and s[-1] < stop_fraction * s[p] and g["broken_beams"][-1] > 0)
    slope = np.polyfit(e[w], s[w], 1)[0]
    check(f"rate {a['strain_rate_1_s']:g}: E = least squares over the window, peak = argmax",
          w.sum() >= 5 and math.isclose(slope, a["youngs_modulus_Pa"], rel_tol=1e-9) and p == int(a["peak_index"])
          and s[p] == a["strength_Pa"] and np.all(s[w] >= a["window_lower_fraction"] * s[p]) and np.all(s[w] <= a["window_upper_fraction"] * s[p]))
    check(f"rate {a['strain_rate_1_s']:g}: rate_check columns = curve analysis",
          f["rate_check/youngs_modulus_Pa"][k] == a["youngs_modulus_Pa"] and f["rate_check/strength_Pa"][k] == a["strength_Pa"])
rc = f["rate_check"].attrs
dE = [curves[k].attrs["youngs_modulus_Pa"] / curves[0].attrs["youngs_modulus_Pa"] - 1 for k in range(1, nr)]
dS = [curves[k].attrs["strength_Pa"] / curves[0].attrs["strength_Pa"] - 1 for k in range(1, nr)]
check("rate-sensitivity figures = relative changes between the curves",
      math.isclose(rc["youngs_modulus_rel_change"], max(dE, key=abs), rel_tol=1e-9, abs_tol=1e-15)
      and math.isclose(rc["strength_rel_change"], max(dS, key=abs), rel_tol=1e-9, abs_tol=1e-15))
check("quasi_static flag consistent with the tolerance", int(rc["quasi_static"]) ==
      int(abs(rc["youngs_modulus_rel_change"]) <= rc["tolerance"] and abs(rc["strength_rel_change"]) <= rc["tolerance"]))
print(f"   rate check: E {100*rc['youngs_modulus_rel_change']:+.2f} %, strength {100*rc['strength_rel_change']:+.2f} %"
      f" (tolerance {100*rc['tolerance']:.0f} %, quasi_static = {int(rc['quasi_static'])})")
sys.exit(1 if fails else 0)
