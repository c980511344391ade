"""The agglomerate (pack) and specimen (bond) checks of artifact_checks.py: particles, beams,
packing, thresholds, and the specimen's record of its input."""
import math
import os
import re

import h5py
import numpy as np

from artifact_lib import check, check_generic, check_params, content_hash, done, expected_params, read_params

AGGLOMERATE_UNITS = {'particles/id': '1', 'particles/position_m': 'm', 'particles/orientation': '1',
                     'particles/radius_m': 'm', 'particles/mass_kg': 'kg'}
SPECIMEN_UNITS = dict(AGGLOMERATE_UNITS, **{
    'beams/end_i': '1', 'beams/end_j': '1', 'beams/rest_length_m': 'm', 'beams/rest_frame_i': '1',
    'beams/rest_frame_j': '1', 'beams/strain_threshold': '1', 'beams/rotation_threshold_rad': 'rad',
    'beams/intact': '1', 'beams/midpoint_m': 'm'})


def check_particles(name, f, prm):
    ids = f['particles/id'][()]
    x = f['particles/position_m'][()]
    q = f['particles/orientation'][()]
    r = f['particles/radius_m'][()]
    m = f['particles/mass_kg'][()]
    n = len(ids)
    check(x.shape == (n, 3) and q.shape == (n, 4) and r.shape == (n,) and m.shape == (n,),
          f'{name}: particle datasets have {n} rows (position (N,3), orientation (N,4))')
    check(len(np.unique(ids)) == n, f'{name}: particle ids unique')
    d1 = prm['particles.spheres.diameter_large_m']
    d2 = d1 * prm['particles.spheres.diameter_ratio']
    big = np.isclose(r, d1 / 2, rtol=1e-14, atol=0)
    small = np.isclose(r, d2 / 2, rtol=1e-14, atol=0)
    check(bool(np.all(big | small)), f'{name}: every radius is D1/2 or D2/2 ({d1 / 2:g}, {d2 / 2:g} m)')
    frac = big.mean() if n else 0
    # Each sphere is D1 or D2 with probability 1/2: the D1 fraction is binomial; 4 sigma.
    sigma = 0.5 / math.sqrt(max(n, 1))
    check(abs(frac - 0.5) < 4 * sigma, f'{name}: D1 fraction {frac:.3f} within 4 sigma ({4 * sigma:.3f}) of 1/2')
    rho = prm['particles.spheres.density_kg_m3']
    mass_err = np.max(np.abs(m / (rho * 4 / 3 * np.pi * r ** 3) - 1)) if n else 0
    check(mass_err < 1e-12, f'{name}: mass = rho 4/3 pi r^3 (max rel. error {mass_err:.1e})')
    qn = np.max(np.abs(np.linalg.norm(q, axis=1) - 1)) if n else 0
    check(qn < 1e-12, f'{name}: orientations are unit quaternions (max |1-|q|| {qn:.1e})')
    return ids, x, r, m, d1


