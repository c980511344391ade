# An independent reference for the crack and run-length analysis, imported by
# label_fit_checks.py, label_fit_scan.py and runlength_check.py (tests/pipeline/checks/).
import math, tomllib
import numpy as np


def components(n, ei, ej, intact):
    """The root of each sphere's fragment: union-find over the intact beams."""
    parent = list(range(n))
    def root(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x
    for i, j, ok in zip(ei, ej, intact):
        if ok:
            parent[root(i)] = root(j)
    return [root(k) for k in range(n)]

def profile(th, C):
    """The smoothed azimuthal profile (relative to uniform), its null se, the cracks' bins and prominences."""
    m = 360
    if len(th) == 0:
        return np.zeros(m), 0.0, [], []
    two_pi = 2 * np.pi
    k = np.clip(np.floor((th - two_pi * np.floor(th / two_pi)) / two_pi * m).astype(int), 0, m - 1)
    count = np.bincount(k, minlength=m).astype(float)
    d = np.arange(m)
    d = np.where(d <= m // 2, d, d - m)
    w = np.exp(-0.5 * (d / (C['peak_smoothing_deg'] / (360.0 / m))) ** 2)
    w /= w.sum()
    lam = len(th) / m
    f = np.array([np.dot(w, count[(j - np.arange(m)) % m]) for j in range(m)]) / lam
    se = math.sqrt((w ** 2).sum() / lam)
    bins, prom = [], []
    for j in range(m):
        if not (f[j] > f[j - 1] and f[j] >= f[(j + 1) % m]):
            continue
        base = -np.inf
        for step in (1, -1):
            low, i = f[j], j
            for _ in range(m - 1):
                i = (i + step) % m
                if f[i] > f[j] or (f[i] == f[j] and i < j):
                    break
                low = min(low, f[i])
            base = max(base, low)
        if (f[j] - base) / se >= C['peak_prominence']:
            bins.append(j)
            prom.append((f[j] - base) / se)
    return f, se, bins, prom

def check_cracks(check, name, imp, f):
    c, C = f['cracks'], f['cracks'].attrs
    prm = {k: tomllib.loads('v = ' + v)['v'] for k, v in
           (l.split(' = ', 1) for l in f['provenance'].attrs['params_toml'].splitlines())}
    keys = ['times_contact_times', 'axis_exclusion_fraction', 'plate_exclusion_fraction', 'theta_bins',
            'min_breaks', 'peak_smoothing_deg', 'peak_prominence', 'onset_min_cracks']
    D = f['first_damage'].attrs
    check(sorted(prm) == sorted(['analysis.cracks.' + k for k in keys] + ['analysis.run_length.times_contact_times',
                                 'analysis.first_damage.break_fraction', 'analysis.first_damage.min_breaks'])
          and all(prm['analysis.cracks.' + k] == C[k] for k in keys if k != 'times_contact_times')
          and all(prm['analysis.first_damage.' + k] == D[k] for k in ('break_fraction', 'min_breaks')),
          f'{name}: @params_toml holds the [cracks] keys, as /cracks records them, [first_damage] as /first_damage '
          f'records them, and [run_length]')
    x0, r, m = imp['initial/position_m'][()], imp['particles/radius_m'][()], imp['particles/mass_kg'][()]
    axis = (m[:, None] * x0).sum(axis=0) / m.sum()
    plate = imp.attrs['plate_z_m']
    rh = (np.hypot(x0[:, 0] - axis[0], x0[:, 1] - axis[1]) + r).max()
    H = (x0[:, 2] + r).max() - plate
    check(abs(C['axis_x_m'] - axis[0]) < 1e-15 and abs(C['axis_y_m'] - axis[1]) < 1e-15
          and math.isclose(C['horizontal_radius_m'], rh, rel_tol=1e-12) and math.isclose(C['height_m'], H, rel_tol=1e-12),
          f'{name}: load axis through the initial centre of mass, R_h = {rh * 1e3:.3f} mm, H = {H * 1e3:.3f} mm')
    bt, bx = imp['breaks/time_s'][()], imp['breaks/midpoint_m'][()].reshape(-1, 3)
    keep = ((np.hypot(bx[:, 0] - axis[0], bx[:, 1] - axis[1]) >= C['axis_exclusion_fraction'] * rh)
            & (bx[:, 2] - plate >= C['plate_exclusion_fraction'] * H))
    theta, tk = np.arctan2(bx[keep, 1] - axis[1], bx[keep, 0] - axis[0]), bt[keep]
    t_fc, t_c, end = imp.attrs['first_contact_time_s'], imp.attrs['contact_time_s'], imp.attrs['end_time_s']
    want = [t_fc + x * t_c for x in prm['analysis.cracks.times_contact_times']
            if t_fc >= 0 and t_c > 0 and t_fc + x * t_c < end] + [max([end] + list(bt))]
    times = c['time_s'][()]
    check(len(times) == len(want) and np.allclose(times, want, rtol=1e-14, atol=0),
          f'{name}: /cracks times {list(np.round(np.array(want) * 1e6, 3))} us (multiples of t_c after first contact, the end)')
    G = int(C['theta_bins'])
    pairs, g, density = c['pairs'][()], c['g'][()], c['azimuth_density'][()]
    bad = []
    for k, t in enumerate(times):
        last = k == len(times) - 1
        th = theta if last else theta[tk <= t]
        n = len(th)
        count = np.zeros(G, dtype=np.int64)
        for i in range(n - 1):  # every pair once, by the smaller arc
            d = np.abs(th[i + 1:] - th[i])
            d = np.minimum(d, 2 * np.pi - d)
            count += np.bincount(np.clip(np.ceil(d / (np.pi / G)).astype(int) - 1, 0, G - 1), minlength=G)
        total = n * (n - 1) // 2
        f_k, se_k, bins, prom = profile(th, C)
        cracks = len(bins) if n >= C['min_breaks'] else 0
        if last:
            end_bins, end_prom = bins, prom
        ok = c['n_breaks'][k] == (len(bt) if last else int((bt <= t).sum())) and c['n_azimuths'][k] == n
        ok &= np.array_equal(pairs[k], count) and int(pairs[k].sum()) == total
        ok &= np.allclose(g[k], count * G / total if total else 0.0, rtol=1e-13, atol=0)
        ok &= math.isclose(c['g_null_se'][k], math.sqrt((G - 1) / total) if total else 0.0, rel_tol=1e-13)
        ok &= np.allclose(density[k], f_k, rtol=1e-12, atol=1e-13)
        ok &= math.isclose(c['azimuth_null_se'][k], se_k, rel_tol=1e-12)
        ok &= c['n_cracks'][k] == cracks and c['defined'][k] == (cracks >= 2)
        ok &= math.isclose(c['spacing_rad'][k], 2 * np.pi / cracks if cracks >= 2 else 0.0, rel_tol=1e-15)
        if not ok:
            bad.append(k)
    check(not bad, f'{name}: /cracks pairs, g, azimuthal profile, cracks and spacing per time recomputed (bad rows: {bad}; '
                   f'N = {list(c["n_azimuths"][()])} of {len(bt)} breaks)')
    n = len(theta)
    status = ('too_few_breaks' if n < C['min_breaks'] else
              {0: 'no_crack', 1: 'single_crack'}.get(len(end_bins), 'ok'))
    want_az = [2 * np.pi * (j + 0.5) / 360 for j in end_bins] if n >= C['min_breaks'] else []
    check(C['status'] == status and C['n_cracks'] == c['n_cracks'][-1] and C['spacing_rad'] == c['spacing_rad'][-1]
          and np.allclose(c['crack_azimuth_rad'][()], want_az, rtol=1e-15, atol=0)
          and np.allclose(c['crack_prominence'][()], end_prom if want_az else [], rtol=1e-9),
          f'{name}: {status}, {C["n_cracks"]} cracks at {[round(math.degrees(a)) for a in want_az]} deg, '
          f'spacing {math.degrees(C["spacing_rad"]):.4g} deg (the end row)')
    # the crack onset: the first row with at least onset_min_cracks cracks
    rows = [k for k in range(len(times)) if c['n_azimuths'][k] >= C['min_breaks'] and c['n_cracks'][k] >= C['onset_min_cracks']]
    if rows:
        k = rows[0]
        ok = (C['onset_status'] == 'ok' and C['onset_row'] == k and C['onset_time_s'] == times[k]
              and C['onset_n_cracks'] == c['n_cracks'][k] and C['onset_spacing_rad'] == c['spacing_rad'][k]
              and math.isclose(C['onset_time_after_contact_s'], times[k] - t_fc if t_fc >= 0 else -1.0, rel_tol=1e-12)
              and math.isclose(C['onset_contact_times'], (times[k] - t_fc) / t_c if t_fc >= 0 and t_c > 0 else -1.0,
                               rel_tol=1e-12))
    else:
        ok = C['onset_status'] == 'no_onset' and C['onset_row'] == -1 and C['onset_time_s'] == -1
    check(ok, f'{name}: crack onset {C["onset_status"]} at row {C["onset_row"]} '
              f'({C["onset_time_after_contact_s"] * 1e6:.3g} us after first contact, {C["onset_n_cracks"]} cracks)')
    check_first_damage(check, name, imp, f, axis, plate)
    return int(C['n_cracks']), float(C['spacing_rad'])

def check_first_damage(check, name, imp, f, axis, plate):
    """/first_damage recomputed from the impact's break events (docs/artifacts.md)."""
    D = f['first_damage'].attrs
    bt, bx = imp['breaks/time_s'][()], imp['breaks/midpoint_m'][()].reshape(-1, 3)
    diameter, t_fc = imp.attrs['specimen_diameter_m'], imp.attrs['first_contact_time_s']
    B = len(bt)
    if B < D['min_breaks']:
        check(D['status'] == 'too_few_breaks' and len(f['first_damage/break']) == 0,
              f'{name}: first damage not located ({B} breaks < {D["min_breaks"]})')
        return
    k = min(B, max(math.ceil(D['break_fraction'] * B), D['min_breaks']))
    first = np.argsort(bt, kind='stable')[:k]
    cen = bx[first].mean(axis=0)
    h = (cen[2] - plate) / diameter
    rho = math.hypot(cen[0] - axis[0], cen[1] - axis[1]) / diameter
    spread = math.sqrt(((bx[first, 0] - axis[0]) ** 2 + (bx[first, 1] - axis[1]) ** 2).mean()) / diameter
    t = bt[first[-1]] - t_fc if t_fc >= 0 else -1.0
    check(D['status'] == 'ok' and np.array_equal(f['first_damage/break'][()], first) and D['n_first'] == k
          and D['n_breaks'] == B and math.isclose(D['height_diameters'], h, rel_tol=1e-9, abs_tol=1e-12)
          and math.isclose(D['radial_offset_diameters'], rho, rel_tol=1e-9, abs_tol=1e-12)
          and math.isclose(D['radial_spread_diameters'], spread, rel_tol=1e-9, abs_tol=1e-12)
          and math.isclose(D['time_after_contact_s'], t, rel_tol=1e-12) and D['diameter_m'] == diameter,
          f'{name}: first damage, the first {k} of {B} breaks: {h:.3g} D above the plate, {rho:.3g} D off the axis '
          f'(spread {spread:.3g} D), {t * 1e6:.3g} us after first contact')

def check_run_length(check, name, imp, f):
    """/run_length recomputed: the fragments of the beams not broken by each cut-off (docs/artifacts.md)."""
    R, A = f['run_length'], f['run_length'].attrs
    fs = tomllib.loads(f['provenance'].attrs['params_toml'])['analysis']['run_length']['times_contact_times']
    t_fc, t_c, end = imp.attrs['first_contact_time_s'], imp.attrs['contact_time_s'], imp.attrs['end_time_s']
    bt, bb = imp['breaks/time_s'][()], imp['breaks/beam'][()]
    end = max([end] + list(bt))
    measured = t_fc >= 0 and t_c > 0
    ei, ej, fin = imp['beams/end_i'][()], imp['beams/end_j'][()], imp['beams/intact'][()]
    mass = imp['particles/mass_kg'][()]
    n = len(mass)
    check(len(set(bb.tolist())) == len(bb) and not fin[bb].any(),
          f'{name}: every break event is of a distinct beam, broken at the end ({len(bb)} of {int((fin == 0).sum())} broken)')
    def summary(t):
        intact = fin.copy()
        intact[bb[bt > t]] = 1
        roots = components(n, ei, ej, intact)
        comp = {}
        for k in range(n):
            comp[roots[k]] = comp.get(roots[k], 0.0) + mass[k]
        m = np.sort(np.array(list(comp.values())) / mass.sum())[::-1]
        M1, M2 = m[1:].sum(), (m[1:] ** 2).sum()
        return int((bt <= t).sum()), len(m), m[0], m[1] if len(m) > 1 else 0.0, M2 / M1 if M1 > 0 else 0.0
    rows = [(x, t_fc + x * t_c) for x in fs] if measured else [(-1.0, -1.0)] * len(fs)
    rows.append(((end - t_fc) / t_c if measured else -1.0, end))
    ok = len(R['time_s']) == len(rows) and A['n_cutoffs'] == len(fs) and A['end_time_s'] == end
    bad = []
    for k, (x, t) in enumerate(rows if ok else []):
        last = k == len(rows) - 1
        good = math.isclose(R['cutoff_contact_times'][k], x, rel_tol=1e-12) and math.isclose(R['time_s'][k], t, rel_tol=1e-14)
        good &= R['defined'][k] == (1 if measured or last else 0)
        if R['defined'][k]:
            b, nf, m1, m2, mm = summary(min(t, end))
            good &= R['after_end'][k] == (1 if t >= end else 0)
            good &= (R['n_breaks'][k], R['n_fragments'][k]) == (b, nf) and math.isclose(R['largest'][k], m1, rel_tol=1e-12)
            good &= math.isclose(R['second'][k], m2, rel_tol=1e-12, abs_tol=1e-15)
            good &= math.isclose(R['m2_over_m1'][k], mm, rel_tol=1e-10, abs_tol=1e-15)
        else:
            good &= R['largest'][k] == -1 and R['n_fragments'][k] == -1
        if not good:
            bad.append(k)
    fa = f.attrs
    ok &= not bad and R['n_fragments'][-1] == fa['n_fragments'] and R['largest'][-1] == fa['largest_mass_fraction']
    check(ok, f'{name}: /run_length at {fs} t_c and the end recomputed from the breaks (bad rows {bad}): '
              f'largest {list(np.round(R["largest"][()], 4))}, fragments {list(R["n_fragments"][()])}, '
              f'after the end {list(R["after_end"][()])}')
