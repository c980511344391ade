#!/usr/bin/python3
"""Secondary (oblique) cracks at a high velocity (SPEC §5.6): intact beams coloured by the final
fragment, in two meridional cuts.

usage: fig07_secondary_cracks.py --out STEM IMPACT.h5 FRAGMENTS.h5
       (the impact at the highest speed of the scan and its fragsim.fragments artifact)

Every beam drawn at its midpoint in the initial configuration (/initial/position_m, ends
/beams/end_i, end_j), for the beams whose midpoint lies in a slab of thickness 2 d (d the mean
sphere diameter) through the load axis (the vertical line through the initial centre of mass):
(a) the x–z plane, seen along y; (b) the y–z plane, seen along x. Horizontal: distance from the
load axis, vertical: height above the plate (mm), equal aspect. Intact beams (at the end of the
run) are coloured by the fragment of their spheres: the nine largest fragments in distinct
colours (fragment 1 = the largest: blue, then orange, green, red, ...; the same colours in every
fragment figure), further fragments of at least n_small = max(3, N/2000) spheres (N spheres in
all) in a cycled pastel palette, smaller fragments light grey. Broken beams: small grey dots.
The boundaries between colours and the lines of grey dots are the cracks: the meridional planes,
the cone above the contact disc and the secondary, oblique cracks.
"""
import numpy as np
from matplotlib.lines import Line2D

from common import (MM, cut_coords, discs, fragment_colours, fragment_legend, in_slab, letter, load_axis, open_pair,
                    parse_args, plt, read_pair, save, slab_half_width, speed_label)

SLAB_DIAMETERS = 2.0
BROKEN = "#8c8c8c"


def main():
    args = parse_args(__doc__, "IMPACT.h5 FRAGMENTS.h5", count=2)
    ipath, fpath = args.inputs
    with open_pair(ipath, fpath) as (f, g):
        A, x0, radius, mass, end_i, end_j, fragment, counts, fractions, n_frag = read_pair(f, g)
        intact = f["beams/intact"][()].astype(bool)

    n = len(x0)
    v = float(A["speed_m_s"])
    centre = load_axis(x0, mass)
    plate_z = float(A["plate_z_m"])
    d = 2.0 * radius.mean()
    half = slab_half_width(radius, SLAB_DIAMETERS)
    mid = 0.5 * (x0[end_i] + x0[end_j])
    beam_col = fragment_colours(counts, n)[fragment[end_i]]
    lo_z, hi_z = ((x0[:, 2] - radius) - plate_z).min() * MM, ((x0[:, 2] + radius) - plate_z).max() * MM
    R = 0.5 * (hi_z - lo_z)
    pad = 0.05 * R

    handles = fragment_legend(counts, fractions, n, singletons=False)  # a single sphere has no beam
    handles.append(Line2D([], [], ls="", marker="o", ms=2.0, mfc=BROKEN, mec=BROKEN, label="broken beam"))
    n_legend_rows = (len(handles) + 4) // 5
    legend_h = 0.3 + 0.2 * n_legend_rows  # inches, below the x labels
    width, left, right, gap = 10.0, 0.65, 0.1, 0.25
    panel_w = (width - left - right - gap) / 2.0
    panel_h = panel_w * (hi_z + 2 * pad) / (2 * (R + pad))
    top_m, bottom_m = 0.55, 0.5 + legend_h
    height = top_m + panel_h + bottom_m
    fig, axes = plt.subplots(1, 2, figsize=(width, height), dpi=200, sharey=True)
    fig.subplots_adjust(left=left / width, right=1 - right / width, top=1 - top_m / height,
                        bottom=bottom_m / height, wspace=gap / panel_w)
    for k, (ax, h_axis, n_axis, name) in enumerate(zip(axes, (0, 1), (1, 0), ("x", "y"))):
        other = "y" if name == "x" else "x"
        sel = in_slab(mid, centre, half, n_axis)
        # seen from -y for the x-z cut (x right, z up) and from +x for the y-z cut (y right, z up)
        depth = mid[:, n_axis] if name == "x" else -mid[:, n_axis]
        cut = cut_coords(mid, centre, plate_z, h_axis)
        b = np.flatnonzero(sel & ~intact)
        discs(ax, cut[b], np.full(len(b), 0.22 * d * MM), BROKEN, zorder=1)
        i = np.flatnonzero(sel & intact)
        i = i[np.argsort(-depth[i], kind="stable")]  # the nearest drawn last
        discs(ax, cut[i], np.full(len(i), 0.45 * d * MM), beam_col[i], zorder=2)
        ax.axhline(0.0, color="k", lw=1.2, zorder=3)
        ax.set_xlim(-R - pad, R + pad)
        ax.set_ylim(-pad, hi_z + pad)
        ax.set_aspect("equal")
        ax.set_xlabel(f"{name} from the load axis (mm)")
        ax.set_title(f"{letter(k)} {name}–z cut, |{other}| ≤ {half * MM:.2g} mm about the axis:\n"
                     f"{len(i)} intact, {len(b)} broken beams", fontsize=9)
        if len(i) == 0:
            ax.text(0.5, 0.55, "no intact beam in the cut", transform=ax.transAxes, ha="center", fontsize=9,
                    color="0.3", bbox=dict(fc="white", ec="none", alpha=0.85))
        ax.tick_params(labelsize=8)
    axes[0].set_ylabel("height above the plate (mm)")
    note = "" if n_frag >= 2 else " (not fragmented)"
    fig.legend(handles=handles, loc="lower center", ncol=min(5, len(handles)), fontsize=7.5, frameon=False,
               title=f"{speed_label(v)}: intact beams by final fragment (mass %, spheres) of {n_frag} fragments{note}, "
                     f"at their initial positions", title_fontsize=8)
    save(fig, args.out)


if __name__ == "__main__":
    main()
