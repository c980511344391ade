"""The calibration's numbers (SPEC §4 tensile test, §5.1) as report macros:

  calibration.py --out calibration.tex calibration.h5

From /macroscopic (the converged run): \\fsCalE, \\fsCalNu, \\fsCalStrength, \\fsCalFailureStrain,
each with ...Se and ...PM (value \\pm se), in GPa, 1, MPa and percent; \\fsCalELocal (the
extensometer modulus), \\fsCalRate (strain rate, 1/s), \\fsCalBarDensity; the targets (/targets):
\\fsCalTargetE, \\fsCalTargetETol, \\fsCalTargetStrength, \\fsCalTargetStrengthTol; the loop:
\\fsCalIterations, \\fsCalInitialEDeviation, \\fsCalInitialStrengthDeviation (percent); the
quasi-static check (/rate_check): \\fsCalCheckRates (the further rates), \\fsCalRateChangeE,
\\fsCalRateChangeStrength (percent, signed), \\fsCalRateTolerance (percent), \\fsCalQuasiStatic
(yes/no). The se's are those of docs/artifacts.md (one bar: no specimen-to-specimen scatter).
"""
import texlib as t

GPA, MPA, PCT = 1e-9, 1e-6, 100.0


def main():
    def add(p):
        p.add_argument("calibration")

    args = t.parse_args(__doc__, add)
    c = t.Artifact(args.calibration, "fragsim.calibration")
    m = t.Macros("fragsim calibration macros (pipeline/report/calibration.py; do not edit). Names: docs/report.md.")

    def with_se(name, value, se, scale):
        v, s = value * scale, se * scale
        m.define(name, t.num(v, s))
        m.define(name + "Se", t.num(s, s))
        m.define(name + "PM", t.pm(v, s))

    mac = "macroscopic"
    if int(c.attr("/", "converged")) != 1:
        t.fail(f"{c.path}: @converged is not 1")
    with_se("fsCalE", c.attr(mac, "youngs_modulus_Pa"), c.attr(mac, "youngs_modulus_se_Pa"), GPA)
    with_se("fsCalNu", c.attr(mac, "poisson_ratio"), c.attr(mac, "poisson_ratio_se"), 1.0)
    with_se("fsCalStrength", c.attr(mac, "strength_Pa"), c.attr(mac, "strength_se_Pa"), MPA)
    with_se("fsCalFailureStrain", c.attr(mac, "failure_strain"), c.attr(mac, "failure_strain_se"), PCT)
    m.define("fsCalELocal", t.num(c.attr(mac, "youngs_modulus_local_Pa") * GPA))
    m.define("fsCalRate", t.plain(float(c.attr(mac, "strain_rate_1_s"))))
    m.define("fsCalBarDensity", t.num(c.attr(mac, "bulk_density_kg_m3")))
    m.define("fsCalWindowPoints", str(int(c.attr(mac, "window_points"))))

    tg = "targets"
    m.define("fsCalTargetE", t.plain(c.attr(tg, "youngs_modulus_Pa") * GPA))
    m.define("fsCalTargetETol", t.plain(c.attr(tg, "youngs_modulus_tol_Pa") * GPA))
    m.define("fsCalTargetStrength", t.plain(c.attr(tg, "strength_Pa") * MPA))
    m.define("fsCalTargetStrengthTol", t.plain(c.attr(tg, "strength_tol_Pa") * MPA))

    m.define("fsCalIterations", str(int(c.attr("/", "n_iterations"))))
    m.define("fsCalInitialEDeviation", t.fixed(c.attr("iterations", "initial_youngs_modulus_rel_deviation") * PCT, 1))
    m.define("fsCalInitialStrengthDeviation", t.fixed(c.attr("iterations", "initial_strength_rel_deviation") * PCT, 1))
    e_iter = c.dataset("iterations/youngs_modulus_Pa")
    m.define("fsCalInitialE", t.num(float(e_iter[0]) * GPA) if e_iter.size else t.NA)
    s_iter = c.dataset("iterations/strength_Pa")
    m.define("fsCalInitialStrength", t.num(float(s_iter[0]) * MPA) if s_iter.size else t.NA)

    rc = "rate_check"
    rates = c.dataset("rate_check/strain_rate_1_s")
    m.define("fsCalCheckRates", ", ".join(t.plain(float(r)) for r in rates[1:]) if rates.size > 1 else t.NA)
    m.define("fsCalRateChangeE", t.fixed(c.attr(rc, "youngs_modulus_rel_change") * PCT, 2) if rates.size > 1 else t.NA)
    m.define("fsCalRateChangeStrength", t.fixed(c.attr(rc, "strength_rel_change") * PCT, 2) if rates.size > 1 else t.NA)
    m.define("fsCalRateTolerance", t.plain(c.attr(rc, "tolerance") * PCT))
    m.define("fsCalQuasiStatic", "yes" if int(c.attr(rc, "quasi_static")) == 1 else "no")
    m.write(args.out)


if __name__ == "__main__":
    main()
