"""The impacts' numbers (SPEC §5.2) as report macros:

  impact.py --out impact.tex --shown IMPACT [--calibration C --specimen S] IMPACT...

The impact shown in the wave figure (--shown): \\fsImpSpeed, \\fsImpRealization,
\\fsImpWaveSpeed (m/s) with ...Se and ...PM (the front fit's standard error), \\fsImpWavePoints,
\\fsImpContactTime and \\fsImpHertzContactTime (µs), \\fsImpContactRatio (DEM / Hertz),
\\fsImpPeakForce (kN), \\fsImpBroken, \\fsImpBeams, \\fsImpEnergyBalance (largest relative error of
the energy balance), \\fsImpEndTime (µs), \\fsImpEndReason; \\fsImpHighestSpeed (the highest speed of
the impacts given with the shown one's Weibull shape: the secondary-cracks figure's).
Over all the impacts given: \\fsImpN, \\fsImpWaveN (those with a measured wave speed),
\\fsImpContactN (those with a measured contact time),
\\fsImpWaveSpeedMean with ...Se and ...PM (standard error over the impacts, sd/sqrt(n)),
\\fsImpContactTimeMean..., \\fsImpContactRatioMean..., \\fsImpEnergyBalanceMax; and
\\fsImpactTable (a table float, label tab:impacts): per speed the realizations, broken beams,
contact time against Hertz, wave speed, energy balance, end time (per Weibull shape k and
speed when the impacts hold more than one shape: cli.weibull_shape of their parameters).
With --calibration and --specimen: \\fsImpBarSpeed = sqrt(E / rho_b) of the calibrated E and the
sphere's bulk density (m/s), the continuum reference of the front speed.
A quantity an impact could not measure is recorded there as -1 and left out of the means.
"""
import math

import numpy as np

import texlib as t

US, KN = 1e6, 1e-3


def mean_se(values):
    v = [x for x in values if x is not None]
    if not v:
        return None, None, 0
    a = np.asarray(v, dtype=float)
    se = float(a.std(ddof=1) / math.sqrt(a.size)) if a.size >= 2 else None
    return float(a.mean()), se, a.size


def measured(x):
    return None if x is None or x < 0 or not math.isfinite(x) else float(x)


def summary(path):
    a = t.Artifact(path, "fragsim.impact")
    g = lambda name: a.attr("/", name)  # noqa: E731
    s = {
        "path": path,
        "speed": float(g("speed_m_s")),
        "realization": a.params().get("cli.realization"),
        "shape": a.params().get("cli.weibull_shape"),
        "wave": measured(g("wave_speed_m_s")),
        "wave_se": measured(g("wave_speed_stderr_m_s")),
        "wave_points": int(g("wave_points")),
        "contact": measured(g("contact_time_s")),
        "hertz": measured(g("hertz_contact_time_s")),
        "peak": measured(g("peak_plate_force_N")),
        "broken": int(g("n_broken")),
        "beams": int(g("n_beams")),
        "balance": float(g("energy_balance_max_rel_error")),
        "end": float(g("end_time_s")),
        "end_reason": t.text(g("end_reason")),
    }
    s["ratio"] = s["contact"] / s["hertz"] if s["contact"] and s["hertz"] else None
    a.file.close()
    return s


