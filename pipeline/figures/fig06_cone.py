#!/usr/bin/python3
"""Cone (SPEC §5.5): vertical meridional cuts at three stages of the damage, showing the ring of
shear failure at the contact disc and the detaching cone fragments.

usage: fig06_cone.py --out STEM IMPACT.h5 FRAGMENTS.h5
       (one fragsim.impact artifact with snapshots, i.e. realization 0, and its fragsim.fragments)

The spheres whose initial position lies in a slab of thickness 3 d (d the mean sphere diameter)
through the load axis (the vertical line through the initial centre of mass), in the x–z plane,
drawn at their positions in three snapshots (/snapshots, every snapshot_interval_steps), as discs
of their true size coloured by the fragment they end up in (the fragments artifact): the nine
largest fragments in distinct colours (fragment 1 = the largest: blue, then orange, green, red,
...; the same colours in every fragment figure), further fragments of at least
n_small = max(3, N/2000) spheres (N spheres in all) in a cycled pastel palette, smaller fragments
and single spheres light grey. Black dots: the beams of
the slab broken up to the snapshot, at the midpoint of their two spheres in that snapshot.
Horizontal: x relative to the load axis, vertical: height above the plate (mm), equal aspect;
one window for all panels, 1.6 R either side of the axis (R the specimen's radius); spheres
flying farther leave it.
The stages are the snapshots at which the fraction of all breaks reached first passes 25 %, 60 %
and 95 % (the next later snapshot where two coincide; the last ones when the damage is over before
the first snapshot), labelled with their time since first contact and that fraction.
An artifact without snapshots (realizations other than 0) gives a figure that says so.
"""
import numpy as np
from matplotlib.lines import Line2D

from common import (MM, US, cut_coords, discs, fragment_colours, fragment_legend, in_slab, letter, load_axis,
                    open_pair, parse_args, read_pair, plt, save, slab_half_width, speed_label)

SLAB_DIAMETERS = 3.0
TARGETS = (0.25, 0.60, 0.95)  # fractions of all breaks: early, middle, late


def pick_stages(times, t_fc, break_times):
    """Indices into `times` (ascending) of the early, middle and late stage (fewer if fewer exist)."""
    cand = [k for k in range(len(times)) if times[k] > t_fc]
    if not cand:
        cand = list(range(len(times)))
    if len(cand) <= len(TARGETS):
        return cand
    if len(break_times) == 0:  # no damage: evenly over the run
        return [cand[int(round(q * (len(cand) - 1)))] for q in (0.0, 0.5, 1.0)]
    frac = np.array([(break_times <= times[k]).mean() for k in cand])
    chosen = []
    for i, target in enumerate(TARGETS):
        left = len(TARGETS) - i  # stages still to place, this one included
        hits = [j for j in range(len(cand)) if frac[j] >= target]
        j = hits[0] if hits else len(cand) - 1
        if chosen:
            j = max(j, chosen[-1] + 1)
        j = min(j, len(cand) - left)  # leave room for the later stages
        chosen.append(j)
    return [cand[j] for j in chosen]


