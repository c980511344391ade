#!/usr/bin/python3
"""Final crack patterns (SPEC §5.7): the fragments reassembled at their initial positions, one
colour per fragment, broken beams as grey dots, for up to six impact velocities.

usage: fig08_crack_patterns.py --out STEM IMPACT_1.h5 FRAGMENTS_1.h5 [IMPACT_2.h5 FRAGMENTS_2.h5 ...]
       (one fragsim.impact artifact and its fragsim.fragments per speed, up to six pairs; they are
       drawn in ascending speed; of more than six pairs, six spread evenly over the speeds are kept)

Columns: one impact per velocity, labelled with its speed, fragment count and largest fragment.
Rows: two orthographic 3D views of the specimen with every sphere at its initial position
(/initial/position_m, the specimen as it rested on the plate; load along -z): (top) from the side,
30° above the horizon, (bottom) from below, 55° under the horizon, looking at the contact side;
both from the same azimuth (-60° from +x). Spheres are discs of their true size, hidden ones
removed (painter's order, a depth buffer of cells of one sphere diameter), lit from the viewer's
upper left. Each sphere is coloured by its final fragment: the nine largest fragments in distinct
colours (1 = the largest: blue, then orange, green, red, ...; the same colours as the other
fragment figures), further fragments of at least n_small = max(3, N/2000) spheres (N spheres in
all) in a cycled pastel palette, smaller fragments and single spheres light grey. Dark grey dots:
the broken beams, at the midpoint of their spheres' initial positions, depth-sorted with the
spheres as if 0.75 sphere diameters nearer: those at the visible surface show, those inside the
body stay hidden. The black cross marks the first contact point (the load axis, the vertical line
through the centre of mass, at the plate) where it is in view. Scale bar in mm.
"""
import sys

import numpy as np
from matplotlib.colors import to_rgb
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from common import (MM, MORE, SMALL, TOP, discs, fragment_colours, letter, load_axis, open_pair, parse_args, plt,
                    save, small_limit, speed_label)

MAX_SPEEDS = 6
AZIMUTH_DEG = -60.0
VIEWS = (("side view", 30.0), ("from below", -55.0))  # name, elevation (deg)

BROKEN = "#4d4d4d"
DOT_LIFT = 0.75  # broken-beam dots are depth-sorted this many sphere diameters nearer than their midpoint
DOT_SIZE = 0.24  # dot diameter in sphere diameters
HIDDEN_DEPTH = 3.0  # culled: this many diameters behind the least near of the 3 x 3 cells around


def load(ipath, fpath):
    with open_pair(ipath, fpath) as (f, g):
        mass = f["particles/mass_kg"][()]
        x0 = f["initial/position_m"][()]
        return {
            "speed": float(f.attrs["speed_m_s"]),
            "x0": x0,
            "radius": f["particles/radius_m"][()],
            "centre": load_axis(x0, mass),
            "plate_z": float(f.attrs["plate_z_m"]),
            "end_i": f["beams/end_i"][()].astype(np.int64),
            "end_j": f["beams/end_j"][()].astype(np.int64),
            "intact": f["beams/intact"][()].astype(bool),
            "fragment": g["particles/fragment"][()].astype(np.int64),
            "counts": g["fragments/particles"][()],
            "n_fragments": int(g.attrs["n_fragments"]),
            "largest": float(g.attrs["largest_mass_fraction"]),
        }


def frame(elev_deg, azim_deg):
    """Screen right u, screen up v, towards the viewer w (orthonormal, right-handed)."""
    e, a = np.radians(elev_deg), np.radians(azim_deg)
    w = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    u = np.array([-np.sin(a), np.cos(a), 0.0])
    return u, np.cross(w, u), w


