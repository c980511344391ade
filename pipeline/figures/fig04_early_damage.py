#!/usr/bin/python3
"""Early damage (SPEC §5.3): a vertical cut through the centre showing the broken beams.

usage: fig04_early_damage.py --out STEM IMPACT.h5 FRAGMENTS.h5
       (one fragsim.impact artifact and the fragsim.fragments artifact labelled from it)

A slab of thickness 3 d (d the mean sphere diameter) through the load axis (the vertical line
through the specimen's centre of mass), in the x–z plane of the artifact's frame, seen along y;
horizontal: distance from the load axis, vertical: height above the plate, both in mm, equal
aspect. Panels (a)–(d), side by side: the cumulative damage at t = 0.2, 0.3, 0.4 and 0.5 contact
times after first contact (the artifact's @contact_time_s; the Hertz contact time when that was
not measured). Each panel shows the spheres of the slab at their initial positions (light grey
discs of their true size) and the beams broken up to that time whose midpoint lies in the slab,
as dots at the beam's midpoint in the same initial configuration (the damage mapped onto the
material it broke; the specimen has moved and deformed by up to v_i t since), coloured by the
break mode (P5: blue stretching dominated, red bending dominated, green compression dominated). The panel title gives the
time, the broken beams in the slab and in the whole specimen.
The first diffuse damage (the fragments' /first_damage): the centroid of the first breaks
(params/analysis.toml [first_damage]: the first fraction of the final broken count), its distance
from the load axis (along the centroid's own azimuth, drawn on the x side it lies on) and height
above the plate, is a black star in every panel from the time those breaks are complete (hollow
before it), its rms distance from the axis a dotted bar; the legend gives it in units of D.
"""
import numpy as np
from matplotlib.lines import Line2D

from common import (MM, US, cut_coords, discs, in_slab, letter, load_axis, open_artifact, open_pair, parse_args,
                    plt, save, slab_half_width, text_attr)

FRACTIONS = (0.2, 0.3, 0.4, 0.5)  # of the contact time
SLAB_DIAMETERS = 3.0              # slab thickness in mean sphere diameters
MODE_COLOURS = ("#1f77b4", "#d62728", "#2ca02c")  # stretching, bending, compression dominated
MODE_NAMES = ("stretching", "bending")


