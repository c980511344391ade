#!/usr/bin/python3
"""Regimes of the velocity scan (SPEC §5.8) from a fragsim.fit artifact.

usage: fig09_regimes.py --out STEM FIT.h5   (writes STEM.pdf and STEM.png)

(a) mass fractions of the largest fragment m_1 and of the second-largest m_2 (fractions of the
    sphere's mass) against the impact speed v_i: the mean over the realizations of each speed with
    its standard error (sd / sqrt(R); no bar with one realization), each realization as a faint
    point; the level of the "largest_level" rule as a dotted line;
(b) the average fragment mass M_2/M_1 (M_k = sum_i m_i^k - m_1^k, the largest fragment excluded)
    against v_i, the same way.
Each panel's y axis is logarithmic when its positive values span more than a decade, linear
otherwise.
Both panels: the threshold velocity v_th of the quoted rule (/threshold@rule) as a vertical line,
with its bootstrap interval over realizations as a band when it was bootstrapped; when its status
is not ok (at the lower or upper edge of the scan, or undefined) a note says so instead, with the
edge speed marked (dashed). The other rule's v_th, when ok, is a thin dotted line. Realizations
that stayed in one piece (m_2 = 0, M_2/M_1 = 0) cannot be drawn on a logarithmic axis; a note
below the panels counts them, and states v_th with its interval.
"""
import numpy as np

from common import open_artifact, panel_letter, parse_args, plt, save, threshold

RULE_TEXT = {"m2m1_peak": "peak of $M_2/M_1$", "largest_level": "$m_1$ falls below {level:g}"}


def threshold_note(t, level, min_r):
    """One line saying what v_th is (or why there is none)."""
    rule = RULE_TEXT[t["rule"]].format(level=level)
    if t["status"] == "ok":
        s = f"$v_{{th}}$ = {t['speed']:.4g} m/s ({rule})"
        if t["boot"]:
            s += f", bootstrap [{t['lo']:.4g}, {t['hi']:.4g}] m/s ({t['valid']} of {t['resamples']} replicates)"
        else:
            s += f", not bootstrapped (a speed has fewer than {min_r} realizations)"
        return s
    if t["status"] == "at_lower_edge":
        return f"$v_{{th}}$ ({rule}) at the lower edge of the scan: $v_{{th}} \\leq$ {t['speed']:.4g} m/s"
    if t["status"] == "at_upper_edge":
        return f"$v_{{th}}$ ({rule}) at the upper edge of the scan: $v_{{th}} \\geq$ {t['speed']:.4g} m/s"
    return f"$v_{{th}}$ ({rule}): {t['status']} (flat curve or a single speed)"


def draw_threshold(ax, t, alt, first):
    """v_th line and band (label only on the `first` panel's call), the edge mark, the other rule."""
    if t["status"] == "ok":
        if t["boot"] and t["hi"] > t["lo"]:
            ax.axvspan(t["lo"], t["hi"], color="0.85", zorder=0,
                       label="$v_{th}$ bootstrap interval" if first else None)
        ax.axvline(t["speed"], color="k", lw=1.3, zorder=1, label="$v_{th}$" if first else None)
    elif t["status"] in ("at_lower_edge", "at_upper_edge"):
        ax.axvline(t["speed"], color="k", lw=1.0, ls="--", zorder=1,
                   label=("$v_{th}$ at the " + t["status"].split("_")[1] + " edge (edge speed)") if first else None)
    if alt["status"] == "ok":
        ax.axvline(alt["speed"], color="0.4", lw=0.9, ls=":", zorder=1,
                   label=f"other rule ({alt['rule']}): {alt['speed']:.4g} m/s" if first else None)


def wants_log(*arrays):
    """Logarithmic axis when the positive values span more than a decade."""
    y = np.concatenate([a[a > 0] for a in arrays])
    return y.size > 0 and y.max() > 10.0 * y.min()


def series(ax, v, y_real, vs, mean, se, colour, marker, label, log, shift):
    """Faint points per realization (drawn `shift` m/s left of their speed, beside the mean),
    mean +- se per speed; zeros left out on a log axis. Returns how many values were left out."""
    keep = y_real > 0 if log else np.ones_like(y_real, bool)
    ax.plot(v[keep] - shift, y_real[keep], marker, color=colour, ms=3.5, alpha=0.45, mec="none", zorder=2)
    m_keep = mean > 0 if log else np.ones_like(mean, bool)
    ax.errorbar(vs[m_keep], mean[m_keep], yerr=np.where(se[m_keep] > 0, se[m_keep], np.nan),
                fmt=marker + "-", color=colour, ms=5.5, lw=1.3, capsize=3, zorder=3, label=label)
    return int(np.count_nonzero(~keep))