def draw_view(ax, S, elev, R):
    """One orthographic view: spheres and broken-beam dots in one painter's order (far to near)."""
    u, v, w = frame(elev, AZIMUTH_DEG)
    p = S["x0"] - S["centre"]
    r = S["radius"]
    n = len(r)
    d = 2.0 * r.mean()
    b = np.flatnonzero(~S["intact"])
    m = 0.5 * (p[S["end_i"][b]] + p[S["end_j"][b]])
    # A dot counts as DOT_LIFT diameters nearer than its midpoint: drawn over the spheres it joins,
    # hidden by spheres nearer than that (a crack inside the body stays hidden).
    pts = np.vstack([p, m])
    su, sv = pts @ u, pts @ v
    key = pts @ w
    key[n:] += DOT_LIFT * d
    # Depth buffer on cells of one diameter, the nearest sphere centre per cell. An element more
    # than HIDDEN_DEPTH d behind the nearest centre of its own cell and of each of its 8 neighbours is
    # hidden (the least near of the nine; an empty cell, at the outline, keeps it): left out.
    lo_u, lo_v = su.min() - d, sv.min() - d
    iu = ((su - lo_u) / d).astype(np.int64)
    iv = ((sv - lo_v) / d).astype(np.int64)
    nu, nv = iu.max() + 3, iv.max() + 3
    grid = np.full(nu * nv, -np.inf)
    np.maximum.at(grid, iu[:n] * nv + iv[:n], key[:n])
    grid = grid.reshape(nu, nv)
    behind = grid.copy()
    for du in (-1, 0, 1):
        for dv in (-1, 0, 1):
            behind = np.minimum(behind, np.roll(np.roll(grid, du, axis=0), dv, axis=1))
    cellkey = behind.ravel()[iu * nv + iv]
    shown = np.flatnonzero(key >= cellkey - HIDDEN_DEPTH * d)
    shown = shown[np.argsort(key[shown], kind="stable")]  # far to near
    sph = shown < n

    cols = np.empty((len(shown), 3))
    cols[~sph] = to_rgb(BROKEN)
    i = shown[sph]
    normal = p[i] / np.maximum(np.linalg.norm(p[i], axis=1), 1e-30)[:, None]
    light = w + 0.3 * v - 0.2 * u
    light /= np.linalg.norm(light)
    shade = 0.68 + 0.32 * np.clip(normal @ light, 0.0, 1.0)
    cols[sph] = np.clip(fragment_colours(S["counts"], n)[S["fragment"][i]] * shade[:, None], 0.0, 1.0)
    size = np.where(sph, 2.0 * r[np.minimum(shown, n - 1)], DOT_SIZE * d) * MM
    discs(ax, np.column_stack([su[shown], sv[shown]]) * MM, size, cols)
    # first contact point, when on the visible side (no sphere centre more than d nearer in its cell)
    cp = np.array([0.0, 0.0, S["plate_z"] - S["centre"][2]])
    cu, cv = int((cp @ u - lo_u) / d), int((cp @ v - lo_v) / d)
    if 0 <= cu < nu and 0 <= cv < nv and cp @ w >= grid[cu, cv] - d:
        ax.plot(cp @ u * MM, cp @ v * MM, "+", color="k", ms=7, mew=1.3, zorder=4)
    ax.set_xlim(-R * MM, R * MM)
    ax.set_ylim(-R * MM, R * MM)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for s_ in ax.spines.values():
        s_.set_visible(False)


def nice_length(x):
    """A round length (1, 2 or 5 times a power of ten) at most x."""
    e = 10.0 ** np.floor(np.log10(x))
    for k in (5.0, 2.0, 1.0):
        if k * e <= x:
            return k * e
    return e


