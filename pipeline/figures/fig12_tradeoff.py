#!/usr/bin/python3
"""The speed-accuracy map from a fragsim.tradeoff artifact.

usage: fig12_tradeoff.py --out STEM TRADEOFF.h5   (writes STEM.pdf and STEM.png)

(a) the elastic scene (unbreakable beams, realization 0): the rms error of the plate-force history
    against the Richardson-extrapolated reference, against the CPU seconds per simulated
    microsecond, one curve per integrator over its dt fractions (labelled); the reference's own
    error floor as a dotted line, errors below it (not resolved) drawn open at the floor; the
    Pareto front (no run both cheaper and more accurate) ringed, among the resolved runs;
(b) the breaking impact: each setting's largest |difference| from the reference ensemble's means
    (m_1, broken fraction, fragment count, dissipated fraction), in standard errors, against its
    CPU seconds per impact, one marker per knob; the significance level as a dashed line (above
    it a change is detectable with these realizations); the resolutions (spheres across D, each
    recalibrated, on its own specimens) against the scale's own, over m_1, broken fraction and
    dissipated fraction;
(c) the statistical error of the mean m_1 (standard error) against the CPU seconds of the
    reference ensemble's first n realizations, with the 1/sqrt(n) line through the last point;
(d) the calibration's tensile test: the larger relative error of Young's modulus and strength
    against the reference test (the slowest rate, mass scale 1), against the test's CPU seconds,
    one curve per knob (strain rate at mass scale 1; mass scale), each point labelled with its
    value; errors below 1e-6 (an unchanged result, 0, included) drawn open at that floor;
(e) the bootstrap standard error of v_th against the CPU seconds of the main design's scan with
    its first n realizations per speed (the bootstrapped subsets only), with the 1/sqrt(n) line
    through the last point;
(f) the same for tau at the ensemble speed (panel b's), or where the stage quotes it (/scan@tau_speed_m_s:
    the lowest speed where tau was bootstrapped, when it was not at the ensemble speed), against the
    same subsets' CPU seconds.
"""
import numpy as np
from matplotlib.ticker import FuncFormatter

from common import open_artifact, panel_letter, parse_args, plt, save
import schema  # noqa: E402  (pipeline/pylib, put on the path by common)

INTEGRATOR = {0: ("Verlet", "C0", "o"), 1: ("Gear PC6", "C3", "s")}
KNOB_STYLE = {
    "reference": ("reference (params/)", "k", "*"),
    "dt_fraction": ("Verlet dt / critical", "C0", "o"),
    "gear_dt_fraction": ("Gear PC6 dt / critical", "C3", "s"),
    "quiet_contact_times": ("quiet time / contact time", "C2", "^"),
    "neighbor_skin_diameters": ("neighbour skin / diameter", "C1", "D"),
}

TENSILE_KNOBS = {0: ("strain rate, mass scale 1", "C0", "o"), 1: ("mass scale", "C1", "s")}
PLAIN = FuncFormatter(lambda v, _: f"{v:.4g}")
ERROR_FLOOR = 1e-6  # tensile errors below this (an unchanged result: exactly 0) are drawn open at it


SCHEMA = "fragsim.tradeoff"


def columns(f, group):
    """The datasets of `group` as {name: array}, each checked against the schema ({} when the
    artifact has no such group)."""
    if group not in f:
        return {}
    return {k: schema.read(f, SCHEMA, f"{group}/{k}") for k, v in f[group].items() if hasattr(v, "shape")}


def attr(f, group, name):
    """Attribute `name` of `group`, checked declared by the schema."""
    return schema.attr(f[group], SCHEMA, group, name)


def empty_panel(ax, message):
    ax.text(0.5, 0.5, message, transform=ax.transAxes, ha="center", va="center", fontsize=9, color="0.3")
    ax.set_xticks([])
    ax.set_yticks([])


