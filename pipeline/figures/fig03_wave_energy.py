#!/usr/bin/python3
"""Elastic wave and energy of one impact (SPEC §5.2) from a fragsim.impact artifact.

usage: fig03_wave_energy.py --out STEM IMPACT.h5   (writes STEM.pdf and STEM.png)

(a) elastic potential energy stored in the specimen (beams + contacts) against time since first
    contact, with the Hertz continuum reference (the artifact's CVODE samples, and the same
    solution drawn densely from its universal scaled form); both contact times marked;
(b) arrival time of the acceleration front against height above the plate for the spheres of the
    wave-speed fit (selection recomputed as in ImpactRun::summarize), the least-squares line with
    its speed ± standard error, and, when the calibration artifact named in the provenance is
    readable, the bar speed sqrt(E/rho) and the P-wave speed with its E, nu and bulk density;
(c) energy balance: kinetic, elastic, dissipated, released by breaking and their sum, in mJ and as
    a fraction of the initial kinetic energy, with the sum's relative deviation below. "Released by
    breaking" is net: the broken beams' elastic energy less the Hertz energy of the sphere pairs
    whose contact the break switched on (the stage's balance, ImpactRun::summarize);
(d) plate force with the Hertz force k x^{3/2}, and the number of broken beams.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from common import KN, MJ, MM, US, param, parse_args, save  # noqa: E402
import schema  # noqa: E402  (pipeline/pylib, put on the path by common)

def hertz_scaled(n=4000):
    """Universal Hertz impact: u'' = -(5/4) u^{3/2}, u(0) = 0, u'(0) = 1 (u = x/x_max, s = t v/x_max).

    Returns s and u over one contact (RK4); the elastic energy is E_kin(0) u^{5/2}."""
    s_end = 2.943275
    h = s_end / n
    f = lambda y: np.array([y[1], -1.25 * max(y[0], 0.0) ** 1.5])  # noqa: E731
    y = np.array([0.0, 1.0])
    out = [y[0]]
    for _ in range(n):
        k1 = f(y)
        k2 = f(y + 0.5 * h * k1)
        k3 = f(y + 0.5 * h * k2)
        k4 = f(y + h * k3)
        y = y + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(y[0])
    return np.linspace(0.0, s_end, n + 1), np.clip(np.array(out), 0.0, None)


def calibration_modulus(prov_inputs, impact_path):
    """Macroscopic E, nu and bulk density of the calibration artifact listed in the provenance's inputs, or None.

    The path is tried as written and relative to the impact artifact's directory; a file whose
    content hash differs from the recorded one is still used, with a note."""
    for line in prov_inputs.splitlines():
        parts = line.split(None, 1)
        if len(parts) != 2:
            continue
        digest, path = parts[0], parts[1].strip()
        if "calibration" not in os.path.basename(path):
            continue
        for cand in (path, os.path.join(os.path.dirname(impact_path), "..", "..", os.path.basename(path))):
            try:
                with h5py.File(cand, "r") as c:
                    if c.attrs.get("fragsim_schema") != "fragsim.calibration":
                        continue
                    mac = [float(schema.attr(c["macroscopic"], "fragsim.calibration", "macroscopic", k))
                           for k in ("youngs_modulus_Pa", "poisson_ratio", "bulk_density_kg_m3")]
                    stale = c["provenance"].attrs.get("content_hash") != digest
                    return (*mac, stale)
            except (OSError, KeyError):
                continue
    return None


def main(path, stem):
    with h5py.File(path, "r") as f:
        if f.attrs["fragsim_schema"] != "fragsim.impact":
            raise SystemExit(f"{path}: not a fragsim.impact artifact")
        A = dict(f.attrs)
        S = {k: f["series"][k][()] for k in f["series"]}
        H = {k: f["hertz"][k][()] for k in f["hertz"]}
        arrival = f["wave/arrival_time_s"][()]
        x0 = f["initial/position_m"][()]
        radius = f["particles/radius_m"][()]
        mass = f["particles/mass_kg"][()]
        prov = dict(f["provenance"].attrs)
    params = str(prov.get("params_toml", ""))
    axis_r = param(params, "impact.wave.axis_radius_m")
    if axis_r is None:
        raise SystemExit(f"{path}: no impact.wave.axis_radius_m in /provenance@params_toml")

    v = float(A["speed_m_s"])
    t_fc = float(A["first_contact_time_s"])
    ct_dem = float(A["contact_time_s"])
    ct_h = float(A["hertz_contact_time_s"])
    plate_z = float(A["plate_z_m"])
    e0 = float(A["initial_kinetic_J"])
    t = (S["time_s"] - t_fc) * US
    elastic = S["beam_elastic_J"] + S["contact_elastic_J"]
    released = S["broken_released_J"] - S["break_contact_J"]
    total = S["kinetic_J"] + elastic + S["dissipated_J"] + released

    # Specimen geometry as the stage measures it (impact.cpp): the carving diameter D (the
    # extent with radii for artifacts without it), mass over volume.
    z_lo, z_hi = (x0[:, 2] - radius).min(), (x0[:, 2] + radius).max()
    D = float(A["specimen_diameter_m"]) if "specimen_diameter_m" in A else z_hi - z_lo
    rho = mass.sum() / (np.pi * D**3 / 6.0)

    fig = plt.figure(figsize=(12.0, 9.0))
    gs = fig.add_gridspec(2, 2)
    ax, bx, dx = fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[0, 1]), fig.add_subplot(gs[1, 1])
    gc = gs[1, 0].subgridspec(2, 1, height_ratios=[3.0, 1.0], hspace=0.08)
    cx = fig.add_subplot(gc[0])
    rx = fig.add_subplot(gc[1], sharex=cx)
    parts = os.path.abspath(path).split(os.sep)  # .../<scale>/impact/v<speed>/r<k>.h5
    scale_name = f"{parts[-4]} scale: " if len(parts) >= 4 and parts[-3] == "impact" else ""
    realization = param(params, "cli.realization")
    fig.suptitle(f"Impact at $v_i$ = {v:g} m/s, realization "
                 f"{'?' if realization is None else f'{realization:.0f}'} ({scale_name}"
                 f"{len(radius)} spheres, D = {D * MM:.2f} mm, {int(A['n_broken'])} of {int(A['n_beams'])} "
                 f"beams broken, {A['integrator']}, dt = {A['dt_s']:.2g} s)", fontsize=11)

    # (a) elastic energy, DEM vs Hertz -----------------------------------------------------------
    tmax_a = 1.6 * max(ct_dem if ct_dem > 0 else 0.0, ct_h if ct_h > 0 else 0.0) * US
    if tmax_a <= 0:
        tmax_a = t[-1]
    ax.plot(t, elastic * MJ, "-", color="C0", lw=1.6, label="DEM: beams + contacts")
    ax.plot(t, S["beam_elastic_J"] * MJ, "--", color="C0", lw=0.8, label="DEM: beams only")
    xmax = float(A["hertz_max_approach_m"])
    s, u = hertz_scaled()
    ax.plot(s * xmax / v * US, e0 * u**2.5 * MJ, "-", color="C3", lw=1.2,
            label="Hertz sphere on plate (calibrated E, ν)")
    ax.plot(H["time_s"] * US, H["elastic_energy_J"] * MJ, "o", color="C3", ms=3.5, mfc="none",
            label="Hertz, CVODE samples in the artifact")
    k_pk = int(np.argmax(elastic))
    ax.plot(t[k_pk], elastic[k_pk] * MJ, "v", color="C0", mec="k", ms=7,
            label=f"DEM peak {elastic[k_pk] * MJ:.4g} mJ at {t[k_pk]:.2f} µs")
    ax.plot(s[np.argmax(u)] * xmax / v * US, e0 * MJ, "v", color="C3", mec="k", ms=7,
            label=f"Hertz peak {e0 * MJ:.4g} mJ (= $E_{{kin}}(0)$) at {s[np.argmax(u)] * xmax / v * US:.2f} µs")
    if ct_dem > 0:
        ax.axvline(ct_dem * US, color="C0", ls=":", lw=1.2,
                   label=f"DEM contact time {ct_dem * US:.2f} µs (force < 1 % of peak)")
    else:
        ax.plot([], [], " ", label="DEM contact time: not measured")
    if ct_h > 0:
        ax.axvline(ct_h * US, color="C3", ls=":", lw=1.2, label=f"Hertz contact time {ct_h * US:.2f} µs")
    ax.set_xlim(min(t[0], 0.0), tmax_a)
    ax.set_ylim(0.0, 1.12 * max(e0, elastic.max()) * MJ)
    ax.set_xlabel("time since first contact (µs)")
    ax.set_ylabel("elastic potential energy (mJ)")
    ax.set_title("(a) elastic energy stored in the specimen vs Hertz theory", fontsize=10)
    ax.legend(fontsize=7, loc="upper right")

    # (b) elastic wave ---------------------------------------------------------------------------
    centre = x0.mean(axis=0)
    radial = np.hypot(x0[:, 0] - centre[0], x0[:, 1] - centre[1])
    height = x0[:, 2] - plate_z
    on_axis = radial <= axis_r
    arrived = arrival >= 0.0
    sel = on_axis & (height <= 0.8 * D) & arrived
    above = on_axis & (height > 0.8 * D) & arrived
    missing = on_axis & ~arrived
    ta = (arrival - t_fc) * US
    bx.plot(height[above] * MM, ta[above], "o", ms=3.5, mfc="none", color="0.55",
            label=f"on axis, above 0.8 D (not fitted): {above.sum()}")
    bx.plot(height[sel] * MM, ta[sel], "o", ms=3.5, color="C0", alpha=0.8,
            label=f"fitted: |r| ≤ {axis_r * MM:g} mm from the axis, h ≤ 0.8 D: {sel.sum()}")
    if missing.any():
        bx.plot([], [], " ", label=f"on axis, front never arrived: {missing.sum()}")
    hh = np.linspace(0.0, D, 50)
    if sel.sum() >= 3:
        tt, h = (arrival[sel] - t_fc), height[sel]
        n = len(tt)
        stt = ((tt - tt.mean()) ** 2).sum()
        slope = ((tt - tt.mean()) * (h - h.mean())).sum() / stt
        icpt = h.mean() - slope * tt.mean()
        se = np.sqrt(((h - icpt - slope * tt) ** 2).sum() / (n - 2) / stt)
        hl = np.linspace(max(0.0, h.min()), 0.8 * D, 20)
        bx.plot(hl * MM, (hl - icpt) / slope * US, "-", color="C3", lw=1.5,
                label=f"fit: c = {slope:.0f} ± {se:.0f} m/s")
        stored = float(A["wave_speed_m_s"])
        if stored > 0 and abs(stored - slope) > 1e-6 * abs(stored):
            print(f"{path}: recomputed wave speed {slope:.1f} m/s differs from the stored {stored:.1f} m/s",
                  file=sys.stderr)
        if int(A["wave_points"]) != n:
            print(f"{path}: recomputed {n} wave points, stored {int(A['wave_points'])}", file=sys.stderr)
    cal = calibration_modulus(str(prov.get("inputs", "")), path)
    if cal is not None:
        # The material's density is the bar's bulk density (calibration); the stage's own c0 (its
        # front threshold) divides the mass by the volume of the sphere of diameter D instead.
        E, nu, rho_bulk, stale = cal
        c0 = np.sqrt(E / rho_bulk)
        cL = np.sqrt(E * (1 - nu) / ((1 + nu) * (1 - 2 * nu) * rho_bulk))
        note = " (calibration file changed since)" if stale else ""
        bx.plot(hh * MM, hh / c0 * US, "--", color="k", lw=1.0,
                label=f"bar speed $\\sqrt{{E/\\rho}}$ = {c0:.0f} m/s{note}")
        bx.plot(hh * MM, hh / cL * US, ":", color="k", lw=1.0,
                label=f"P wave $\\sqrt{{E(1-\\nu)/((1+\\nu)(1-2\\nu)\\rho)}}$ = {cL:.0f} m/s")
        bx.text(0.98, 0.03, f"calibration: E = {E * 1e-9:.2f} GPa, ν = {nu:.3f}, ρ = {rho_bulk:.0f} kg/m³ (bar)\n"
                            f"stage's threshold: ρ = m/(πD³/6) = {rho:.0f} kg/m³, "
                            f"$\\sqrt{{E/\\rho}}$ = {np.sqrt(E / rho):.0f} m/s",
                transform=bx.transAxes, ha="right", va="bottom", fontsize=7, color="0.3")
    bx.axvline(0.8 * D * MM, color="0.7", lw=0.8)
    bx.text(0.8 * D * MM, 0.5, " 0.8 D", transform=bx.get_xaxis_transform(), fontsize=7, color="0.5",
            rotation=90, va="center", ha="right")
    bx.set_xlim(0.0, D * MM)
    ymax = np.nanmax(np.r_[ta[sel | above], 0.0])
    bx.set_ylim(min(0.0, np.nanmin(np.r_[ta[sel | above], 0.0])), 1.15 * ymax if ymax > 0 else 1.0)
    bx.set_xlabel("initial height above the plate h (mm)")
    bx.set_ylabel("front arrival time since first contact (µs)")
    bx.set_title(f"(b) elastic wave: acceleration front |a| > {float(A['wave_threshold_m_s2']):.3g} m/s² "
                 f"on the load axis", fontsize=10)
    bx.legend(fontsize=7, loc="upper left")

    # (c) energy balance -------------------------------------------------------------------------
    cx.plot(t, S["kinetic_J"] * MJ, color="C1", label="kinetic")
    cx.plot(t, elastic * MJ, color="C0", label="elastic (beams + contacts)")
    cx.plot(t, S["dissipated_J"] * MJ, color="C2", label="dissipated (damping, friction)")
    cx.plot(t, released * MJ, color="C4", label="released by breaking (net)")
    cx.plot(t, total * MJ, color="k", lw=1.6, label="sum")
    cx.axhline(e0 * MJ, color="k", ls=":", lw=0.8)
    cx.set_ylim(bottom=min(0.0, 1.05 * min((S["kinetic_J"].min(), elastic.min(), released.min())) * MJ),
                top=1.32 * max(e0, total.max()) * MJ)  # room above the sum line for the legend
    sec = cx.secondary_yaxis("right", functions=(lambda e: e / (e0 * MJ), lambda r: r * e0 * MJ))
    sec.set_ylabel("fraction of $E_{kin}(0)$")
    rel = np.abs(total - total[0]).max() / total[0]
    rx.plot(t, (total / e0 - 1.0) * 1e3, color="k", lw=1.0)
    rx.axhline(0.0, color="k", ls=":", lw=0.8)
    rx.set_ylabel("sum/$E_{kin}(0)$ − 1\n(10$^{-3}$)", fontsize=8)
    rx.set_xlabel("time since first contact (µs)")
    plt.setp(cx.get_xticklabels(), visible=False)
    cx.set_ylabel("energy (mJ)")
    cx.set_title(f"(c) energy balance: $E_{{kin}}(0)$ = {e0 * MJ:.4g} mJ, "
                 f"max |sum − $E(0)$| / $E(0)$ = {rel:.2e}", fontsize=10)
    cx.legend(fontsize=7, loc="upper center", ncol=3, columnspacing=1.0, handlelength=1.5)
    cx.set_xlim(t[0], t[-1])

    # (d) plate force, broken beams --------------------------------------------------------------
    dx.plot(t, S["plate_force_N"] * KN, color="C3", label="plate force (DEM)")
    # Hertz force k x^{3/2} = (5/2) E_kin(0)/x_max u^{3/2} on the same scaled solution as in (a).
    dx.plot(s * xmax / v * US, 2.5 * e0 / xmax * u**1.5 * KN, "-", color="C3", lw=0.9, alpha=0.5,
            label=f"Hertz force (peak {2.5 * e0 / xmax * KN:.3g} kN)")
    if ct_dem > 0:
        dx.axvline(ct_dem * US, color="C0", ls=":", lw=1.2, label=f"DEM contact time {ct_dem * US:.2f} µs")
    if ct_h > 0:
        dx.axvline(ct_h * US, color="C3", ls=":", lw=1.2, label=f"Hertz contact time {ct_h * US:.2f} µs")
    dx.set_xlabel("time since first contact (µs)")
    dx.set_ylabel("plate force (kN)", color="C3")
    dx.set_xlim(t[0], t[-1])
    dx.set_ylim(bottom=0.0)
    ex = dx.twinx()
    ex.plot(t, S["broken_count"], color="0.4", lw=1.0, ls="--", label="broken beams")
    ex.set_ylabel("broken beams", color="0.4")
    ex.set_ylim(bottom=0.0)
    h1, l1 = dx.get_legend_handles_labels()
    h2, l2 = ex.get_legend_handles_labels()
    dx.legend(h1 + h2, l1 + l2, fontsize=7, loc="center right")
    dx.set_title(f"(d) plate force (peak {float(A['peak_plate_force_N']) * KN:.3g} kN) and broken beams "
                 f"({A['end_reason']} end at {(float(A['end_time_s']) - t_fc) * US:.1f} µs)", fontsize=10)

    for a in (ax, bx, cx, rx, dx):
        a.grid(alpha=0.3, lw=0.5)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    save(fig, stem)


if __name__ == "__main__":
    args = parse_args(__doc__, "one input artifact", count=1)
    main(args.inputs[0], args.out)
