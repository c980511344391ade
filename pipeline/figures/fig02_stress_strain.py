#!/usr/bin/python3
"""Stress–strain curves of the calibrated bar (SPEC §5.1) from a fragsim.calibration artifact.

usage: fig02_stress_strain.py --out STEM CALIBRATION.h5   (writes STEM.pdf and STEM.png)

(a) stress vs gauge strain at every rate of the quasi-static check, the least-squares E line over
    its window, the strength (peak) marked, the target strength band;
(b) lateral vs local axial strain (middle-third extensometer) with the nu fit.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from common import open_artifact, parse_args, save  # noqa: E402
import schema  # noqa: E402  (pipeline/pylib, put on the path by common)

SCHEMA = "fragsim.calibration"


def attrs(f, group):
    """Every attribute of `group` ("/" the root), each checked declared by the schema."""
    obj = f if group == "/" else f[group]
    return {k: schema.attr(obj, SCHEMA, group, k) for k in obj.attrs}


def main(path, stem):
    with open_artifact(path, SCHEMA) as f:
        n_rates = int(schema.attr(f["curves"], SCHEMA, "curves", "n_rates"))
        curves = []
        for k in range(n_rates):
            g = f"curves/rate_{k}"
            curves.append({name: schema.read(f, SCHEMA, f"{g}/{name}") for name in f[g]} | {"attrs": attrs(f, g)})
        targets = attrs(f, "targets")
        beams = attrs(f, "beams")
        rc = attrs(f, "rate_check")
        n_it = int(schema.attr(f, SCHEMA, "/", "n_iterations"))

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10.0, 4.2), gridspec_kw={"width_ratios": [1.6, 1.0]})
    colours = ["C0", "C1", "C2", "C3"]
    st, st_tol = targets["strength_Pa"] * 1e-6, targets["strength_tol_Pa"] * 1e-6
    ax.axhspan(st - st_tol, st + st_tol, color="0.85", zorder=0, label=f"target strength {st:.0f} ± {st_tol:.0f} MPa")
    for k, c in enumerate(curves):
        a = c["attrs"]
        col = colours[k % len(colours)]
        eps, sig = 100.0 * c["strain"], 1e-6 * c["stress_Pa"]
        ax.plot(eps, sig, color=col, lw=1.3, ls="-" if k == 0 else "--",
                label=f"{a['strain_rate_1_s']:g} /s: E = {a['youngs_modulus_Pa'] * 1e-9:.3f} ± "
                      f"{a['youngs_modulus_se_Pa'] * 1e-9:.3f} GPa, "
                      f"$\\sigma_c$ = {a['strength_Pa'] * 1e-6:.1f} MPa at "
                      f"$\\varepsilon_f$ = {100 * a['failure_strain']:.3f} %")
        w = c["in_window"].astype(bool)
        e_line = np.array([0.0, 1.15 * a["failure_strain"]])
        ax.plot(100.0 * e_line, 1e-6 * (a["stress_intercept_Pa"] + a["youngs_modulus_Pa"] * e_line),
                color=col, lw=0.8, ls=":")
        if k == 0:
            lo, hi = a["window_lower_fraction"], a["window_upper_fraction"]
            window = (eps[w], sig[w], f"E fit window ({100 * lo:.0f}–{100 * hi:.0f} % of peak), {a['strain_rate_1_s']:g} /s")
        p = int(a["peak_index"])
        ax.plot(eps[p], sig[p], "v", ms=7, color=col, mec="k")
        ez, el = 100.0 * c["strain_zz"], 100.0 * c["strain_lateral"]
        bx.plot(ez[w], el[w], ".", ms=3, color=col, label=f"{a['strain_rate_1_s']:g} /s")
        zl = np.array([0.0, ez[w].max()])
        bx.plot(zl, a["lateral_intercept"] * 100.0 - a["poisson_ratio"] * zl, color=col, lw=0.9,
                label=f"$\\nu$ = {a['poisson_ratio']:.4f} ± {a['poisson_ratio_se']:.4f}")
    ax.plot(window[0], window[1], ".", ms=2.5, color="k", label=window[2])
    ax.plot([], [], "v", color="0.5", mec="k", label="strength (peak stress)")
    ax.set_xlabel("gauge strain $\\varepsilon$ (%)")
    ax.set_ylabel("stress $\\sigma$ (MPa)")
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0)
    ax.set_title(f"(a) tensile test, calibrated beams ({n_it} iterations): "
                 f"$E_b$ = {beams['youngs_modulus_Pa'] * 1e-9:.3f} GPa, "
                 f"$\\varepsilon_0$ = {beams['strain_threshold_scale']:.4f}", fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    ax.text(0.98, 0.04, f"rate check: ΔE = {100 * rc['youngs_modulus_rel_change']:+.2f} %, "
                        f"Δσ$_c$ = {100 * rc['strength_rel_change']:+.2f} %",
            transform=ax.transAxes, ha="right", fontsize=8)
    bx.set_xlabel("local axial strain $\\varepsilon_{zz}$ (%)")
    bx.set_ylabel("lateral strain $(\\varepsilon_{xx}+\\varepsilon_{yy})/2$ (%)")
    bx.set_title("(b) lateral contraction, middle third (fit window)", fontsize=9)
    bx.legend(fontsize=7)
    fig.tight_layout()
    save(fig, stem)


if __name__ == "__main__":
    args = parse_args(__doc__, "one input artifact", count=1)
    main(args.inputs[0], args.out)