def frame_panel(ax, letter, xlabel, ylabel, title, loglog=True, legend_size=8):
    """A panel's axes (log-log by default), labels, title, legend and letter."""
    if loglog:
        ax.set_xscale("log")
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10, loc="right")
    ax.legend(fontsize=legend_size)
    panel_letter(ax, letter)


def tensile_panel(ax, te):
    """(d): max(relative error of E, of strength) against CPU seconds, one curve per knob."""
    ax.set_xlabel("CPU s per tensile test")
    ax.set_ylabel("max relative error of $E$, strength")
    ax.set_title("tensile test (calibration): rate, mass scale", fontsize=10, loc="right")
    if not len(te.get("knob", [])):
        empty_panel(ax, "no rows")
        return
    raw = np.maximum(te["youngs_modulus_error"], te["strength_error"])
    resolved = raw > ERROR_FLOOR
    err = np.where(resolved, raw, ERROR_FLOOR)
    for code, (name, colour, marker) in TENSILE_KNOBS.items():
        m = te["knob"] == code
        if not m.any():
            continue
        if code == 1:
            rates = np.unique(te["strain_rate_1_s"][m])
            if len(rates) == 1:
                name = f"mass scale, at {rates[0]:g}/s"
        order = np.argsort(te["value"][m])
        x, y, v, ok = te["cpu_s"][m][order], err[m][order], te["value"][m][order], resolved[m][order]
        ax.plot(x, y, color=colour, label=name)
        ax.plot(x[ok], y[ok], marker, color=colour)
        ax.plot(x[~ok], y[~ok], marker, mfc="none", color=colour)
        for xi, yi, vi in zip(x, y, v):
            label, offset = (f"{vi:g}/s", (4, 3)) if code == 0 else (f"×{vi:g}", (4, -9))  # apart where they meet
            ax.annotate(label, (xi, yi), textcoords="offset points", xytext=offset, fontsize=7, color=colour)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.legend(fontsize=8)


def se_panel(ax, n, cpu, se, message):
    """(e), (f): a bootstrap standard error against the CPU seconds of n realizations per speed,
    with the 1/sqrt(n) line through the last point; `message` when there is nothing to draw."""
    ax.set_xlabel("CPU s (scan, n realizations per speed)")
    if n is None or not len(n):
        empty_panel(ax, message)
        return
    order = np.argsort(n)
    n, cpu, se = n[order], cpu[order], se[order]
    ax.plot(cpu, se, "o-", color="k", label="scan, first n realizations")
    for xi, yi, ni in zip(cpu, se, n):
        ax.annotate(f"n={ni}", (xi, yi), textcoords="offset points", xytext=(4, 3), fontsize=7)
    line = se[-1] * np.sqrt(n[-1] / n)
    ax.plot(cpu, line, ":", color="0.5", label=r"$\propto 1/\sqrt{n}$")
    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis, values in ((ax.xaxis, cpu), (ax.yaxis, np.concatenate([se, line]))):
        if values.max() < 10 * values.min():  # less than a decade: plain numbers, not 1.2×10^-1
            axis.set_major_formatter(PLAIN)
            axis.set_minor_formatter(PLAIN)
    ax.legend(fontsize=8)