def main():
    def add(p):
        p.add_argument("--shown", required=True, help="the impact of the wave figure")
        p.add_argument("--calibration", help="calibration.h5 (for the bar speed)")
        p.add_argument("--specimen", help="specimen_sphere.h5 (for the bar speed)")
        p.add_argument("impacts", nargs="+", help="every impact artifact of the scan")

    args = t.parse_args(__doc__, add)
    m = t.Macros("fragsim impact macros (pipeline/report/impact.py; do not edit). Names: docs/report.md.")
    shown = summary(args.shown)
    every = [summary(p) for p in args.impacts]

    def with_se(name, value, se, scale=1.0):
        v = None if value is None else value * scale
        s = None if se is None else se * scale
        m.define(name, t.num(v, s))
        m.define(name + "Se", t.num(s, s) if s is not None else t.NA)
        m.define(name + "PM", t.pm(v, s))

    m.define("fsImpSpeed", t.plain(shown["speed"]))
    r = shown["realization"]
    m.define("fsImpRealization", str(r) if r is not None else t.NA)
    with_se("fsImpWaveSpeed", shown["wave"], shown["wave_se"])
    m.define("fsImpWavePoints", str(shown["wave_points"]))
    m.define("fsImpContactTime", t.num(shown["contact"] * US) if shown["contact"] else t.NA)
    m.define("fsImpHertzContactTime", t.num(shown["hertz"] * US) if shown["hertz"] else t.NA)
    m.define("fsImpContactRatio", t.num(shown["ratio"]))
    m.define("fsImpPeakForce", t.num(shown["peak"] * KN) if shown["peak"] else t.NA)
    m.define("fsImpBroken", str(shown["broken"]))
    m.define("fsImpBeams", str(shown["beams"]))
    m.define("fsImpEnergyBalance", t.num(shown["balance"]))
    m.define("fsImpEndTime", t.num(shown["end"] * US))
    m.define("fsImpEndReason", t.tex_text(shown["end_reason"]))

    same_shape = [s["speed"] for s in every if s["shape"] == shown["shape"]]
    m.define("fsImpHighestSpeed", t.plain(max(same_shape)) if same_shape else t.NA)
    m.define("fsImpN", str(len(every)))
    w, wse, wn = mean_se([s["wave"] for s in every])
    m.define("fsImpWaveN", str(wn))
    with_se("fsImpWaveSpeedMean", w, wse)
    c, cse, cn = mean_se([s["contact"] for s in every])
    m.define("fsImpContactN", str(cn))
    with_se("fsImpContactTimeMean", c, cse, US)
    q, qse, _ = mean_se([s["ratio"] for s in every])
    with_se("fsImpContactRatioMean", q, qse)
    m.define("fsImpEnergyBalanceMax", t.num(max(s["balance"] for s in every)))

    if args.calibration and args.specimen:
        cal = t.Artifact(args.calibration, "fragsim.calibration")
        spec = t.Artifact(args.specimen, "fragsim.specimen")
        e = cal.attr("macroscopic", "youngs_modulus_Pa")
        rho = spec.attr("/", "bulk_density_kg_m3")
        m.define("fsImpBarSpeed", t.num(math.sqrt(e / rho)))
    else:
        m.define("fsImpBarSpeed", t.NA)

    rows = []
    shapes = sorted({s["shape"] for s in every}, key=lambda k: (k is None, k or 0))
    for k in shapes:
        for v in sorted({s["speed"] for s in every if s["shape"] == k}):
            group = [s for s in every if s["speed"] == v and s["shape"] == k]
            b, bse, _ = mean_se([float(s["broken"]) for s in group])
            ct, ctse, _ = mean_se([s["contact"] * US if s["contact"] else None for s in group])
            h, _, _ = mean_se([s["hertz"] * US if s["hertz"] else None for s in group])
            ws, wsse, _ = mean_se([s["wave"] for s in group])
            end, _, _ = mean_se([s["end"] * US for s in group])
            quiet = sum(s["end_reason"] == "quiet" for s in group)
            shape = (t.plain(float(k)) if k is not None else t.NA) + " & " if len(shapes) > 1 else ""
            rows.append(f"{shape}{t.plain(v)} & {len(group)} & {t.pm(b, bse)} & {t.pm(ct, ctse)} & {t.num(h)} & "
                        f"{t.pm(ws, wsse)} & {t.num(max(s['balance'] for s in group))} & {t.num(end)} & {quiet} \\\\")
        if len(shapes) > 1 and k != shapes[-1]:
            rows.append("\\midrule")
    m.raw("\\newcommand{\\fsImpactTable}{%")
    m.raw("\\begin{table}[tbp]\\centering\\small")
    m.raw("\\caption{The impacts, per speed: means over the realizations $\\pm$ their standard error (none with one "
          "realization). Contact time: first contact until the plate force falls below 1\\,\\% of its peak; Hertz: "
          "an elastic sphere of the calibrated $E$, $\\nu$. Energy balance: the largest relative error over the "
          "run, worst realization. Quiet: runs that ended with no break for the quiet time (the others reached "
          "the time limit).}\\label{tab:impacts}")
    m.raw("\\begin{tabular}{" + "r" * (10 if len(shapes) > 1 else 9) + "}\\toprule")
    m.raw(("$k$ & " if len(shapes) > 1 else "") + "$v_i$ (m/s) & runs & broken beams & $t_c$ (\\textmu s) & Hertz (\\textmu s) & wave speed (m/s) & "
          "energy balance & end (\\textmu s) & quiet \\\\ \\midrule")
    for line in rows:
        m.raw(line)
    m.raw("\\bottomrule\\end{tabular}\\end{table}}")
    m.write(args.out)


if __name__ == "__main__":
    main()
