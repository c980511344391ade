#!/usr/bin/python3
"""Fragment mass and size distributions of the velocity scan (SPEC §5.9) from a fragsim.fit artifact.

usage: fig10_mass_size.py --out STEM FIT.h5   (writes STEM.pdf and STEM.png)

Every speed of the scan at which some realization broke, or five of them spread evenly (first and
last included) when there are more, one colour per speed in both panels; the caption line says how
many speeds were shown and left out.
(a) the fragment mass distribution F(m): probability density per fragment of the mass fraction m
    (fragment mass over the sphere's mass) in logarithmic bins, realizations pooled, with its
    Poisson error; empty bins are not drawn. The power-law fit F = A m^-tau (binned Poisson
    likelihood) is drawn over its fitted range, the legend giving tau with its standard error
    (and the truncated-power-law MLE of tau); a fit whose status is not ok is named there with its
    status. The power-law range of the analysis (from a few sphere masses to max_mass) is shaded
    and the mean sphere mass 1/N marked (fragments of one sphere pile up in the first bin).
(b) the mass-weighted cumulative size distribution Q3(s), the mass fraction in fragments of size
    <= s (s = m^(1/3), the diameter of the sphere of equal mass over the specimen's D), as a step
    curve, with the two-parameter Weibull fit Q3 = 1 - exp(-(s/s_c)^k_s) dashed over its range;
    s_c and k_s in the legend with the bootstrap interval when there is one, otherwise the
    least-squares standard error (which understates the uncertainty of a cumulative curve).
"""
import numpy as np

from common import fit_group, fmt_param, open_artifact, panel_letter, parse_args, plt, save, speed_groups

MAX_SPEEDS = 5


def pick_speeds(n):
    """Indices of all speeds, or MAX_SPEEDS spread evenly (ends included)."""
    if n <= MAX_SPEEDS:
        return list(range(n))
    return sorted(set(int(round(x)) for x in np.linspace(0, n - 1, MAX_SPEEDS)))