def main():
    args = parse_args(__doc__, "the fragsim.fit artifact of the scan", count=1)
    path = args.inputs[0]
    with open_artifact(path, "fragsim.fit") as f:
        r, g = f["realizations"], f["regimes"]
        v = r["speed_m_s"][()]
        largest, second, mm = r["largest"][()], r["second"][()], r["m2_over_m1"][()]
        vs = g["speed_m_s"][()]
        reg = {k: g[k][()] for k in ("largest_mean", "largest_se", "second_mean", "second_se",
                                     "m2_over_m1_mean", "m2_over_m1_se", "n_realizations", "n_not_fragmented")}
        level = float(f.attrs["largest_level"])
        min_r = int(f.attrs["bootstrap_min_realizations"])
        n_particles = int(f.attrs["n_particles"])
        t = threshold(f)
        alt = threshold(f, "largest_level" if t["rule"] == "m2m1_peak" else "m2m1_peak")

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10.0, 4.3), sharex=True)
    span = vs.max() - vs.min() if vs.size > 1 else 0.5 * max(vs.max(), 1.0)
    shift = 0.012 * span
    log_a = wants_log(largest, second, reg["largest_mean"], reg["second_mean"])
    log_b = wants_log(mm, reg["m2_over_m1_mean"])
    n_hidden = series(ax, v, largest, vs, reg["largest_mean"], reg["largest_se"], "C0", "o",
                      "largest fragment $m_1$", log_a, shift)
    n_hidden += series(ax, v, second, vs, reg["second_mean"], reg["second_se"], "C1", "s",
                       "second-largest fragment $m_2$", log_a, shift)
    n_hidden_mm = series(bx, v, mm, vs, reg["m2_over_m1_mean"], reg["m2_over_m1_se"], "C2", "D",
                         "$M_2/M_1$", log_b, shift)
    ax.axhline(level, color="C0", lw=0.8, ls=":", zorder=1, label=f"level $m_1$ = {level:g}")
    for k, (a, log) in enumerate(((ax, log_a), (bx, log_b))):
        draw_threshold(a, t, alt, k == 0)
        if log:
            a.set_yscale("log")
        a.set_xlabel("impact speed $v_i$ (m/s)")
        a.grid(True, which="major", color="0.92", lw=0.6)
    ax.set_ylabel("mass fraction of the sphere")
    if log_a:
        ax.set_ylim(top=1.5)
    else:
        ax.set_ylim(0.0, 1.12)
    if not log_b:
        bx.set_ylim(bottom=0.0, top=1.15 * bx.get_ylim()[1])
    bx.set_ylabel("average fragment mass $M_2/M_1$")
    pad = 0.07 * span if vs.size > 1 else 0.5 * span
    ax.set_xlim(vs.min() - pad, vs.max() + pad)

    panel_letter(ax, 0)
    panel_letter(bx, 1)
    r_text = (f"{int(reg['n_realizations'].min())}" if reg["n_realizations"].min() == reg["n_realizations"].max()
              else f"{int(reg['n_realizations'].min())}–{int(reg['n_realizations'].max())}")
    notes = [f"{vs.size} speed(s) × {r_text} realization(s), N = {n_particles} spheres; mean ± standard error, "
             "single realizations faint (drawn just left of their speed)",
             threshold_note(t, level, min_r)]
    n_one = int(reg["n_not_fragmented"].sum())
    hidden = [p for p, n in (("(a)", n_hidden), ("(b)", n_hidden_mm)) if n]
    if n_one:
        notes.append(f"{n_one} realization(s) in one piece: $m_2$ = $M_2/M_1$ = 0"
                     + (f" (not drawn on the logarithmic axis of {' and '.join(hidden)})" if hidden else ""))
    elif hidden:
        notes.append(f"zero values not drawn on the logarithmic axis of {' and '.join(hidden)}")
    if reg["n_realizations"].max() <= 1:
        notes.append("one realization per speed: no standard errors")
    fig.text(0.01, 0.005, "\n".join(notes), fontsize=7.5, va="bottom", ha="left")
    ax.legend(fontsize=7, loc="best")
    bx.legend(fontsize=7, loc="best")
    fig.tight_layout(rect=(0, 0.035 + 0.028 * len(notes), 1, 1))
    save(fig, args.out)


if __name__ == "__main__":
    main()
