#!/usr/bin/python3
"""Meridional cracks (SPEC §5.4): broken-beam positions coloured by time of breaking, and g(theta).

usage: fig05_meridional_cracks.py --out STEM IMPACT.h5 FRAGMENTS.h5
       (one fragsim.impact artifact and the fragsim.fragments artifact labelled from it)

Every broken beam is a dot at its midpoint at the time it broke (/breaks/midpoint_m). The breaks
that g(theta) and the crack count use are coloured by the time of breaking after first contact
(µs; one colour scale for panels a and b, saturating at the 98th percentile; later breaks drawn
on top); the breaks left out (params/analysis.toml [cracks]: within a fraction of the specimen's
horizontal radius R_h of the axis, the crushed cone, or within a fraction of its height above the
plate when they broke, the contact zone) are light grey. The load axis is the vertical line
through the specimen's initial centre of mass.
(a) Seen from below, along the load axis: horizontal distances from the axis (mm, x and y of the
    artifact's frame, equal aspect); the specimen's outline (radius R_h), the dashed circle of the
    axis exclusion, and red radial lines at the azimuths of the detected cracks (the significant
    peaks of panel d at the end of the run).
(b) Seen from the side (along y): distance from the axis along x and height above the plate (mm),
    with the axis exclusion (dashed verticals) and the plate exclusion height (dashed horizontal).
(c) g(theta) of the pairs of kept broken beams by the angular separation theta of their azimuths
    about the load axis (their positions projected onto the plane normal to the axis), at the
    times of the fragments' /cracks group (multiples of the contact time t_c after first contact,
    and the end of the run), normalised so that uniformly scattered azimuths give g = 1; the grey
    band is +-2 standard errors of g for uniform azimuths with as many breaks as at the end. The
    mean crack spacing 360°/n (n cracks at the end) and its multiples up to 180° are dashed red
    lines, with the estimate (or why it is undefined) above the legend.
(d) The azimuthal distribution of the kept breaks at the same times (1° bins smoothed by a
    Gaussian, relative to uniform: 1 = uniformly scattered), the grey band +-2 standard errors of
    it for uniform azimuths at the end, and the cracks (triangles): the peaks of the end curve that
    stand out by the [cracks] prominence; their number n gives the spacing.
(e) Cracks over time: the number of cracks (significant peaks of the azimuthal
    distribution by the [cracks] rule) at each recorded time after first contact, in contact times
    t_c (the end of the run last); hollow markers: fewer kept breaks than the [cracks] minimum
    (no crack counted). The crack onset, the first time with at least onset_min_cracks cracks, is
    the dashed line (none: noted).
(f) The mean spacing 360°/n at the same times (defined with n >= 2), the onset's and the end's
    values noted.
The times' legend is below panels c and d; a time with fewer kept breaks than the [cracks]
minimum is listed but not drawn. The y range of (c) is set by the curves of at least a quarter of
the end's breaks; a curve from fewer breaks (noisier) may leave it, which the panel notes. A panel
without broken beams says so.
"""
import numpy as np
from matplotlib import cm
from matplotlib.colors import Normalize
from matplotlib.lines import Line2D
from matplotlib.patches import Circle

from common import MM, US, open_artifact, parse_args, plt, save, text_attr

MAX_POINTS = 60000  # dots drawn in (a) and (b); beyond, a fixed stride (deterministic)
TIME_COLOURS = plt.get_cmap("viridis")
CRACK = "#d62728"


