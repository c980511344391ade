#!/usr/bin/python3
"""Disorder: F(m) near v_th for different Weibull shapes k of the beam thresholds (SPEC §5.10),
from one fragsim.fit artifact per shape.

usage: fig11_disorder.py --out STEM [--labels L1 L2 ...] FIT_1.h5 FIT_2.h5 ...
       (writes STEM.pdf and STEM.png; one label per file, e.g. "k = 3" "k = 10"; default: the file
       name)

For each artifact the scan speed nearest its threshold velocity v_th (the quoted rule,
/threshold@rule; the same speed as the report's \\fsSpeedNearVth): when v_th is at an edge of the
scan, the edge speed, and the middle speed of the scan when v_th is undefined; the legend says which.
(a) the fragment mass distribution F(m) at that speed (probability density per fragment of the
    mass fraction m, logarithmic bins, realizations pooled, Poisson errors; empty bins not drawn),
    one colour per shape, with the combined fit
    F = A m^-tau exp(-m/m_o) + w (k_l/m_l)(m/m_l)^(k_l-1) exp(-(m/m_l)^k_l)
    (binned Poisson likelihood) over its fitted range; a fit whose status is not ok is named in the
    legend (its curve dotted when it converged outside the plausible limits, none otherwise);
(b) the two terms of the fit separately: the power law with exponential cut-off (dashed) for the
    small fragments and the Weibull density of the large ones (dotted), over the data (faint;
    terms of a fit outside the plausible limits paler);
(c) a table of the fitted tau, m_o, m_l, k_l with their standard errors (inverse Fisher
    information, delta method for the positive parameters), the bootstrap interval over
    realizations in brackets when there is one, and the deviance per degree of freedom.
"""
import argparse
import os

import numpy as np

from common import fit_group, fmt_param, open_artifact, panel_letter, plt, save, speed_groups, threshold

SHOWN = ("tau", "m_o", "m_l", "k_l")
TEX = {"tau": "$\\tau$", "m_o": "$m_o$", "m_l": "$m_l$", "k_l": "$k_l$"}


