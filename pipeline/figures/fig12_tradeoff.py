#!/usr/bin/python3
"""The speed-accuracy map (issue 11) from a fragsim.tradeoff artifact.

usage: fig12_tradeoff.py --out STEM TRADEOFF.h5   (writes STEM.pdf and STEM.png)

(a) the elastic scene (unbreakable beams, realization 0): the rms error of the plate-force history
    against the Richardson-extrapolated reference, against the CPU seconds per simulated
    microsecond, one curve per integrator over its dt fractions (labelled); the reference's own
    error floor as a dotted line, errors below it (not resolved) drawn open at the floor; the
    Pareto front (no run both cheaper and more accurate) ringed, among the resolved runs;
(b) the breaking impact: each setting's largest |difference| from the reference ensemble's means
    (m_1, broken fraction, fragment count, dissipated fraction), in standard errors, against its
    CPU seconds per impact, one marker per knob; the significance level as a dashed line (above
    it a change is detectable with these realizations);
(c) the statistical error of the mean m_1 (standard error) against the CPU seconds of the
    reference ensemble's first n realizations, with the 1/sqrt(n) line through the last point.
"""
import numpy as np

from common import open_artifact, panel_letter, parse_args, plt, save, text_attr

INTEGRATOR = {0: ("Verlet", "C0", "o"), 1: ("Gear PC6", "C3", "s")}
KNOB_STYLE = {
    "reference": ("reference (params/)", "k", "*"),
    "dt_fraction": ("Verlet dt / critical", "C0", "o"),
    "gear_dt_fraction": ("Gear PC6 dt / critical", "C3", "s"),
    "quiet_contact_times": ("quiet time / contact time", "C2", "^"),
    "neighbor_skin_diameters": ("neighbour skin / diameter", "C1", "D"),
}


def main():
    args = parse_args(__doc__, "the tradeoff artifact", count=1)
    with open_artifact(args.inputs[0], "fragsim.tradeoff") as f:
        el = {k: f["elastic"][k][()] for k in f["elastic"]}
        floor = float(f["elastic"].attrs["floor_force_rms_error"])
        en = {k: f["ensemble"][k][()] for k in f["ensemble"]}
        knob_names = text_attr(f["ensemble"], "knob_names").split(",")
        significance = float(f["ensemble"].attrs["significance"])
        speed = float(f["ensemble"].attrs["speed_m_s"])
        re = {k: f["realizations"][k][()] for k in f["realizations"]}

    fig, axes = plt.subplots(1, 3, figsize=(13.5, 4.2))
    ax = axes[0]
    cost = el["cpu_s"] / (el["simulated_s"] * 1e6)
    # an error below the reference's own (the floor) is not resolved: drawn open, at the floor
    resolved = el["force_rms_error"] > floor
    err = np.where(resolved, el["force_rms_error"], floor)
    for code, (name, colour, marker) in INTEGRATOR.items():
        m = el["integrator"] == code
        if not m.any():
            continue
        order = np.argsort(el["dt_fraction"][m])
        x, y, fr, ok = cost[m][order], err[m][order], el["dt_fraction"][m][order], resolved[m][order]
        ax.plot(x, y, color=colour, label=name)
        ax.plot(x[ok], y[ok], marker, color=colour)
        ax.plot(x[~ok], y[~ok], marker, mfc="none", color=colour)
        for xi, yi, fi in zip(x, y, fr):
            ax.annotate(f"{fi:.2g}", (xi, yi), textcoords="offset points", xytext=(4, 3), fontsize=7, color=colour)
    front = el["pareto"].astype(bool)  # the tradeoff stage's (analysis::pareto_front, resolved runs)
    ax.plot(cost[front], err[front], "o", ms=12, mfc="none", mec="0.3", label="Pareto front")
    ax.axhline(max(floor, 1e-16), color="0.5", ls=":", label="reference floor")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("CPU s per simulated µs")
    ax.set_ylabel("plate-force rms error (relative)")
    ax.set_title("elastic scene: integrator × dt", fontsize=10, loc="right")
    ax.legend(fontsize=8)
    panel_letter(ax, 0)

    ax = axes[1]
    for k, name in enumerate(knob_names):
        m = en["knob"] == k
        if not m.any():
            continue
        if name.startswith("preset_"):
            label, colour, marker = ("preset " + name[len("preset_"):], "C4", "P" if "fast" in name else "X")
        else:
            label, colour, marker = KNOB_STYLE.get(name, (name, "0.3", "x"))
        x, y = en["cpu_s_per_impact"][m], en["max_abs_z"][m]
        ax.plot(x, y, marker, color=colour, ms=8 if name == "reference" else 6, label=label)
        if name != "reference" and not name.startswith("preset_"):
            for xi, yi, v in zip(x, y, en["value"][m]):
                ax.annotate(f"{v:g}", (xi, yi), textcoords="offset points", xytext=(4, 3), fontsize=7, color=colour)
    ax.axhline(significance, color="0.3", ls="--", label=f"{significance:g} standard errors")
    ax.set_xlabel("CPU s per impact")
    ax.set_ylabel("max |mean − reference| / standard error")
    r = int(en["realizations"][0])
    ax.set_title(f"breaking impact, {speed:g} m/s, {r} realizations each", fontsize=10, loc="right")
    ax.legend(fontsize=7)
    panel_letter(ax, 1)

    ax = axes[2]
    n, cpu, se = re["count"], re["cpu_s"], re["largest_se"]
    ax.plot(cpu, se, "o-", color="k", label="reference, first n realizations")
    for xi, yi, ni in zip(cpu, se, n):
        ax.annotate(f"n={ni}", (xi, yi), textcoords="offset points", xytext=(4, 3), fontsize=7)
    if len(n) and se[-1] > 0:
        line = se[-1] * np.sqrt(n[-1] / n)
        ax.plot(cpu, line, ":", color="0.5", label=r"$\propto 1/\sqrt{n}$")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("CPU s (n impacts)")
    ax.set_ylabel("standard error of mean $m_1$")
    ax.set_title("realizations", fontsize=10, loc="right")
    ax.legend(fontsize=8)
    panel_letter(ax, 2)
    fig.tight_layout()
    save(fig, args.out)


if __name__ == "__main__":
    main()