def main():
    args = parse_args(__doc__, "the fragsim.fit artifact of the scan", count=1)
    path = args.inputs[0]
    with open_artifact(path, "fragsim.fit") as f:
        n_particles = int(f.attrs["n_particles"])
        edges = f["distributions/mass_bin_edges"][()]
        centre = f["distributions/mass_bin_centre"][()]
        range_min_particles = float(f.attrs["range_min_particles"])
        range_max_mass = float(f.attrs["range_max_mass"])
        speeds = [{
            "speed": float(g.attrs["speed_m_s"]), "R": int(g.attrs["n_realizations"]),
            "n": int(g.attrs["n_fragments"]),
            "density": g["density"][()], "density_se": g["density_se"][()],
            "q3_size": g["q3_size"][()], "q3": g["q3"][()],
            "pl": fit_group(g["power_law"]), "mle": fit_group(g["power_law_mle"]),
            "q3w": fit_group(g["q3_weibull"]),
        } for g in speed_groups(f)]
    # Speeds none of whose realizations broke have nothing to show: left out unless all are.
    broke = [d for d in speeds if d["pl"]["status"] != "not_fragmented"]
    pool = broke if broke else speeds
    chosen = [pool[k] for k in pick_speeds(len(pool))]
    if not chosen:
        raise SystemExit(f"{path}: no speeds in /distributions")

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11.0, 5.6), gridspec_kw={"width_ratios": [1.15, 1.0]})
    colours = plt.cm.viridis(np.linspace(0.0, 0.85, max(len(chosen), 1)))
    # (a) F(m)
    lo, hi = chosen[0]["pl"]["lo"], chosen[0]["pl"]["hi"]  # the same bins at every speed
    if hi > lo > 0:
        ax.axvspan(lo, hi, color="0.92", zorder=0,
                   label=f"power-law range: bins within {range_min_particles:g}/N to {range_max_mass:g}")
    ax.axvline(1.0 / n_particles, color="0.55", lw=0.8, ls=":", zorder=0, label=f"one sphere, m = 1/N (N = {n_particles})")
    any_points = drawn_fit = boot_any = False
    for d, c in zip(chosen, colours):
        ok = d["density"] > 0
        any_points |= bool(ok.any())
        pl = d["pl"]
        boot_any |= any(p["boot"] for p in pl["params"].values())
        if pl["status"] == "ok" and "tau" in pl["params"]:
            fit_text = f"$\\tau$ = {fmt_param(pl['params']['tau'])}"
            if d["mle"]["status"] == "ok" and "tau" in d["mle"]["params"]:
                fit_text += f" (MLE {fmt_param(d['mle']['params']['tau'])})"
        elif pl["params"]:
            fit_text = f"power law {pl['status']}: $\\tau$ = {fmt_param(pl['params']['tau'])}"
        else:
            fit_text = f"power law: {pl['status']}"
        label = f"{d['speed']:g} m/s ({d['n']} fragments, R = {d['R']}): {fit_text}"
        ax.errorbar(centre[ok], d["density"][ok], yerr=d["density_se"][ok], fmt="o-", ms=3.5, lw=1.0,
                    color=c, capsize=2, elinewidth=0.8, label=label, zorder=3)
        if pl["params"] and "tau" in pl["params"] and "amplitude" in pl["params"]:
            mm = np.geomspace(pl["lo"], pl["hi"], 50)
            y = pl["params"]["amplitude"]["value"] * mm ** (-pl["params"]["tau"]["value"])
            ax.plot(mm, y, color=c, lw=2.2, ls="-" if pl["status"] == "ok" else ":", alpha=0.55, zorder=4)
            drawn_fit = True
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(edges[0] / 1.3, 1.3)
    ax.set_xlabel("fragment mass fraction $m$")
    ax.set_ylabel("$F(m)$, probability density per fragment")
    if not any_points:
        ax.text(0.5, 0.5, "no fragments in any bin", transform=ax.transAxes, ha="center")
        ax.set_ylim(1e-3, 1e3)
    if drawn_fit:
        ax.plot([], [], color="0.3", lw=2.2, alpha=0.55, label="power-law fit $A\\,m^{-\\tau}$ over its range")
    ax.legend(fontsize=6.5, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=1, frameon=False)
    panel_letter(ax, 0)

    # (b) Q3(s)
    drawn_q3 = False
    for d, c in zip(chosen, colours):
        s, q = d["q3_size"], d["q3"]
        w = d["q3w"]
        if w["params"] and "s_c" in w["params"] and "k_s" in w["params"]:
            sc, ks = w["params"]["s_c"], w["params"]["k_s"]
            boot_any |= sc["boot"] or ks["boot"]
            fit_text = f"$s_c$ = {fmt_param(sc)}, $k_s$ = {fmt_param(ks)}"
            if w["status"] != "ok":
                fit_text = f"Weibull {w['status']}: " + fit_text
        else:
            fit_text = f"Weibull: {w['status']}"
        if s.size:
            xs = np.concatenate(([s[0]], s, [1.0]))
            ys = np.concatenate(([0.0], q, [q[-1]]))
            bx.step(xs, ys, where="post", color=c, lw=1.3, label=f"{d['speed']:g} m/s: {fit_text}")
        else:
            bx.plot([], [], color=c, label=f"{d['speed']:g} m/s: no fragments")
        if w["params"] and "s_c" in w["params"] and "k_s" in w["params"]:
            ss = np.geomspace(max(w["lo"], 1e-6), max(w["hi"], w["lo"] * 1.01, 1e-6), 80)
            yy = 1.0 - np.exp(-(ss / w["params"]["s_c"]["value"]) ** w["params"]["k_s"]["value"])
            bx.plot(ss, yy, color=c, lw=1.6, ls="--" if w["status"] == "ok" else ":", alpha=0.9)
            drawn_q3 = True
    smin = min((d["q3_size"].min() for d in chosen if d["q3_size"].size), default=0.05)
    bx.set_xscale("log")
    bx.set_xlim(smin / 1.3, 1.05)
    bx.set_ylim(0.0, 1.02)
    bx.set_xlabel("fragment size $s = m^{1/3}$ (equal-mass sphere diameter / $D$)")
    bx.set_ylabel("$Q_3(s)$, mass fraction in fragments of size $\\leq s$")
    if drawn_q3:
        bx.plot([], [], color="0.3", ls="--", lw=1.6, label="Weibull fit $1-\\exp[-(s/s_c)^{k_s}]$")
    bx.legend(fontsize=6.5, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=1, frameon=False)
    bx.grid(True, which="major", color="0.92", lw=0.6)
    panel_letter(bx, 1)
    note = (f"{len(chosen)} of {len(speeds)} speeds shown" if len(chosen) < len(speeds) else f"{len(speeds)} speed(s)")
    if broke and len(broke) < len(speeds):
        note += f" ({len(speeds) - len(broke)} in one piece at every realization left out)"
    elif not broke:
        note += " (none fragmented)"
    note += "; ± : standard errors (Fisher information for τ; least squares for $s_c$, $k_s$, which understate them)"
    if boot_any:
        note += "; [lo, hi]: bootstrap interval over realizations"
    fig.text(0.01, 0.005, note, fontsize=7.5, va="bottom")
    fig.tight_layout(rect=(0, 0.035, 1, 1))
    save(fig, args.out)


if __name__ == "__main__":
    main()