def parse():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", required=True, help="output stem: writes STEM.pdf and STEM.png")
    p.add_argument("--labels", nargs="+", help="one label per fit artifact (default: the file names)")
    p.add_argument("inputs", nargs="*", help="fragsim.fit artifacts, one per Weibull shape k")
    a = p.parse_args()
    if a.labels and not a.inputs:
        # `--labels L1 L2 F1 F2`: argparse gave all four to --labels; as many labels as files.
        both = a.labels
        if len(both) % 2:
            p.error("--labels needs one label per fit artifact")
        a.labels, a.inputs = both[: len(both) // 2], both[len(both) // 2:]
    if not a.inputs:
        p.error("no fit artifact given")
    if a.labels and len(a.labels) != len(a.inputs):
        p.error(f"{len(a.labels)} labels for {len(a.inputs)} fit artifacts")
    if not a.labels:
        names = [os.path.basename(x) for x in a.inputs]
        if len(set(names)) < len(names):  # e.g. data/k3/fit.h5, data/k10/fit.h5
            names = [os.path.normpath(x) for x in a.inputs]
        a.labels = names
    return a


def read(path):
    """The speed nearest v_th of one fit artifact, its F(m) and combined fit."""
    with open_artifact(path, "fragsim.fit") as f:
        t = threshold(f)
        rule, status, vth = t["rule"], t["status"], t["speed"]
        groups = speed_groups(f)
        if not groups:
            raise SystemExit(f"{path}: no speeds in /distributions")
        speeds = np.array([float(g.attrs["speed_m_s"]) for g in groups])
        # As fit_artifact.cpp's \fsSpeedNearVth: the middle speed when undefined, else the nearest
        # (the edge speed at an edge; ties to the lower speed).
        k = (speeds.size - 1) // 2 if status == "undefined" else int(np.argmin(np.abs(speeds - vth)))
        g = groups[k]
        d = {"path": path, "rule": rule, "status": status, "vth": vth, "speed": speeds[k], "n_speeds": speeds.size,
             "R": int(g.attrs["n_realizations"]), "n": int(g.attrs["n_fragments"]),
             "n_particles": int(f.attrs["n_particles"]),
             "centre": f["distributions/mass_bin_centre"][()], "edges": f["distributions/mass_bin_edges"][()],
             "density": g["density"][()], "density_se": g["density_se"][()], "fit": fit_group(g["combined"])}
    return d


def has_curve(fit):
    return all(p in fit["params"] for p in ("tau", "m_o", "m_l", "k_l", "amplitude", "weibull_weight"))


def terms(fit, m):
    """The two terms of the combined law at m."""
    p = {k: v["value"] for k, v in fit["params"].items()}
    small = p["amplitude"] * m ** (-p["tau"]) * np.exp(-m / p["m_o"])
    x = m / p["m_l"]
    large = p["weibull_weight"] * (p["k_l"] / p["m_l"]) * x ** (p["k_l"] - 1.0) * np.exp(-x ** p["k_l"])
    return small, large


def speed_text(d):
    if d["status"] == "ok":
        return f"{d['speed']:g} m/s, the scan speed nearest $v_{{th}}$ = {d['vth']:.4g} m/s"
    if d["status"] in ("at_lower_edge", "at_upper_edge"):
        return f"{d['speed']:g} m/s, edge speed ($v_{{th}}$ at the {d['status'].split('_')[1]} edge of the scan)"
    return f"{d['speed']:g} m/s, middle of the scan ($v_{{th}}$ {d['status']})"


def main():
    args = parse()
    data = [read(p) for p in args.inputs]
    colours = [f"C{k % 10}" for k in range(len(data))]
    markers = ["o", "s", "D", "^", "v", "<", ">", "p"]

    n = len(data)
    fig = plt.figure(figsize=(11.0, 5.6 + 0.42 * n))
    gs = fig.add_gridspec(3, 2, height_ratios=[4.2, 0.25 + 0.17 * (n + 1), 0.35 + 0.25 * (n + 1)],
                          hspace=0.28, wspace=0.22)
    ax, bx = fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[0, 1])
    lx, tx = fig.add_subplot(gs[1, :]), fig.add_subplot(gs[2, :])
    ymin, ymax = np.inf, 0.0
    any_curve = False
    for i, (d, lab, c) in enumerate(zip(data, args.labels, colours)):
        mk = markers[i % len(markers)]
        ok = d["density"] > 0
        m, y, e = d["centre"][ok], d["density"][ok], d["density_se"][ok]
        if ok.any():
            ymin, ymax = min(ymin, y.min()), max(ymax, y.max())
        fit = d["fit"]
        status = "" if fit["status"] == "ok" else f"; combined fit: {fit['status']}"
        label = f"{lab}: {speed_text(d)} ({d['n']} fragments, R = {d['R']}){status}"
        ax.errorbar(m, y, yerr=e, fmt=mk, ms=4, color=c, capsize=2, elinewidth=0.8, label=label, zorder=3)
        bx.plot(m, y, mk, ms=3.5, color=c, alpha=0.3, mec="none", zorder=2)
        if has_curve(fit):
            any_curve = True
            mm = np.geomspace(fit["lo"], fit["hi"], 200)
            small, large = terms(fit, mm)
            ls = "-" if fit["status"] == "ok" else ":"
            ax.plot(mm, small + large, color=c, lw=1.5, ls=ls, zorder=4)
            alpha = 1.0 if fit["status"] == "ok" else 0.5
            bx.plot(mm, small, color=c, lw=1.4, ls="--", alpha=alpha, zorder=4)
            bx.plot(mm, large, color=c, lw=1.8, ls=":", alpha=alpha, zorder=4)
    if not np.isfinite(ymin):
        ymin, ymax = 1e-3, 1e3
    for a in (ax, bx):
        a.set_xscale("log")
        a.set_yscale("log")
        a.set_ylim(ymin / 8.0, ymax * 4.0)
        a.set_xlim(min(d["edges"][0] for d in data) / 1.3, 1.3)
        a.set_xlabel("fragment mass fraction $m$")
        a.set_ylabel("$F(m)$, probability density per fragment")
    if any_curve:
        ax.plot([], [], color="0.3", lw=1.5, label="combined fit over its range (dotted: out of limits)")
        bx.plot([], [], color="0.3", lw=1.4, ls="--", label="$A\\,m^{-\\tau}\\,e^{-m/m_o}$")
        bx.plot([], [], color="0.3", lw=1.8, ls=":", label="$w\\,(k_l/m_l)(m/m_l)^{k_l-1}\\,e^{-(m/m_l)^{k_l}}$")
        bx.legend(fontsize=7.5, loc="upper right")
    else:
        statuses = ", ".join(dict.fromkeys(d["fit"]["status"] for d in data))
        bx.text(0.97, 0.96, f"no combined fit with parameters\n(status: {statuses}): no terms to show",
                transform=bx.transAxes, ha="right", va="top", fontsize=9)
    lx.axis("off")
    handles, labels = ax.get_legend_handles_labels()
    proxy = [k for k, t in enumerate(labels) if t.startswith("combined fit over")]
    order = [k for k in range(len(labels)) if k not in proxy] + proxy
    lx.legend([handles[k] for k in order], [labels[k] for k in order], fontsize=7.5, loc="center", ncol=1,
              frameon=False)
    panel_letter(ax, 0)
    panel_letter(bx, 1)

    # (c) the parameters
    tx.axis("off")
    panel_letter(tx, 2, y=1.0)
    tx.text(0.035, 1.0, "combined fit at the speed of (a): ± standard error (inverse Fisher information), "
            "[lo, hi] bootstrap interval over realizations where there is one", transform=tx.transAxes,
            va="bottom", fontsize=7.5)
    cols = ["", "speed (m/s)", "status"] + [TEX[p] for p in SHOWN] + ["deviance / dof"]
    rows = []
    for d, lab in zip(data, args.labels):
        fit = d["fit"]
        row = [lab, f"{d['speed']:g}", fit["status"]]
        if has_curve(fit):
            row += [fmt_param(fit["params"][p]) for p in SHOWN]
            row.append(f"{fit['objective']:.3g} / {fit['dof']}")
        else:
            parts = [x.strip() for x in fit["note"].split(";") if x.strip()]
            note = "; ".join(dict.fromkeys(parts)) if parts else "no parameters"  # repeats dropped
            row += [note if len(note) <= 110 else note[:107] + "...", "", "", "", ""]
        rows.append(row)
    widths = [0.13, 0.075, 0.095] + [0.155] * len(SHOWN) + [0.08]
    table = tx.table(cellText=rows, colLabels=cols, colWidths=widths, loc="upper center", cellLoc="center",
                     bbox=(0, 0.0, 1, 0.92))
    table.auto_set_font_size(False)
    table.set_fontsize(7.0)
    for (r, cidx), cell in table.get_celld().items():
        cell.set_edgecolor("0.75")
        if r == 0:
            cell.set_facecolor("0.93")
        elif cidx >= 3 and not has_curve(data[r - 1]["fit"]):  # a note spanning the parameter columns
            cell.set_fill(False)
            cell.visible_edges = "LTB" if cidx == 3 else ("RTB" if cidx == len(cols) - 1 else "TB")
            if cidx == 3:
                cell.get_text().set_ha("left")
                cell.PAD = 0.03
    fig.subplots_adjust(left=0.07, right=0.98, top=0.96, bottom=0.02)
    save(fig, args.out)


if __name__ == "__main__":
    main()