def main():
    args = parse_args(__doc__, "the tradeoff artifact", count=1)
    with open_artifact(args.inputs[0], "fragsim.tradeoff") as f:
        el = columns(f, "elastic")
        floor = float(attr(f, "elastic", "floor_force_rms_error"))
        en = columns(f, "ensemble")
        knob_names = str(attr(f, "ensemble", "knob_names")).split(",")
        significance = float(attr(f, "ensemble", "significance"))
        speed = float(attr(f, "ensemble", "speed_m_s"))
        re = columns(f, "realizations")
        te = columns(f, "tensile")
        sc = columns(f, "scan")
        rs = columns(f, "resolution")
        # tau's speed: the ensemble speed, or the lowest where tau was bootstrapped (the stage's choice)
        tau_speed = float(attr(f, "scan", "tau_speed_m_s")) if "scan" in f else 0.0
        tau_speed = tau_speed if tau_speed > 0 else speed
        ss = columns(f, "scan/speeds")

    fig, axes = plt.subplots(2, 3, figsize=(13.5, 8.4))
    axes = axes.ravel()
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
    frame_panel(ax, 0, "CPU s per simulated µs", "plate-force rms error (relative)", "elastic scene: integrator × dt")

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
    # resolution rows (recalibrated, own specimens): m_1, broken fraction, dissipated energy against
    # the scale's own resolution (the fragment count is not comparable across resolutions)
    if len(rs.get("elements_across", [])) > 1:
        z = np.max(np.abs([rs["z_largest"], rs["z_broken_fraction"], rs["z_dissipated_fraction"]]), axis=0)[1:]
        x = rs["cpu_s_per_impact"][1:]
        ax.plot(x, z, "v", color="C5", label="resolution (spheres across D)")
        for xi, yi, v in zip(x, z, rs["elements_across"][1:]):
            ax.annotate(f"{v:g}", (xi, yi), textcoords="offset points", xytext=(4, 3), fontsize=7, color="C5")
    ax.axhline(significance, color="0.3", ls="--", label=f"{significance:g} standard errors")
    r = int(en["realizations"][0])
    frame_panel(ax, 1, "CPU s per impact", "max |mean − reference| / standard error",
                f"breaking impact, {speed:g} m/s, {r} realizations each", loglog=False, legend_size=7)

    ax = axes[2]
    n, cpu, se = re["count"], re["cpu_s"], re["largest_se"]
    ax.plot(cpu, se, "o-", color="k", label="reference, first n realizations")
    for xi, yi, ni in zip(cpu, se, n):
        ax.annotate(f"n={ni}", (xi, yi), textcoords="offset points", xytext=(4, 3), fontsize=7)
    if len(n) and se[-1] > 0:
        line = se[-1] * np.sqrt(n[-1] / n)
        ax.plot(cpu, line, ":", color="0.5", label=r"$\propto 1/\sqrt{n}$")
    frame_panel(ax, 2, "CPU s (n impacts)", "standard error of mean $m_1$", "realizations")

    tensile_panel(axes[3], te)
    panel_letter(axes[3], 3)

    n_scan = sc.get("realizations", np.zeros(0, int))
    cpu_scan = sc.get("cpu_s", np.zeros(0))
    if not len(n_scan):
        se_panel(axes[4], None, None, None, "no rows")
    else:
        se = sc["vth_boot_se_m_s"]
        m = se > 0
        se_panel(axes[4], n_scan[m], cpu_scan[m], se[m], "v_th not bootstrapped at this scale")
    axes[4].set_ylabel("bootstrap standard error of $v_{th}$ (m/s)")
    axes[4].set_title("$v_{th}$: realizations per speed", fontsize=10, loc="right")
    panel_letter(axes[4], 4)

    if not len(ss.get("realizations", [])) or not len(n_scan):
        se_panel(axes[5], None, None, None, "no rows")
    else:
        at = np.isclose(ss["speed_m_s"], tau_speed) & (ss["tau_boot_se"] > 0)
        cpu_of = dict(zip(n_scan.tolist(), cpu_scan.tolist()))  # /scan row of the same n
        at &= np.array([int(r) in cpu_of for r in ss["realizations"]], dtype=bool)
        n = ss["realizations"][at]
        se_panel(axes[5], n, np.array([cpu_of[int(r)] for r in n]), ss["tau_boot_se"][at],
                 "tau not bootstrapped at this scale")
    axes[5].set_ylabel(r"bootstrap standard error of $\tau$")
    axes[5].set_title(rf"$\tau$ at {tau_speed:g} m/s: realizations per speed", fontsize=10, loc="right")
    panel_letter(axes[5], 5)
    fig.tight_layout()
    save(fig, args.out)


if __name__ == "__main__":
    main()