def main():
    args = parse_args(__doc__, "IMPACT.h5 FRAGMENTS.h5 (the fragments labelled from that impact)", count=2)
    ipath, fpath = args.inputs
    with open_artifact(ipath, "fragsim.impact") as f:
        A = dict(f.attrs)
        impact_hash = text_attr(f["provenance"], "content_hash")
        x0 = f["initial/position_m"][()]
        radius = f["particles/radius_m"][()]
        bt = f["breaks/time_s"][()]
        bx = f["breaks/midpoint_m"][()].reshape(-1, 3)
    with open_artifact(fpath, "fragsim.fragments") as f:
        if "cracks" not in f:
            raise SystemExit(f"{fpath}: no /cracks group (labelled by an older label stage?)")
        if impact_hash not in text_attr(f["provenance"], "inputs").split():
            raise SystemExit(f"{fpath}: not labelled from {ipath} (its input hash differs)")
        c = f["cracks"]
        C = dict(c.attrs)
        onset_status = text_attr(c, "onset_status")
        status = text_attr(c, "status")
        times = c["time_s"][()]
        n_azimuths = c["n_azimuths"][()]
        g = c["g"][()].reshape(len(times), -1)
        g_se = c["g_null_se"][()]
        edges = c["theta_bin_edges_rad"][()]
        az = c["azimuth_bin_centre_rad"][()]
        density = c["azimuth_density"][()].reshape(len(times), -1)
        az_se = c["azimuth_null_se"][()]
        crack_az = c["crack_azimuth_rad"][()]
        n_cracks_t = c["n_cracks"][()]
        spacing_t = c["spacing_rad"][()]
    n_cracks = int(C["n_cracks"])
    spacing = float(C["spacing_rad"])
    ax_x, ax_y = float(C["axis_x_m"]), float(C["axis_y_m"])
    r_h, r_ex, r_ez = float(C["horizontal_radius_m"]), float(C["exclusion_radius_m"]), float(C["exclusion_height_m"])
    min_breaks = int(C["min_breaks"])
    t_fc = float(A["first_contact_time_s"])
    tc = float(C["contact_time_s"])
    t0 = t_fc if t_fc >= 0 else 0.0
    plate_z = float(A["plate_z_m"])

    fig = plt.figure(figsize=(10.0, 12.4), dpi=150)
    # (the third row is the times' legend, shared by c-f)
    gs = fig.add_gridspec(4, 2, height_ratios=(1.0, 0.9, 0.12, 0.62), hspace=0.35, wspace=0.28, bottom=0.05, top=0.97)
    ax_a, ax_b = fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[0, 1])
    ax_c, ax_d = fig.add_subplot(gs[1, 0]), fig.add_subplot(gs[1, 1])
    ax_e, ax_f = fig.add_subplot(gs[3, 0]), fig.add_subplot(gs[3, 1])

    # (a), (b): the breaks coloured by time (later on top), a fixed stride beyond MAX_POINTS.
    kept_all = (np.hypot(bx[:, 0] - ax_x, bx[:, 1] - ax_y) >= r_ex) & (bx[:, 2] - plate_z >= r_ez)
    order = np.argsort(bt, kind="stable")
    if len(order) > MAX_POINTS:
        order = order[:: int(np.ceil(len(order) / MAX_POINTS))]
    dx, dy = (bx[order, 0] - ax_x) * MM, (bx[order, 1] - ax_y) * MM
    hz = (bx[order, 2] - plate_z) * MM
    t_rel = (bt[order] - t0) * US
    keep = kept_all[order]
    t_top = max(float(np.percentile(t_rel[keep], 98)) if keep.any() else 1.0, 1e-3)
    norm = Normalize(0.0, t_top)
    size = float(np.clip(6000.0 / max(len(order), 1), 0.3, 6.0))
    for ax in (ax_a, ax_b):
        y = dy if ax is ax_a else hz
        if len(order):
            ax.scatter(dx[~keep], y[~keep], c="0.78", s=size, lw=0, rasterized=True, zorder=2)
            ax.scatter(dx[keep], y[keep], c=t_rel[keep], cmap=TIME_COLOURS, norm=norm, s=size, lw=0,
                       rasterized=True, zorder=2)
        else:
            ax.text(0.5, 0.5, "no broken beams", transform=ax.transAxes, ha="center", va="center", color="0.3")
        ax.set_aspect("equal")
        ax.tick_params(labelsize=8)
    lim = 1.08 * r_h * MM
    ax_a.add_patch(Circle((0, 0), r_h * MM, fill=False, color="0.4", lw=0.8, zorder=1))
    ax_a.add_patch(Circle((0, 0), r_ex * MM, fill=False, color="k", lw=1.0, ls="--", zorder=3))
    ax_a.plot([], [], color="k", lw=1.0, ls="--", label=f"axis exclusion ({r_ex * MM:.2g} mm)")
    ax_a.plot([], [], ls="", marker="o", ms=3, mfc="0.78", mec="none",
              label=f"left out: {int((~kept_all).sum())} of {len(bt)} breaks")
    for k, a in enumerate(crack_az):
        ax_a.plot([r_ex * MM * np.cos(a), lim * np.cos(a)], [r_ex * MM * np.sin(a), lim * np.sin(a)], color=CRACK,
                  lw=0.9, zorder=4, label=f"cracks found: {len(crack_az)}" if k == 0 else None)
    ax_a.set_xlim(-lim, lim)
    ax_a.set_ylim(-lim, lim)
    ax_a.set_xlabel("x − x$_{axis}$ (mm)")
    ax_a.set_ylabel("y − y$_{axis}$ (mm)")
    ax_a.set_title("(a) from below, along the load axis", fontsize=10)
    ax_a.legend(loc="upper right", fontsize=7, framealpha=0.85)
    hi_z = float(((x0[:, 2] + radius) - plate_z).max()) * MM
    ax_b.axhline(0.0, color="k", lw=1.2, zorder=1)
    ax_b.axvline(0.0, color="0.5", lw=0.6, ls=":", zorder=1)
    for xv in (-r_ex * MM, r_ex * MM):
        ax_b.axvline(xv, color="k", lw=0.8, ls="--", zorder=3)
    ax_b.axhline(r_ez * MM, color="k", lw=0.8, ls="--", zorder=3)
    ax_b.set_xlim(-lim, lim)
    ax_b.set_ylim(min(0.0, float(hz.min()) if len(hz) else 0.0) - 0.05 * hi_z, 1.05 * hi_z)
    ax_b.set_xlabel("x − x$_{axis}$ (mm)")
    ax_b.set_ylabel("height above the plate (mm)")
    ax_b.set_title("(b) from the side (along y); plate at 0", fontsize=10)
    bar = fig.colorbar(cm.ScalarMappable(norm=norm, cmap=TIME_COLOURS), ax=[ax_a, ax_b], fraction=0.025, pad=0.02,
                       extend="max")
    bar.set_label("time of breaking after first contact (µs)", fontsize=8)
    bar.ax.tick_params(labelsize=7)

    # (c) g(theta) and (d) the azimuthal profile, at the stored times.
    colours = plt.get_cmap("plasma")(np.linspace(0.0, 0.85, max(len(times), 1)))
    shown = n_azimuths >= min_breaks  # curves from fewer kept breaks are noise: listed, not drawn
    last = len(times) - 1

    def time_label(k):
        rel = (times[k] - t0) * US
        few = "" if shown[k] else ", too few: not shown"
        if k == last:
            return f"end, {rel:.3g} µs (N = {n_azimuths[k]}{few})"
        return f"{(times[k] - t0) / tc:.3g} $t_c$ = {rel:.3g} µs (N = {n_azimuths[k]}{few})"

    if shown[last]:
        ax_c.fill_between([0, 184], 1 - 2 * g_se[last], 1 + 2 * g_se[last], color="0.85", lw=0, zorder=0,
                          label="±2 s.e., uniform azimuths")
    for k in range(len(times)):
        if shown[k]:
            ax_c.step(edges * 180 / np.pi, np.r_[g[k], g[k][-1]], where="post", color=colours[k],
                      lw=1.6 if k == last else 1.0)
    ax_c.axhline(1.0, color="0.4", lw=0.6)
    if status == "ok":
        deg = spacing * 180 / np.pi
        for m in range(1, int(np.floor(180.0 / deg + 1e-9)) + 1):
            ax_c.axvline(m * deg, color=CRACK, ls="--", lw=0.9,
                         label=f"360°/n = {deg:.4g}° and multiples" if m == 1 else None)
        note = f"{n_cracks} cracks: mean spacing {deg:.4g}°"
    elif status == "too_few_breaks":
        note = f"spacing undefined: fewer than {min_breaks} kept breaks"
    elif status == "single_crack":
        note = "spacing undefined: a single crack"
    else:
        note = "spacing undefined: no crack stands out"
    if not shown.any():
        ax_c.text(0.5, 0.5, f"fewer than {min_breaks} kept broken beams\nat every time", transform=ax_c.transAxes,
                  ha="center", va="center", color="0.3")
    else:
        framed = shown & (n_azimuths >= 0.25 * n_azimuths[last])
        vals = np.concatenate([g[k] for k in range(len(times)) if framed[k]])
        lo, hi = min(vals.min(), 1 - 2.5 * g_se[last]), max(vals.max(), 1 + 2.5 * g_se[last])
        pad = 0.1 * (hi - lo)
        lo, hi = lo - pad, hi + 2.5 * pad
        ax_c.set_ylim(lo, hi)
        out = [k for k in range(len(times)) if shown[k] and (g[k].min() < lo or g[k].max() > hi)]
        if out:
            ax_c.text(0.02, 0.03, "leaves the frame: " + ", ".join(time_label(k).split(" (")[0] for k in out),
                      transform=ax_c.transAxes, ha="left", va="bottom", fontsize=7, color="0.3",
                      bbox=dict(fc="white", ec="none", alpha=0.75))
    ax_c.set_xlim(0, 184)  # (a little beyond 180 degrees, so that a spacing line there shows)
    ax_c.set_xticks(np.arange(0, 181, 30))
    ax_c.set_xlabel("angular separation θ about the load axis (degrees)")
    ax_c.set_ylabel("g(θ)")
    ax_c.set_title("(c) pairs of broken beams by angular separation", fontsize=10)
    handles, labels = ax_c.get_legend_handles_labels()
    ax_c.legend(handles, labels, loc="upper right", fontsize=7, framealpha=0.85, title=note, title_fontsize=7.5)
    ax_c.tick_params(labelsize=8)

    az_deg = az * 180 / np.pi
    if shown[last]:
        ax_d.fill_between([0, 360], 1 - 2 * az_se[last], 1 + 2 * az_se[last], color="0.85", lw=0, zorder=0,
                          label="±2 s.e., uniform azimuths")
    for k in range(len(times)):
        if shown[k]:
            ax_d.plot(az_deg, density[k], color=colours[k], lw=1.6 if k == last else 0.9)
    ax_d.axhline(1.0, color="0.4", lw=0.6)
    if len(crack_az):
        idx = np.clip(np.round(crack_az / (2 * np.pi) * len(az) - 0.5).astype(int), 0, len(az) - 1)
        ax_d.plot(az_deg[idx], density[last][idx], ls="", marker="v", ms=7, mfc=CRACK, mec="k", mew=0.5, zorder=5,
                  label=f"cracks: peaks ≥ {float(C['peak_prominence']):g} s.e. prominent")
    if not shown.any():
        ax_d.text(0.5, 0.5, f"fewer than {min_breaks} kept broken beams\nat every time", transform=ax_d.transAxes,
                  ha="center", va="center", color="0.3")
    else:
        vals = np.concatenate([density[k] for k in range(len(times)) if shown[k]])
        ax_d.set_ylim(0.0, 1.25 * max(float(vals.max()), 1 + 2.5 * az_se[last]))
    ax_d.set_xlim(0, 360)
    ax_d.set_xticks(np.arange(0, 361, 60))
    ax_d.set_xlabel("azimuth about the load axis (degrees, from +x)")
    ax_d.set_ylabel("kept breaks per azimuth / uniform")
    ax_d.set_title(f"(d) azimuthal distribution (smoothed, σ = {float(C['peak_smoothing_deg']):g}°)", fontsize=10)
    if ax_d.get_legend_handles_labels()[0]:
        ax_d.legend(loc="upper right", fontsize=7, framealpha=0.85)
    ax_d.tick_params(labelsize=8)

    # the times, shared by (c) and (d)
    handles = [Line2D([], [], color=colours[k], lw=1.6 if k == last else 1.0) if shown[k] else Line2D([], [], ls="")
               for k in range(len(times))]
    legend_y = ax_c.get_position().y0 - 0.035
    fig.legend(handles, [time_label(k) for k in range(len(times))], loc="upper center", ncol=min(3, len(times)),
               fontsize=7.5, frameon=False, bbox_to_anchor=(0.5, legend_y),
               title="times after first contact (N: kept breaks)", title_fontsize=7.5)

    # (e), (f): cracks and spacing over time, the onset
    onset_ok = onset_status == "ok"
    onset_row = int(C["onset_row"])
    x_t = (times - t0) / tc if tc > 0 else (times - t0) * US
    x_name = "time after first contact ($t_c$)" if tc > 0 else "time after first contact (µs)"
    for ax in (ax_e, ax_f):
        ax.plot(x_t, n_cracks_t if ax is ax_e else np.where(spacing_t > 0, spacing_t * 180 / np.pi, np.nan),
                color="0.35", lw=1.0, zorder=2)
        for k in range(len(times)):
            y = n_cracks_t[k] if ax is ax_e else (spacing_t[k] * 180 / np.pi if spacing_t[k] > 0 else np.nan)
            ax.plot([x_t[k]], [y], ls="", marker="o", ms=6, mec=colours[k], mfc=colours[k] if shown[k] else "white",
                    mew=1.2, zorder=3)
        if onset_ok:
            ax.axvline(x_t[onset_row], color=CRACK, ls="--", lw=1.0, zorder=1,
                       label=f"onset: {(times[onset_row] - t0) * US:.3g} µs"
                             + (f" = {(times[onset_row] - t0) / tc:.3g} $t_c$" if tc > 0 else ""))
        ax.set_xlabel(x_name + "; last point: the end")
        ax.tick_params(labelsize=8)
    min_cracks = int(C["onset_min_cracks"])
    ax_e.axhline(min_cracks, color="0.6", lw=0.6, ls=":", label=f"onset needs ≥ {min_cracks} cracks")
    ax_e.set_ylabel("cracks n")
    ax_e.set_ylim(-0.3, max(float(n_cracks_t.max()) if len(n_cracks_t) else 0.0, min_cracks) + 1.5)
    ax_e.set_title("(e) cracks over time", fontsize=10)
    ax_e.legend(loc="upper left", fontsize=7, framealpha=0.85,
                title=None if onset_ok else f"no onset: never {min_cracks} cracks", title_fontsize=7)
    notes = []
    if onset_ok and float(C["onset_spacing_rad"]) > 0:
        notes.append(f"at the onset {float(C['onset_spacing_rad']) * 180 / np.pi:.4g}°")
    if spacing > 0:
        notes.append(f"at the end {spacing * 180 / np.pi:.4g}°")
    ax_f.set_ylabel("mean spacing 360°/n (degrees)")
    ax_f.set_title("(f) crack spacing over time", fontsize=10)
    if not np.any(spacing_t > 0):
        ax_f.text(0.5, 0.5, "spacing undefined at every time\n(fewer than 2 cracks)", transform=ax_f.transAxes,
                  ha="center", va="center", color="0.3")
    else:
        top = float(np.nanmax(np.where(spacing_t > 0, spacing_t, np.nan))) * 180 / np.pi
        ax_f.set_ylim(0, 1.25 * top)
    if notes or ax_f.get_legend_handles_labels()[0]:
        ax_f.legend(loc="upper right", fontsize=7, framealpha=0.85,
                    title="spacing " + ", ".join(notes) if notes else None, title_fontsize=7)
    for ax in (ax_e, ax_f):
        ax.set_xlim(min(0.0, float(x_t.min())) - 0.1, float(x_t.max()) * 1.05 + 0.1)
    save(fig, args.out)


if __name__ == "__main__":
    main()