def cmd_agglomerate(a):
    check_generic(a.file, 'fragsim.agglomerate', 'pack', AGGLOMERATE_UNITS, documented=False)
    name = os.path.basename(a.file)
    with h5py.File(a.file, 'r') as f:
        shape = f.attrs.get('shape')
        check(shape == a.shape, f'{name}: @shape {shape!r} == {a.shape!r} (the specimen it was packed for)')
        text = f['provenance'].attrs['params_toml']
        prm = read_params(f)
        exp = expected_params(a.src, ['particles', 'packing'], a.scale,
                              ['particles', 'packing.gas', 'packing.compaction', f'packing.{a.shape}'])
        check_params(name, prm, exp, text)
        check(f['provenance'].attrs['inputs'] == '', f'{name}: @inputs empty (pack reads no artifact)')
        seeds = dict(f['provenance/seeds'].attrs)
        want = exp[f'packing.{a.shape}.seed']
        check(seeds == {'packing': want}, f'{name}: seeds {seeds} == {{packing: {want}}}')
        ids, x, r, m, d1 = check_particles(name, f, prm)
        n = len(ids)
        count = exp[f'packing.{a.shape}.count']
        check(n == count and f.attrs['n_particles'] == n,
              f'{name}: {n} particles == packing.{a.shape}.count {count} == @n_particles {f.attrs["n_particles"]}')
        check(f.attrs['compaction_acceleration_m_s2'] == exp['packing.compaction.acceleration_m_s2'],
              f'{name}: @compaction_acceleration_m_s2 {f.attrs["compaction_acceleration_m_s2"]:g} == params')
        core = exp['packing.compaction.core_radius_diameters'] * exp['particles.spheres.diameter_large_m']
        check(abs(f.attrs['compaction_core_radius_m'] - core) <= 1e-15 * core,
              f'{name}: @compaction_core_radius_m {f.attrs["compaction_core_radius_m"]:g} == core_radius_diameters D1 {core:g}')
        check(f.attrs['gas_steps'] == exp['packing.gas.steps'],
              f'{name}: @gas_steps {f.attrs["gas_steps"]} == packing.gas.steps')
        cs = f.attrs['compaction_steps']
        check(exp['packing.compaction.min_steps'] <= cs <= exp['packing.compaction.max_steps'],
              f'{name}: @compaction_steps {cs} within [min_steps, max_steps]')
        # informational, not asserted: whether compaction met its stop criterion
        print(f'  info: {name}: settled={f.attrs["settled"]}, final rms speed '
              f'{f.attrs["final_rms_speed_m_s"]:.3g} m/s (stop_speed {exp["packing.compaction.stop_speed_m_s"]:g})')
    done()