def main():
    args = parse_args(__doc__, "IMPACT.h5 FRAGMENTS.h5", count=2)
    ipath, fpath = args.inputs
    with open_pair(ipath, fpath) as (f, g):
        A, x0, radius, mass, end_i, end_j, fragment, counts, fractions, n_frag = read_pair(f, g)
        bt = f["breaks/time_s"][()]
        bbeam = f["breaks/beam"][()].astype(np.int64)
        snaps = []
        if "snapshots" in f:
            for name in sorted(f["snapshots"]):
                snaps.append((float(f["snapshots"][name].attrs["time_s"]), name))
        times = [t for t, _ in snaps]
        t_fc = max(float(A["first_contact_time_s"]), 0.0)
        stages = pick_stages(times, t_fc, bt)
        pos = [f["snapshots"][snaps[k][1]]["position_m"][()] for k in stages]

    n = len(x0)
    v = float(A["speed_m_s"])
    if not stages:
        fig, ax = plt.subplots(figsize=(7.0, 2.5))
        ax.axis("off")
        ax.text(0.5, 0.5, f"{ipath}\n({speed_label(v)}, {n} spheres) has no snapshots:\n"
                          "the cone figure needs the impact of realization 0, which records them.",
                ha="center", va="center", fontsize=10)
        save(fig, args.out)
        return

    centre = load_axis(x0, mass)
    plate_z = float(A["plate_z_m"])
    half = slab_half_width(radius, SLAB_DIAMETERS)
    slab = in_slab(x0, centre, half)
    beam_in = in_slab(0.5 * (x0[end_i] + x0[end_j]), centre, half)  # by the initial midpoint
    broken_at = np.full(len(end_i), np.inf)  # time each beam broke (inf: never)
    if len(bbeam):
        np.minimum.at(broken_at, bbeam, bt)
    cols = fragment_colours(counts, n)[fragment]
    rows = np.flatnonzero(slab)
    rows = rows[np.argsort(-x0[rows, 1], kind="stable")]  # seen from -y: the nearest drawn last

    # One window for all stages, centred on the contact: the specimen's extent D and 1.6 R to
    # either side of the axis (fragments flying farther leave it).
    D = ((x0[:, 2] + radius).max() - (x0[:, 2] - radius).min())
    win_x = 0.8 * D * MM
    top = 0.0  # highest sphere of the slab inside the window over the stages
    for p in pos:
        inside = np.abs(p[rows, 0] - centre[0]) <= 0.8 * D
        if inside.any():
            top = max(top, (p[rows[inside], 2] + radius[rows[inside]] - plate_z).max())
    top = min(top, 1.15 * D) * MM + 0.05 * D * MM
    handles = fragment_legend(counts, fractions, n)
    handles.append(Line2D([], [], ls="", marker="o", ms=2.5, mfc="k", mec="k", label="broken beam"))
    legend_h = 0.3 + 0.2 * ((len(handles) + 5) // 6)  # inches
    panel_w = 3.5
    height = panel_w * (top + 0.05 * D * MM) / (2.0 * win_x) + 1.0 + legend_h
    fig, axes = plt.subplots(1, len(stages), figsize=(panel_w * len(stages) + 0.5, height), dpi=200, squeeze=False,
                             sharex=True, sharey=True)
    axes = axes[0]
    for k, (ax, s, p) in enumerate(zip(axes, stages, pos)):
        t = times[s]
        discs(ax, cut_coords(p[rows], centre, plate_z), 2.0 * radius[rows] * MM, cols[rows])
        gone = beam_in & (broken_at <= t)
        if gone.any():
            m = cut_coords(0.5 * (p[end_i[gone]] + p[end_j[gone]]), centre, plate_z)
            ax.scatter(m[:, 0], m[:, 1], s=1.5, c="k", lw=0, zorder=3, rasterized=True)
        ax.axhline(0.0, color="k", lw=1.2, zorder=2)
        ax.set_xlim(-win_x, win_x)
        ax.set_ylim(-0.05 * D * MM, top)
        ax.set_aspect("equal")
        frac = (bt <= t).mean() if len(bt) else 0.0
        ax.set_title(f"{letter(k)} t = {(t - t_fc) * US:.1f} µs after first contact\n"
                     f"{100 * frac:.0f} % of all breaks ({(bt <= t).sum()} of {len(bt)})", fontsize=9)
        ax.set_xlabel("x from the load axis (mm)")
        ax.tick_params(labelsize=8)
    axes[0].set_ylabel("height above the plate (mm)")
    notes = []
    if len(stages) < len(TARGETS):
        notes.append(f"only {len(stages)} snapshot(s) after first contact")
    if len(bt) == 0:
        notes.append("no beam broke")
    if n_frag < 2:
        notes.append("not fragmented (one fragment)")
    fig.legend(handles=handles, loc="lower center", ncol=min(6, len(handles)), fontsize=7.5, frameon=False,
               title=f"{speed_label(v)}; slab |y| ≤ {half * MM:.2g} mm about the axis; final fragment "
                     f"(mass %, spheres) of {n_frag} fragment{'s' if n_frag != 1 else ''}"
                     + "".join(f"; {t}" for t in notes) + ":", title_fontsize=8)
    fig.tight_layout(rect=(0, legend_h / height, 1, 1))
    save(fig, args.out)


if __name__ == "__main__":
    main()