def main():
    args = parse_args(__doc__, "IMPACT.h5 FRAGMENTS.h5 (the fragments labelled from that impact)", count=2)
    path, fpath = args.inputs
    with open_pair(path, fpath) as (_, g):
        if "first_damage" not in g:
            raise SystemExit(f"{fpath}: no /first_damage group (labelled by an older label stage?)")
        fd = dict(g["first_damage"].attrs)
        fd_status = text_attr(g["first_damage"], "status")
    with open_artifact(path, "fragsim.impact") as f:
        A = dict(f.attrs)
        x0 = f["initial/position_m"][()]
        radius = f["particles/radius_m"][()]
        mass = f["particles/mass_kg"][()]
        bt = f["breaks/time_s"][()]
        beam = f["breaks/beam"][()].astype(np.int64)
        ends = np.column_stack([f["beams/end_i"][()], f["beams/end_j"][()]]).astype(np.int64)
        bmode = f["breaks/mode"][()].astype(int)

    t_fc = float(A["first_contact_time_s"])
    tc, tc_name = float(A["contact_time_s"]), "$t_c$"
    if tc <= 0:
        tc, tc_name = float(A["hertz_contact_time_s"]), "$t_{c,\\mathrm{Hertz}}$"
    if tc <= 0:  # neither measured: spread the panels over the breaks (or the run)
        tc, tc_name = 2.0 * max((bt.max() - t_fc) if len(bt) else 0.0, float(A["end_time_s"]) - t_fc, 1e-9), "T"
    if t_fc < 0:
        t_fc = 0.0

    # Break positions in the reference configuration (the shown spheres): the initial midpoint of
    # the beam. The stored /breaks/midpoint_m is in the deformed state at the break, up to
    # v_i t (a millimetre at the study's speeds) below the initial spheres.
    bmid = 0.5 * (x0[ends[beam, 0]] + x0[ends[beam, 1]]) if len(beam) else np.zeros((0, 3))
    centre = load_axis(x0, mass)
    plate_z = float(A["plate_z_m"])
    half = slab_half_width(radius, SLAB_DIAMETERS)
    s_in = in_slab(x0, centre, half)
    b_in = in_slab(bmid, centre, half)
    s_xz = cut_coords(x0[s_in], centre, plate_z)
    b_xz = cut_coords(bmid, centre, plate_z)
    sdiam = 2.0 * radius[s_in] * MM

    lo_x = ((x0[:, 0] - radius) - centre[0]).min() * MM
    hi_x = ((x0[:, 0] + radius) - centre[0]).max() * MM
    hi_z = ((x0[:, 2] + radius) - plate_z).max() * MM
    pad = 0.04 * (hi_x - lo_x)

    # the first-damage centroid in the cut's coordinates: signed distance from the axis, height
    fd_ok = fd_status == "ok"
    if fd_ok:
        dx_c, dy_c = float(fd["centroid_x_m"]) - float(fd["axis_x_m"]), float(fd["centroid_y_m"]) - float(fd["axis_y_m"])
        fd_x = np.copysign(np.hypot(dx_c, dy_c), dx_c if dx_c != 0 else 1.0) * MM
        fd_z = float(fd["height_m"]) * MM
        fd_spread = float(fd["radial_spread_m"]) * MM
        fd_t = float(fd["time_s"]) - t_fc

    n = len(FRACTIONS)
    fig, axes = plt.subplots(1, n, figsize=(3.1 * n + 0.4, 4.5), sharex=True, sharey=True, dpi=200,
                             squeeze=False)
    axes = axes[0]
    for k, (ax, frac) in enumerate(zip(axes, FRACTIONS)):
        t_rel = frac * tc
        done = (bt - t_fc) <= t_rel
        discs(ax, s_xz, sdiam, "#e6e6e6", edgecolors="#bdbdbd", lw=0.3)
        sel = done & b_in
        for m in (0, 1, 2):
            s = sel & (bmode == m)
            if s.any():
                ax.scatter(b_xz[s, 0], b_xz[s, 1], s=4.0, lw=0, c=MODE_COLOURS[m], zorder=3, rasterized=True)
        if not sel.any():
            ax.text(0.5, 0.5, "no broken beams\nin the slab yet", transform=ax.transAxes, ha="center",
                    va="center", fontsize=9, color="0.3", bbox=dict(fc="white", ec="none", alpha=0.8))
        ax.axhline(0.0, color="k", lw=1.2, zorder=2)
        if fd_ok:
            done_fd = fd_t <= t_rel
            ax.plot([-fd_spread, fd_spread], [fd_z, fd_z], color="k", lw=0.8, ls=":", zorder=4)
            ax.plot([fd_x], [fd_z], ls="", marker="*", ms=11, mec="k", mew=0.8, mfc="k" if done_fd else "white",
                    zorder=5)
        ax.set_title(f"{letter(k)} t = {frac:g} {tc_name} = {t_rel * US:.2f} µs\n"
                     f"broken: {sel.sum()} in the slab, {done.sum()} in all", fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlim(lo_x - pad, hi_x + pad)
        ax.set_ylim(-pad, hi_z + pad)
        ax.set_xlabel("distance from the load axis, x (mm)")
        ax.tick_params(labelsize=8)
    axes[0].set_ylabel("height above the plate, z (mm)")
    handles = [Line2D([], [], ls="", marker="o", ms=4, mfc="#e6e6e6", mec="#bdbdbd",
                      label=f"spheres of the slab |y| ≤ {half * MM:.2g} mm (thickness {SLAB_DIAMETERS:g} d), initial positions")]
    handles += [Line2D([], [], ls="", marker="o", ms=3, mfc=c, mec=c, label=f"broken beam: {nm} dominated")
                for c, nm in zip(MODE_COLOURS, MODE_NAMES)]
    handles.append(Line2D([], [], color="k", lw=1.2, label="plate"))
    if fd_ok:
        handles.append(Line2D([], [], ls="", marker="*", ms=9, mfc="k", mec="k",
                              label=f"first damage: centroid of the first {int(fd['n_first'])} of {int(fd['n_breaks'])} "
                                    f"breaks ({100 * float(fd['break_fraction']):g} %): {float(fd['height_diameters']):.3g} D "
                                    f"above the plate,\n{float(fd['radial_offset_diameters']):.3g} D off the axis, "
                                    f"complete {fd_t * US:.3g} µs after first contact (hollow: not yet); dotted: their\n"
                                    f"rms distance from the axis, {float(fd['radial_spread_diameters']):.3g} D"))
    else:
        handles.append(Line2D([], [], ls="", label="first damage: too few breaks to locate"))
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=7.5, frameon=False)
    fig.tight_layout(rect=(0, 0.17, 1, 0.98))
    save(fig, args.out)


if __name__ == "__main__":
    main()