def cmd_specimen(a):
    check_generic(a.file, 'fragsim.specimen', 'bond', SPECIMEN_UNITS)
    name = os.path.basename(a.file)
    shape = a.shape
    with h5py.File(a.file, 'r') as f, h5py.File(a.agglomerate, 'r') as g:
        text = f['provenance'].attrs['params_toml']
        prm = read_params(f)
        exp = expected_params(a.src, ['particles', 'beams', 'bonding'], a.scale,
                              ['particles', 'beams', 'bonding.delaunay', 'bonding.stiffening',
                               'bonding.rest_check', f'bonding.{shape}'])
        check_params(name, prm, exp, text)
        seeds = dict(f['provenance/seeds'].attrs)
        want = exp[f'bonding.{shape}.threshold_seed']
        check(seeds == {'thresholds': want}, f'{name}: seeds {seeds} == {{thresholds: {want}}}')
        check_input(f, a.file, a.agglomerate)

        ids, x, r, m, d1 = check_particles(name, f, prm)
        n = len(ids)
        agg_ids = g['particles/id'][()]
        check(0 < n < len(agg_ids) and bool(np.all(np.isin(ids, agg_ids))),
              f'{name}: {n} particles, a proper subset of the agglomerate\'s {len(agg_ids)} ids')
        check(f.attrs['shape'] == shape, f'{name}: @shape = {f.attrs["shape"]!r}')
        if shape == 'sphere':
            size = np.array([exp['bonding.sphere.diameter_m']] * 3)
            volume = np.pi * size[0] ** 3 / 6
        else:
            size = np.array(exp['bonding.bar.size_m'], dtype=float)
            volume = float(np.prod(size))
        got = np.array([f.attrs['shape_x_m'], f.attrs['shape_y_m'], f.attrs['shape_z_m']])
        check(np.array_equal(got, size), f'{name}: @shape_x/y/z_m {got} == params {size}')
        # Expected count from the solid-fraction band below and the mean sphere volume.
        v_mean = np.mean(4 / 3 * np.pi * r ** 3)
        lo, hi = 0.55 * volume / v_mean, 0.72 * volume / v_mean
        check(lo <= n <= hi, f'{name}: {n} particles within [{lo:.0f}, {hi:.0f}] = [0.55, 0.72] x '
                             f'shape volume / mean sphere volume')
        check(f.attrs['n_particles'] == n, f'{name}: @n_particles {f.attrs["n_particles"]} == {n} rows')
        # Carved by centre inside the shape, then shifted to its centre of mass: every centre is
        # within the shape grown by one D1 (the shift is far below D1), and the shape is filled.
        com = (m[:, None] * x).sum(0) / m.sum()
        check(np.linalg.norm(com) < 1e-12 * size.max(), f'{name}: centre of mass at the origin ({np.linalg.norm(com):.1e} m)')
        if shape == 'sphere':
            rmax = np.linalg.norm(x, axis=1).max()
            check(size[0] / 2 - d1 <= rmax <= size[0] / 2 + d1,
                  f'{name}: max centre distance {rmax * 1e3:.3f} mm within D/2 +- D1 ({size[0] / 2 * 1e3:g} mm)')
        else:
            ext = np.abs(x).max(0)
            check(bool(np.all((size / 2 - d1 <= ext) & (ext <= size / 2 + d1))),
                  f'{name}: max |x|,|y|,|z| {np.round(ext * 1e3, 3)} mm within half-size +- D1 {size / 2 * 1e3} mm')

        # Beams.
        ei, ej = f['beams/end_i'][()], f['beams/end_j'][()]
        nb = len(ei)
        L = f['beams/rest_length_m'][()]
        intact = f['beams/intact'][()]
        check(nb > 0 and f.attrs['n_beams'] == nb, f'{name}: {nb} beams == @n_beams {f.attrs["n_beams"]}')
        shapes_ok = all(f[d].shape[0] == nb for d in SPECIMEN_UNITS if d.startswith('beams/'))
        check(shapes_ok and f['beams/rest_frame_i'].shape == (nb, 4) and f['beams/midpoint_m'].shape == (nb, 3),
              f'{name}: every beam dataset has {nb} rows')
        ends_ok = bool(np.all((0 <= ei) & (ei < ej) & (ej < n)))
        check(ends_ok, f'{name}: 0 <= end_i < end_j < N for every beam')
        pairs = ei.astype(np.int64) * n + ej
        check(len(np.unique(pairs)) == nb, f'{name}: no duplicate beams')
        check(bool(np.all(intact == 1)), f'{name}: every beam intact in a fresh specimen')
        if not ends_ok:
            done()
        dist = np.linalg.norm(x[ej] - x[ei], axis=1)
        lerr = np.max(np.abs(L / dist - 1))
        check(lerr < 1e-9, f'{name}: rest_length_m == |x_j - x_i| at rest (max rel. error {lerr:.1e})')
        mid = f['beams/midpoint_m'][()]
        merr = np.max(np.abs(mid - 0.5 * (x[ei] + x[ej])))
        check(merr < 1e-15, f'{name}: midpoint_m == (x_i + x_j)/2 (max error {merr:.1e} m)')
        # Delaunay length rule (bonding.delaunay.max_length_factor) at the packed positions; the
        # stiffening moves spheres by far less than 1 % of a radius, and overlaps in the packing
        # are far below 5 % (Hertz forces would exceed the compaction field by orders of magnitude).
        factor = exp['bonding.delaunay.max_length_factor']
        ratio = L / (r[ei] + r[ej])
        check(0.95 <= ratio.min() and ratio.max() <= 1.01 * factor,
              f'{name}: rest length / (R_i + R_j) in [{ratio.min():.4f}, {ratio.max():.4f}] within '
              f'[0.95, 1.01 x {factor}]')
        deg = np.bincount(np.r_[ei, ej], minlength=n)
        check(deg.min() >= 1, f'{name}: every particle has a beam (min {deg.min()}, max {deg.max()} beams per particle)')

        # Beams per particle (= Z/2, Z the mean number of beams at a sphere). Upper bound, hard:
        # at phi <= 0.72 a sphere has at most phi (2.8)^3 - 1 = 14.8 neighbours within the Delaunay
        # cut 1.4 (R_i + R_j) = 2.8 R, so Z/2 <= 7.4 even in the bulk. In the bulk of a dense random
        # packing the Delaunay graph has Z ~ 13-14, of which the length rule drops ~1/6, so Z/2 >= 5
        # (asserted below on the sphere's interior). At tiny scale the specimen is 3 to 6 diameters
        # across: most spheres lie within one cut length of the surface and lose the beams to
        # spheres carved away; a sphere at a face keeps at least the inward half of its shell, so
        # even a specimen all at faces (the 3 x 3 x 6 diameter bar) keeps >= half the bulk: 2.5.
        bpp = nb / n
        check(f.attrs['beams_per_particle'] == bpp,
              f'{name}: @beams_per_particle {f.attrs["beams_per_particle"]:.4f} == n_beams / n_particles')
        check(2.5 <= bpp <= 7.4, f'{name}: beams per particle {bpp:.3f} within [2.5, 7.4]')
        if shape == 'sphere':
            cut = 2 * factor * d1 / 2  # largest beam length
            inner = np.linalg.norm(x, axis=1) <= size[0] / 2 - cut
            if inner.sum() >= 10:
                b_in = deg[inner].mean() / 2
                check(bpp < b_in and 5 <= b_in <= 7.4,
                      f'{name}: interior spheres (>= one cut length {cut * 1e3:.2f} mm inside, {inner.sum()} '
                      f'of them) have {b_in:.3f} beams each: in the bulk range [5, 7.4] and more than '
                      f'the mean {bpp:.3f} '
                      f'(surface-dominated)')
            else:
                print(f'  info: {name}: only {inner.sum()} interior spheres, interior check skipped')

        # Solid fraction and bulk density from the datasets.
        phi = np.sum(4 / 3 * np.pi * r ** 3) / volume
        check(abs(f.attrs['solid_fraction'] - phi) <= 1e-12 * phi,
              f'{name}: @solid_fraction {f.attrs["solid_fraction"]:.6f} == sum of sphere volumes / shape volume {phi:.6f}')
        check(0.55 <= phi <= 0.72, f'{name}: solid fraction {phi:.4f} within [0.55, 0.72]')
        rho_b = m.sum() / volume
        check(abs(f.attrs['bulk_density_kg_m3'] - rho_b) <= 1e-12 * rho_b,
              f'{name}: @bulk_density_kg_m3 {f.attrs["bulk_density_kg_m3"]:.2f} == mass / volume')

        # Fabric tensor of the beam directions. For M independent isotropic directions an
        # eigenvalue scatters about 1/3 with s.d. ~ sqrt(4/45 / M) (0.011 at M = 780, 0.017 at
        # M = 300) and the carving of a 1:1:2 bar cuts more x/y than z beams (~0.02 at tiny), so
        # 0.05 is ~3 s.d. of the scatter plus the bar's surface anisotropy; a packing or carving
        # bias of 15 % along one axis fails it.
        nvec = (x[ej] - x[ei]) / dist[:, None]
        fab = nvec.T @ nvec / nb
        ev = np.linalg.eigvalsh(fab)
        stored = np.array([f.attrs[f'fabric_eigenvalue_{k}'] for k in range(3)])
        check(np.max(np.abs(np.sort(stored) - ev)) < 1e-12,
              f'{name}: @fabric_eigenvalue_0..2 {np.round(stored, 4)} == recomputed {np.round(ev, 4)}')
        check(abs(ev.sum() - 1) < 1e-12, f'{name}: fabric trace {ev.sum():.15f} == 1')
        check(bool(np.all(np.abs(ev - 1 / 3) < 0.05)),
              f'{name}: fabric eigenvalues {np.round(ev, 4)} each within 0.05 of 1/3 '
              f'(max deviation {np.max(np.abs(ev - 1 / 3)):.4f})')

        # Residuals after the rest-state reset. Force scale of a beam at 1e-3 strain: E_b A 1e-3.
        eb = exp['beams.elastic.youngs_modulus_Pa']
        db = exp['beams.elastic.diameter_m']
        area = np.pi * db ** 2 / 4
        f_scale = eb * area * 1e-3
        fmax = f.attrs['residual_max_force_N']
        check(0 <= fmax < 1e-6 * f_scale,
              f'{name}: residual max force {fmax:.2e} N < 1e-6 x E_b A 1e-3 = {1e-6 * f_scale:.2e} N')
        tmax = f.attrs['residual_max_torque_N_m']
        check(0 <= tmax < 1e-6 * f_scale * db,
              f'{name}: residual max torque {tmax:.2e} N m < 1e-6 x E_b A 1e-3 d = {1e-6 * f_scale * db:.2e} N m')
        # Speed scale: particle speed of a 1e-3 strain wave, 1e-3 sqrt(E_b / rho).
        v_scale = 1e-3 * math.sqrt(eb / prm['particles.spheres.density_kg_m3'])
        v0 = f.attrs['residual_max_speed_m_s']
        check(0 <= v0 < 1e-6 * v_scale, f'{name}: speed after reset {v0:.2e} m/s < 1e-6 x {v_scale:.2f} m/s')
        steps = f.attrs['rest_check_steps']
        check(steps == exp['bonding.rest_check.steps'] and steps > 0,
              f'{name}: rest check ran {steps} steps == bonding.rest_check.steps')
        v1 = f.attrs['rest_check_max_speed_end_m_s']
        check(0 <= v1 < 1e-6 * v_scale, f'{name}: rest check max speed {v1:.2e} m/s < 1e-6 x {v_scale:.2f} m/s')
        u1 = f.attrs['rest_check_max_displacement_m']
        check(0 <= u1 < 1e-6 * 1e-3 * d1,
              f'{name}: rest check max displacement {u1:.2e} m < 1e-6 x 1e-3 x D1 = {1e-9 * d1:.1e} m')

        # Thresholds (P6): Weibull(scale, shape); Kolmogorov-Smirnov at a 1e-4 false-alarm rate
        # (a wrong shape k = 10 for 3, or a wrong scale by 10 %, gives D > 0.15 at M = 300).
        k = exp['beams.thresholds.weibull_shape']
        for ds, scale in (('beams/strain_threshold', exp['beams.thresholds.strain_scale']),
                          ('beams/rotation_threshold_rad', math.radians(exp['beams.thresholds.rotation_scale_deg']))):
            v = np.sort(f[ds][()])
            cdf = -np.expm1(-(v / scale) ** k)
            i = np.arange(1, nb + 1)
            ks = max(np.max(i / nb - cdf), np.max(cdf - (i - 1) / nb))
            crit = math.sqrt(-math.log(1e-4 / 2) / (2 * nb))
            check(v[0] > 0 and ks < crit,
                  f'{name}: {ds} Weibull(x0={scale:.4g}, k={k:g}): KS statistic {ks:.4f} < {crit:.4f} (alpha 1e-4)')
    done()


def check_input(f, path, agglomerate):
    name = os.path.basename(path)
    line = f['provenance'].attrs['inputs']
    with h5py.File(agglomerate, 'r') as g:
        stored = g['provenance'].attrs['content_hash']
    m = re.fullmatch(r'([0-9a-f]{64})  (.+)\n', line)
    if not check(m is not None, f'{name}: @inputs is one sha256sum-style line ({line!r})'):
        return
    check(m.group(1) == stored == content_hash(agglomerate),
          f'{name}: @inputs hash {m.group(1)[:12]}... == the agglomerate\'s stored and recomputed content hash')
    check(os.path.realpath(m.group(2)) == os.path.realpath(agglomerate) or
          os.path.basename(m.group(2)) == os.path.basename(agglomerate),
          f'{name}: @inputs names the agglomerate ({m.group(2)})')