def main():
    args = parse_args(__doc__, "IMPACT.h5 FRAGMENTS.h5 pairs, one per speed")
    if len(args.inputs) % 2 or not args.inputs:
        raise SystemExit("fig08_crack_patterns.py: expected pairs IMPACT.h5 FRAGMENTS.h5")
    pairs = [(args.inputs[k], args.inputs[k + 1]) for k in range(0, len(args.inputs), 2)]
    sets = sorted((load(i, f) for i, f in pairs), key=lambda S: S["speed"])
    if len(sets) > MAX_SPEEDS:
        keep = np.unique(np.round(np.linspace(0, len(sets) - 1, MAX_SPEEDS)).astype(int))
        print(f"fig08_crack_patterns.py: {len(sets)} impacts given, drawing {len(keep)}, at "
              + ", ".join(f"{sets[k]['speed']:g}" for k in keep) + " m/s", file=sys.stderr)
        sets = [sets[k] for k in keep]
    n_cols = len(sets)
    # one half-width for all panels: the largest specimen's extent about its centre of mass
    R = 1.04 * max(np.sqrt(((S["x0"] - S["centre"]) ** 2).sum(axis=1)).max() + S["radius"].max() for S in sets)

    panel = 2.35
    n_handles = len(TOP) + 4
    legend_cols = n_handles if n_cols >= 4 else 7
    legend_h = 0.35 + 0.2 * -(-n_handles // legend_cols)  # inches
    width = max(panel * n_cols + 0.45, 6.0)
    height = panel * len(VIEWS) + 0.6 + legend_h
    fig, axes = plt.subplots(len(VIEWS), n_cols, figsize=(width, height), dpi=200, squeeze=False)
    side = 0.5 * (width - panel * n_cols - 0.45)  # centres narrow figures
    fig.subplots_adjust(left=(0.4 + side) / width, right=1 - (0.05 + side) / width, wspace=0.02, hspace=0.04,
                        top=1 - 0.55 / height, bottom=legend_h / height)
    for c, S in enumerate(sets):
        for r_, (name, elev) in enumerate(VIEWS):
            ax = axes[r_, c]
            draw_view(ax, S, elev, R)
            ax.text(0.02, 0.98, letter(r_ * n_cols + c), transform=ax.transAxes, ha="left", va="top",
                    fontsize=9)
            if c == 0:
                ax.set_ylabel(f"{name}\n(elevation {elev:+.0f}°)", fontsize=9)
        frag = (f"{S['n_fragments']} fragments, largest {100 * S['largest']:.3g} %" if S["n_fragments"] >= 2
                else "not fragmented")
        axes[0, c].set_title(f"{speed_label(S['speed'])}\n{frag}", fontsize=9)
    # scale bar, bottom left of the first panel
    L = nice_length(0.5 * R * MM)
    ax = axes[-1, 0]
    x_a, y_a = -0.95 * R * MM, -0.93 * R * MM
    ax.plot([x_a, x_a + L], [y_a, y_a], color="k", lw=2.0, solid_capstyle="butt")
    ax.text(x_a + 0.5 * L, y_a + 0.03 * R * MM, f"{L:g} mm", ha="center", va="bottom", fontsize=8)

    n_small = small_limit(len(sets[0]["radius"]))
    handles = [Patch(fc=c, ec="none", label=f"{k + 1}") for k, c in enumerate(TOP)]
    handles.append(Patch(fc=MORE[0], ec="none", label=f"further ≥ {n_small} spheres (cycled)"))
    handles.append(Patch(fc=SMALL, ec="none", label=f"< {n_small} spheres, singletons"))
    handles.append(Line2D([], [], ls="", marker="o", ms=2.5, mfc=BROKEN, mec=BROKEN, label="broken beam"))
    handles.append(Line2D([], [], ls="", marker="+", ms=6, mew=1.3, color="k", label="first contact"))
    fig.legend(handles=handles, loc="lower center", ncol=legend_cols, fontsize=7.5, frameon=False,
               handlelength=1.2, columnspacing=0.8, handletextpad=0.4,
               title="final fragment by mass rank (1 = largest), colours shared by all panels", title_fontsize=8)
    save(fig, args.out)


if __name__ == "__main__":
    main()
