#!/usr/bin/env bash
# Pipeline test (issue 5): `make SCALE=tiny fit` from clean in a scratch DATA_ROOT runs pack, bond,
# calibrate, impact, label and fit. Checks: the fragments artifact against its impact (the
# labelling recomputed here from the impact's intact beams; particle counts add to N, masses to
# M_tot; per-fragment sums; summary and M2/M1 of SPEC §5.8), units, content hash and sidecar; its
# /cracks group (SPEC §5.4) recomputed from the impact's breaks (exclusions, times, exact pair
# counts by angular separation, g, mode powers, the spacing rule); its /run_length group (the
# fragments counting only the beams broken by each cut-off, recomputed from the impact's break
# events; the run-length table of pipeline/report/runlength.py on a scan); the fit artifact (inputs,
# regimes, F(m) a probability density, statuses, the crack spacing over realizations); the macro
# file parses and holds every macro docs/artifacts.md lists; --macro-prefix prefixes every name
# (and LaTeX loads both files side by side, when pdflatex is there), a bad prefix is refused; a
# second make runs nothing; touching params/analysis.toml reruns exactly label and fit; a removed
# results.tex reruns only fit; `make figures paper` then makes figures 2-11 and the report (after
# the verify step), and a second one runs nothing.
# Usage: test_label_fit.sh STAGE_BIN_DIR SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" label_fit "$@"
source "$(dirname "${BASH_SOURCE[0]}")/make_lib.sh"

for exe in fragsim-label fragsim-fit fragsim-impact fragsim-calibrate; do
  [ -x "$STAGES/$exe" ] || { echo "FAIL: $TEST_NAME: no executable $STAGES/$exe"; exit 1; }
done
# the analysis stages run, sorted: "fit,label" (one label per impact of the tiny design)
analysis_cmds() { sed -nE 's/.*fragsim-(label|fit) --params.*/\1/p' "$1" | sort | tr '\n' ',' | sed 's/,$//'; }
all_cmds() { grep -cE 'fragsim-(pack|bond|calibrate|impact|label|fit) --params' "$1" || true; }

warm_up_build
echo "-- make fit (from clean)"
rc=0
mk fit > "$TMP/make1.log" 2>&1 || rc=$?
expect "make fit exits 0 (got $rc)" [ $rc = 0 ]
[ $rc = 0 ] || tail -30 "$TMP/make1.log" | sed 's/^/     /'
rebase_exe_stamp
expect "it ran label and fit ($(analysis_cmds "$TMP/make1.log"))" [ "$(analysis_cmds "$TMP/make1.log")" = "fit,label" ]

echo "-- the artifacts"
# /cracks of a fragments artifact recomputed from its impact (docs/artifacts.md, fragsim.fragments)
cat > "$TMP/cracks_ref.py" << 'PYEOF'
import math, tomllib
import numpy as np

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
    # the crack onset (issue 15): the first row with at least onset_min_cracks cracks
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
        parent = list(range(n))
        def root(x):
            while parent[x] != x:
                parent[x] = parent[parent[x]]
                x = parent[x]
            return x
        for i, j, ok in zip(ei, ej, intact):
            if ok:
                parent[root(i)] = root(j)
        comp = {}
        for k in range(n):
            comp[root(k)] = comp.get(root(k), 0.0) + mass[k]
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
PYEOF
cat > "$TMP/checks.py" << 'PYEOF'
import glob, math, os, re, sys
import h5py, numpy as np
sys.path.insert(0, os.path.dirname(sys.argv[1]))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import artifact_checks as ac
from artifact_checks import check
from cracks_ref import check_cracks, check_run_length

data = sys.argv[2]
impacts = sorted(glob.glob(f'{data}/impact/v*/r*.h5'))
frags = sorted(glob.glob(f'{data}/fragments/v*/r*.h5'))
check(len(impacts) >= 1 and [p.replace('/impact/', '/fragments/') for p in impacts] == frags,
      f'one fragments artifact per impact ({len(frags)} of {len(impacts)})')

def generic(path, schema, stage, sidecar):
    name = os.path.relpath(path, data)
    with h5py.File(path, 'r') as f:
        want_version = {'fragsim.fragments': 4, 'fragsim.fit': 3}.get(schema, 1)
        check(f.attrs['fragsim_schema'] == schema and f.attrs['fragsim_schema_version'] == want_version,
              f'{name}: schema {f.attrs["fragsim_schema"]} v{f.attrs["fragsim_schema_version"]}')
        check(f['provenance'].attrs['stage'] == stage, f'{name}: @stage = {f["provenance"].attrs["stage"]}')
        names = ac.datasets(f)
        bad = [d for d in names if f[d].attrs.get('units') != ac.unit_from_name(d.split('/')[-1])]
        check(not bad, f'{name}: {len(names)} datasets, units match their names (bad: {bad})')
        nonfinite = [d for d in names if f[d].dtype.kind == 'f' and not np.all(np.isfinite(f[d][()]))]
        check(not nonfinite, f'{name}: no non-finite values ({nonfinite})')
        shapes = {d: f[d].shape for d in names}
        dtypes = {d: f[d].dtype for d in names}
        stored = f['provenance'].attrs['content_hash']
    check(ac.content_hash(path) == stored, f'{name}: stored content hash == recomputed (docs section 5)')
    if sidecar:
        ac.check_xdmf(path, shapes, dtypes)

def components(n, ei, ej, intact):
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

crack_of = {}
for ip, fp in zip(impacts, frags):
    generic(fp, 'fragsim.fragments', 'label', True)
    name = os.path.relpath(fp, data)
    with h5py.File(ip, 'r') as imp, h5py.File(fp, 'r') as f:
        n = imp['particles/id'].shape[0]
        mass = imp['particles/mass_kg'][()]
        label = f['particles/fragment'][()]
        counts = f['fragments/particles'][()]
        fmass = f['fragments/mass_kg'][()]
        frac = f['fragments/mass_fraction'][()]
        A = f.attrs
        inputs = f['provenance'].attrs['inputs']
        check(inputs.split()[1] == ip and inputs.split()[0] == imp['provenance'].attrs['content_hash'],
              f'{name}: records its impact and its content hash as input')
        check(int(counts.sum()) == n == A['n_particles'], f'{name}: particle counts add to N = {n} ({counts.sum()})')
        check(math.isclose(fmass.sum(), mass.sum(), rel_tol=1e-12) and math.isclose(A['total_mass_kg'], mass.sum(), rel_tol=1e-14),
              f'{name}: fragment masses add to M_tot = {mass.sum():.6g} kg ({fmass.sum():.6g})')
        check(math.isclose(frac.sum(), 1.0, rel_tol=1e-12), f'{name}: mass fractions add to 1 ({frac.sum():.15f})')
        # The partition, recomputed from the impact's intact beams.
        comp = components(n, imp['beams/end_i'][()], imp['beams/end_j'][()], imp['beams/intact'][()])
        ours = {}
        same = True
        for k in range(n):
            same &= ours.setdefault(comp[k], label[k]) == label[k]
        check(same and len(ours) == len(counts) == A['n_fragments'],
              f'{name}: the labelling is the components of the intact beams ({len(ours)} components, {len(counts)} fragments)')
        check(np.array_equal(np.bincount(label, minlength=len(counts)), counts)
              and np.allclose(np.bincount(label, weights=mass, minlength=len(counts)), fmass, rtol=1e-12),
              f'{name}: per-fragment counts and masses are the sums over their spheres')
        check(np.all(np.diff(fmass) <= 0), f'{name}: fragments sorted by mass, largest first')
        check(np.allclose(f['fragments/size'][()], np.cbrt(frac), rtol=1e-14), f'{name}: size = m^(1/3)')
        x0 = imp['initial/position_m'][()]
        com0 = np.array([np.bincount(label, weights=mass * x0[:, c]) for c in range(3)]).T / fmass[:, None]
        check(np.allclose(com0, f['fragments/initial_centroid_m'][()], rtol=1e-10, atol=1e-15),
              f'{name}: initial centroids from the impact\'s initial positions')
        m = np.sort(frac)[::-1]
        M1, M2 = m[1:].sum(), (m[1:] ** 2).sum()
        check(math.isclose(A['largest_mass_fraction'], m[0], rel_tol=1e-14)
              and math.isclose(A['second_mass_fraction'], m[1] if len(m) > 1 else 0.0, rel_tol=1e-14)
              and math.isclose(A['m2_over_m1'], M2 / M1 if M1 > 0 else 0.0, rel_tol=1e-12),
              f'{name}: largest {m[0]:.4f}, second {m[1] if len(m) > 1 else 0:.4f}, M2/M1 = {A["m2_over_m1"]:.4g} (SPEC §5.8)')
        check(A['n_singletons'] == int((counts == 1).sum()) and A['n_intact_beams'] == int(imp['beams/intact'][()].sum()),
              f'{name}: {A["n_singletons"]} singletons, {A["n_intact_beams"]} intact beams')
        crack_of[(A['speed_m_s'], A['realization_seed'])] = check_cracks(check, name, imp, f)
        check_run_length(check, name, imp, f)

fit = f'{data}/fit.h5'
generic(fit, 'fragsim.fit', 'fit', False)
with h5py.File(fit, 'r') as f:
    inputs = [l.split() for l in f['provenance'].attrs['inputs'].splitlines()]
    check(sorted(p for _, p in inputs) == frags, f'fit.h5: records the {len(inputs)} fragments artifacts as inputs')
    for h, p in inputs:
        with h5py.File(p, 'r') as g:
            check(h == g['provenance'].attrs['content_hash'], f'fit.h5: input hash of {os.path.relpath(p, data)}')
    speeds = f['regimes/speed_m_s'][()]
    design = open(f'{data}/design.mk').read()
    want = [float(x) for x in re.search(r'SPEEDS := (.*)', design).group(1).split()]
    check(list(speeds) == want, f'fit.h5: regimes at the design speeds {want}')
    check(int(f['regimes/n_realizations'][()].sum()) == len(frags) == f.attrs['n_impacts'],
          f'fit.h5: {f.attrs["n_impacts"]} realizations in all')
    largest = sorted(h5py.File(p, 'r').attrs['largest_mass_fraction'] for p in frags)
    check(np.allclose(sorted(f['realizations/largest'][()]), largest, rtol=1e-14), 'fit.h5: per-impact largest as labelled')
    edges = f['distributions/mass_bin_edges'][()]
    check(np.all(np.diff(np.log10(edges)) > 0) and edges[-1] == 1.0, f'fit.h5: {len(edges) - 1} log bins up to m = 1')
    for v in speeds:
        g = f[f'distributions/v{v:g}']
        dens = g['density'][()]
        check(int(g['counts'][()].sum()) == g.attrs['n_fragments'] and math.isclose((dens * np.diff(edges)).sum(), 1.0, rel_tol=1e-12),
              f'v{v:g}: {g.attrs["n_fragments"]} fragments; F(m) integrates to 1')
        check(g['q3'][()][-1] == 1.0 and np.all(np.diff(g['q3'][()]) > 0), f'v{v:g}: Q3 rises to 1')
        for fitname in ('power_law', 'power_law_mle', 'q3_weibull', 'combined', 'q3_weibull_large', 'two_part'):
            a = g[fitname].attrs
            params = [p for p in a['parameters'].split(',') if p]
            ok = a['status'] in ('ok', 'not_fragmented', 'insufficient_data', 'failed', 'out_of_limits')
            ok &= bool(params) == (a['status'] in ('ok', 'out_of_limits'))
            ok &= all(np.isfinite(a[p]) and a[p + '_se'] >= 0 for p in params)
            check(ok, f'v{v:g}/{fitname}: status {a["status"]} ({a["note"]}) parameters {params}')
    for rule in ('m2m1_peak', 'largest_level'):
        a = f[f'threshold/{rule}'].attrs
        check(a['status'] in ('ok', 'at_lower_edge', 'at_upper_edge', 'undefined'), f'threshold/{rule}: {a["status"]}, {a["speed_m_s"]:g} m/s')
    # the study's definitions (issue 15): the M2/M1 peak is v_th's rule, the same number
    for name in ('onset', 'second_peak', 'm2m1_peak'):
        a = f[f'threshold_definitions/{name}'].attrs
        check(a['status'] in ('ok', 'at_lower_edge', 'at_upper_edge', 'undefined'), f'threshold_definitions/{name}: {a["status"]}')
    check(f['threshold_definitions/m2m1_peak'].attrs['speed_m_s'] == f['threshold/m2m1_peak'].attrs['speed_m_s'],
          'threshold_definitions/m2m1_peak is threshold/m2m1_peak')
    check(f.attrs['two_part_speed_m_s'] == float(re.search(r'TWO_PART_SPEED := (.*)', design).group(1) or 0),
          f'fit.h5: @two_part_speed_m_s = {f.attrs["two_part_speed_m_s"]:g}, the design\'s TWO_PART_SPEED')
    keys = sorted(crack_of)
    check(list(f['realizations/n_cracks'][()]) == [crack_of[k][0] for k in keys]
          and list(f['realizations/crack_spacing_rad'][()]) == [crack_of[k][1] for k in keys],
          'fit.h5: per-impact crack count and spacing as labelled')
    for i, v in enumerate(speeds):
        sp = [crack_of[k][1] for k in keys if k[0] == v and crack_of[k][1] > 0]
        mean = sum(sp) / len(sp) if sp else 0.0
        check(f['cracks/n_defined'][i] == len(sp) and math.isclose(f['cracks/spacing_mean_rad'][i], mean, rel_tol=1e-14, abs_tol=0),
              f'v{v:g}: crack spacing defined in {len(sp)} realization(s), mean {math.degrees(mean):.4g} deg')

# The macro file: every line a comment, \newcommand{\name}{...} or the \csname form of \fsv.
tex = open(f'{data}/results.tex').read()
glob_re = re.compile(r'^\\newcommand\{\\([A-Za-z]+)\}\{(.*)\}$')
fsv_re = re.compile(r'^\\expandafter\\newcommand\\csname fsv@([A-Za-z]+)@([0-9.]+|near|twopart)\\endcsname\{(.*)\}$')
balanced = lambda s: s.count('{') == s.count('}') and all(s[:k].count('{') >= s[:k].count('}') for k in range(len(s) + 1))
globals_, per, bad = {}, {}, []
for line in tex.splitlines():
    if not line or line.startswith('%') or line.startswith('\\newcommand{\\fsv}[2]'):
        continue
    g, p = glob_re.match(line), fsv_re.match(line)
    if g and balanced(g.group(2)) and g.group(2) and g.group(1) not in globals_:
        globals_[g.group(1)] = g.group(2)
    elif p and balanced(p.group(3)) and p.group(3) and (p.group(1), p.group(2)) not in per:
        per[(p.group(1), p.group(2))] = p.group(3)
    else:
        bad.append(line)
check(not bad, f'results.tex: {len(globals_)} macros and {len(per)} \\fsv values parse, unique, non-empty, balanced (bad: {bad[:3]})')
check('\\newcommand{\\fsv}[2]' in tex, 'results.tex: defines \\fsv{key}{speed}')
want_globals = ['fsScale', 'fsParticles', 'fsImpacts', 'fsNSpeeds', 'fsSpeeds', 'fsRealizations', 'fsBootstrap',
                'fsBootstrapMinRealizations',
                'fsConfidence', 'fsBinsPerDecade', 'fsLargestLevel', 'fsRangeMinParticles', 'fsRangeMaxMass',
                'fsCombinedMinParticles', 'fsSpeedNearVth', 'fsCrackMinBreaks', 'fsCrackSmoothing', 'fsCrackProminence',
                'fsCrackAxisExclusion', 'fsCrackPlateExclusion', 'fsCrackBinWidth',
                'fsOnsetLevel', 'fsQthreeLargeLo', 'fsQthreeLargeHi', 'fsTwoPartSplit', 'fsTwoPartSplitEdge',
                'fsTwoPartMinParticles', 'fsTwoPartMinLarge', 'fsTwoPartSpeed']
for t in ('vth', 'vthAlt', 'vOnset', 'vPeakSecond', 'vPeakMM'):
    want_globals += [t + s for s in ('', 'Rule', 'Status', 'Edge', 'Low', 'High', 'Se', 'BootValid')]
missing = [k for k in want_globals if k not in globals_]
check(not missing, f'results.tex: every documented global macro ({len(want_globals)}; missing {missing})')
check(globals_.get('fsScale') == 'tiny' and globals_.get('fsImpacts') == str(len(frags)),
      f'results.tex: \\fsScale = {globals_.get("fsScale")}, \\fsImpacts = {globals_.get("fsImpacts")}')
number = re.compile(r'^(n/a|-?[0-9]+(\.[0-9]+)?|\\ensuremath\{.*\})$')
check(number.match(globals_.get('vth', '')) is not None, f'results.tex: \\vth = {globals_.get("vth")}')
keys = ['speed', 'realizations', 'notFragmented', 'belowLevel', 'fragments', 'crackDefined']
for q in ('largest', 'second', 'mm', 'nFragments', 'crackSpacing', 'crackCount'):
    keys += [q, q + 'Se', q + 'PM']
for prefix, params in (('pl', ['Tau', 'Amplitude']), ('mle', ['Tau']), ('qthree', ['Sc', 'Ks']),
                       ('comb', ['Tau', 'Mo', 'Ml', 'Kl', 'Amplitude', 'WeibullWeight']), ('qthreeLarge', ['Sc', 'Ks']),
                       ('tp', ['Tau', 'Mo', 'Ml', 'Kl', 'Amplitude', 'WeibullWeight'])):
    keys += [prefix + s for s in ('Status', 'RangeLo', 'RangeHi', 'Points', 'BootValid')] + (['tpSplit'] if prefix == 'tp' else [])
    for p in params:
        keys += [prefix + p + s for s in ('', 'Se', 'PM', 'BootSe', 'BootLo', 'BootHi')]
wheres = [f'{v:g}' for v in want] + ['near', 'twopart']
missing = [(k, w) for w in wheres for k in keys if (k, w) not in per]
check(not missing, f'results.tex: {len(keys)} \\fsv keys for each of {wheres} (missing {missing[:5]})')
extra = sorted({k for k, _ in per} - set(keys))
check(not extra, f'results.tex: no undocumented \\fsv keys ({extra})')
# every XDMF sidecar under DATA_ROOT against the HDF5 files it references (issue 15): the
# fragments' temporal collection takes the impact's snapshots from the impact artifact
import check_xdmf
sidecars = check_xdmf.find_sidecars([data])
bad = {s: check_xdmf.check_sidecar(s)[2] for s in sidecars}
bad = {os.path.relpath(s, data): p for s, p in bad.items() if p}
check(len(sidecars) >= 2 * len(impacts) and not bad,
      f'{len(sidecars)} XDMF sidecars under DATA_ROOT reference existing datasets of the stated dimensions and type '
      f'(failing: {bad})')
with open(os.path.splitext(frags[0])[0] + '.xmf') as x, h5py.File(impacts[0], 'r') as imp:
    text = x.read()
    n_snap = int(imp.attrs['n_snapshots'])
    check(n_snap == 0 or (text.count('<Time Value=') == n_snap and 'CollectionType="Temporal"' in text
                          and '../../impact/' in text and 'acceleration_m_s2' in text and 'particles/fragment' in text),
          f'{os.path.relpath(frags[0], data)}: sidecar animates the impact\'s {n_snap} snapshots (positions, velocities, '
          f'|a| from the impact, fragment id from the fragments)')
ac.done()
PYEOF
if "$PY" "$TMP/checks.py" "$CHECKS" "$DATA" > "$TMP/checks.log" 2>&1; then
  echo "  ok: fragments, fit and macro file ($(grep -c 'ok:' "$TMP/checks.log") checks)"
else
  sed 's/^/  /' "$TMP/checks.log" | grep -v '  ok:'
  echo "  FAIL: fragments, fit and macro file"
  FAILS=$((FAILS + 1))
fi
[ "${VERBOSE:-0}" = 1 ] && cat "$TMP/checks.log"

echo "-- make fit again: nothing to do"
rc=0
mk fit > "$TMP/make2.log" 2>&1 || rc=$?
expect "exits 0 (got $rc) and runs no stage ($(all_cmds "$TMP/make2.log") commands)" [ $rc = 0 -a "$(all_cmds "$TMP/make2.log")" = 0 ]

cp -p "$W/params/analysis.toml" "$TMP/analysis.toml.orig"
echo "-- touch params/analysis.toml (contents unchanged): nothing reruns"
bump "$W/params/analysis.toml"
rc=0
mk fit > "$TMP/make3.log" 2>&1 || rc=$?
expect "exits 0 (got $rc), ran $(all_cmds "$TMP/make3.log") commands" [ $rc = 0 -a "$(all_cmds "$TMP/make3.log")" = 0 ]

# fit_case WHAT SED_EXPR EXPECTED_ANALYSIS_COMMANDS: edit analysis.toml, make fit, compare (nothing upstream).
fit_case() {
  echo "-- $1"
  edit "$W/params/analysis.toml" "$2"
  local rc=0 want_count
  want_count=$(echo "$3" | tr ',' '\n' | grep -c .)
  mk fit > "$TMP/make3.log" 2>&1 || rc=$?
  expect "exits 0 (got $rc), ran '$(analysis_cmds "$TMP/make3.log")' of $(all_cmds "$TMP/make3.log") commands" \
    [ $rc = 0 -a "$(analysis_cmds "$TMP/make3.log")" = "$3" -a "$(all_cmds "$TMP/make3.log")" = "$want_count" ]
}
fit_case "edit analysis.bootstrap.resamples (fit reads it, label does not): fit reruns alone" \
  's/^resamples = 1000/resamples = 900/' fit
fit_case "edit analysis.cracks.theta_bins (label's section): label and fit rerun, nothing upstream" \
  's/^theta_bins = 36 /theta_bins = 30 /' fit,label
fit_case "edit analysis.run_length.times_contact_times (label's section): label and fit rerun, nothing upstream" \
  's/^times_contact_times = \[0.5, 1.0, 2.0, 4.0\]/times_contact_times = [0.5, 1.0, 3.0]/' fit,label

echo "-- a second realization in the design (the tiny scale's [impact] design.realizations 1 -> 2):"
echo "   make impacts runs the new impact only"
impact_r0="$(stat -c '%i %.9Y' "$DATA/impact/v120/r0.h5")"
edit "$W/params/scale/tiny.toml" 's/^design.realizations = 1/design.realizations = 2/'
rc=0
mk impacts > "$TMP/make_design.log" 2>&1 || rc=$?
ran=$(grep -oE 'fragsim-(pack|bond|calibrate|impact|label|fit) --params.*--realization [0-9]+' "$TMP/make_design.log" |
  sed -E 's/^fragsim-([a-z]+) .*--speed ([0-9.]+) --realization ([0-9]+)/\1 v\2 r\3/' | tr '\n' ',' | sed 's/,$//')
expect "exits 0 (got $rc) after one impact, realization 1 (ran: '$ran')" [ $rc = 0 -a "$ran" = "impact v120 r1" ]
expect "the realization-0 impact was not rewritten" [ "$(stat -c '%i %.9Y' "$DATA/impact/v120/r0.h5")" = "$impact_r0" ]
expect "the new impact exists" [ -s "$DATA/impact/v120/r1.h5" ]
edit "$W/params/scale/tiny.toml" 's/^design.realizations = 2/design.realizations = 1/'
rm -f "$DATA/impact/v120/r1.h5" "$DATA/impact/v120/r1.h5.cost"
cp "$TMP/analysis.toml.orig" "$W/params/analysis.toml"  # back to the original values, and
mk fit > /dev/null 2>&1 || true                          # their fit, for the checks below

echo "-- remove results.tex: fit reruns alone"
rm -f "$DATA/results.tex"
rc=0
mk fit > "$TMP/make4.log" 2>&1 || rc=$?
expect "exits 0 (got $rc), ran '$(analysis_cmds "$TMP/make4.log")', results.tex back" \
  [ $rc = 0 -a "$(analysis_cmds "$TMP/make4.log")" = "fit" -a -s "$DATA/results.tex" ]
expect "no temporary files left ($(cd "$DATA" && find . -name '*.tmp.*' | tr '\n' ' '))" \
  [ -z "$(find "$DATA" -name '*.tmp.*')" ]

echo "-- a scan by hand: speeds 10 (no fragmentation), 160, 240 m/s, 2 realizations each"
# The tiny design has one impact, too few fragments for any fit: here label and fit also meet
# several speeds and realizations (bootstrap, v_th, a speed left whole), with the fit's data
# thresholds (and the crack thresholds, so that the tiny sphere's few breaks give some defined
# crack spacings) lowered for the tiny sphere in a params copy.
S=$TMP/scan
mkdir -p "$S"
P=$W/params
sed -e 's/^min_fragments = .*/min_fragments = 5/' -e 's/^max_mass = .*/max_mass = 0.3/' \
  -e 's/^resamples = .*/resamples = 200/' -e 's/^min_realizations = .*/min_realizations = 2/' \
  -e 's/^min_breaks = .*/min_breaks = 20/' -e 's/^peak_prominence = .*/peak_prominence = 2.0/' \
  "$P/analysis.toml" > "$S/analysis.toml"
ins=()
for v in 10 160 240; do
  for r in 0 1; do
    quiet timeout 300 "$STAGES/fragsim-impact" --params "$P/particles.toml" --params "$P/impact.toml" \
      --scale "$P/scale/tiny.toml" --threads 1 --specimen "$DATA/specimen_sphere.h5" \
      --calibration "$DATA/calibration.h5" --speed $v --realization $r -o "$S/impact_v${v}_r$r.h5" &&
      quiet "$STAGES/fragsim-label" --params "$S/analysis.toml" --in "$S/impact_v${v}_r$r.h5" \
        -o "$S/frag_v${v}_r$r.h5" ||
      fail_scan=1
    ins+=(--in "$S/frag_v${v}_r$r.h5")
  done
done
expect "six impacts labelled" [ -z "${fail_scan:-}" ]
# (no --scale: a scale file's sections must have base files beside the --params ones)
FIT=("$STAGES/fragsim-fit" --params "$S/analysis.toml")
expect "fit on the scan" quiet "${FIT[@]}" "${ins[@]}" --macros "$S/results.tex" -o "$S/fit.h5"
# the same inputs in reverse order
rev=()
for ((k = ${#ins[@]} - 1; k >= 1; k -= 2)); do rev+=(--in "${ins[$k]}"); done
expect "fit on the reversed inputs" quiet "${FIT[@]}" "${rev[@]}" --macros "$S/results_rev.tex" -o "$S/fit_rev.h5"
expect "fit --macro-prefix Wk" quiet "${FIT[@]}" "${ins[@]}" --macro-prefix Wk --macros "$S/results_Wk.tex" -o "$S/fit_Wk.h5"
cat > "$TMP/scan.py" << 'PYEOF'
import math, re, sys, h5py, numpy as np
from artifact_checks import check, done
from cracks_ref import check_cracks, check_run_length
a, b = h5py.File(sys.argv[1] + '/fit.h5', 'r'), h5py.File(sys.argv[1] + '/fit_rev.h5', 'r')
diff = []
def walk(name, o):
    if name.startswith('provenance'):
        return
    other = b[name]
    if isinstance(o, h5py.Dataset) and o[()].tobytes() != other[()].tobytes():
        diff.append(name)
    if {k: np.asarray(v).tobytes() for k, v in o.attrs.items()} != {k: np.asarray(v).tobytes() for k, v in other.attrs.items()}:
        diff.append(name + '@')
a.visititems(walk)
check(not diff, f'fit.h5 does not depend on the order of --in (differ: {diff[:5]})')
check(open(sys.argv[1] + '/results.tex').read() == open(sys.argv[1] + '/results_rev.tex').read(), 'nor does results.tex')
check(list(a['regimes/speed_m_s'][()]) == [10.0, 160.0, 240.0] and list(a['regimes/n_realizations'][()]) == [2, 2, 2],
      f'three speeds of two realizations: {list(a["regimes/speed_m_s"][()])}')
nf = a['regimes/n_not_fragmented'][()]
st10 = [a[f'distributions/v10/{n}'].attrs['status'] for n in ('power_law', 'power_law_mle', 'q3_weibull', 'combined')]
check(nf[0] < 2 or st10 == ['not_fragmented'] * 4, f'v10: {nf[0]} of 2 realizations in one piece; fits {st10}')
check(nf[2] == 0 and a['regimes/largest_mean'][2] < a['regimes/largest_mean'][0],
      f'v240: fragmented; largest {a["regimes/largest_mean"][2]:.3f} < {a["regimes/largest_mean"][0]:.3f} at v10')
oks = []
for v in (160, 240):
    for n in ('power_law', 'power_law_mle', 'q3_weibull', 'combined', 'q3_weibull_large', 'two_part'):
        at = a[f'distributions/v{v}/{n}'].attrs
        if at['status'] == 'ok':
            params = at['parameters'].split(',')
            good = at['boot_resamples'] == 200 and all(
                at[p + '_bootstrapped'] == 0 or at[p + '_boot_lo'] <= at[p + '_boot_hi'] for p in params)
            oks.append(f'v{v}/{n}' + ('' if good else ' (bad bootstrap)'))
check(oks and not any('bad' in o for o in oks), f'fits ok with their bootstrap: {oks}')
for rule in ('m2m1_peak', 'largest_level'):
    t = a[f'threshold/{rule}'].attrs
    check(t['status'] in ('ok', 'at_lower_edge', 'at_upper_edge', 'undefined') and t['boot_resamples'] == 200
          and (t['bootstrapped'] == 0 or t['boot_lo_m_s'] <= t['speed_m_s'] <= t['boot_hi_m_s'] or t['boot_valid'] < 200),
          f'v_th ({rule}): {t["status"]} {t["speed_m_s"]:.1f} m/s, bootstrap [{t["boot_lo_m_s"]:.1f}, {t["boot_hi_m_s"]:.1f}] '
          f'from {t["boot_valid"]} of {t["boot_resamples"]}')
# meridional cracks: every impact's /cracks recomputed; fit's mean and standard error per speed
crack = {}
for v in (10, 160, 240):
    for r in (0, 1):
        with h5py.File(f'{sys.argv[1]}/impact_v{v}_r{r}.h5', 'r') as imp, h5py.File(f'{sys.argv[1]}/frag_v{v}_r{r}.h5', 'r') as f:
            crack[(v, f.attrs['realization_seed'])] = check_cracks(check, f'frag_v{v}_r{r}', imp, f)
            check_run_length(check, f'frag_v{v}_r{r}', imp, f)
tex = open(sys.argv[1] + '/results.tex').read()
for i, v in enumerate((10, 160, 240)):
    sp = [crack[k][1] for k in sorted(crack) if k[0] == v and crack[k][1] > 0]
    mo = [crack[k][0] for k in sorted(crack) if k[0] == v and crack[k][1] > 0]
    se = lambda x: float(np.std(x, ddof=1) / math.sqrt(len(x))) if len(x) > 1 else 0.0
    c = a['cracks']
    check(c['n_defined'][i] == len(sp) and math.isclose(c['spacing_mean_rad'][i], np.mean(sp) if sp else 0.0, rel_tol=1e-14)
          and math.isclose(c['spacing_se_rad'][i], se(sp), rel_tol=1e-12, abs_tol=1e-15)
          and math.isclose(c['n_cracks_mean'][i], np.mean(mo) if mo else 0.0, rel_tol=1e-14)
          and math.isclose(c['n_cracks_se'][i], se(mo), rel_tol=1e-12, abs_tol=1e-15),
          f'v{v}: crack spacing over {len(sp)} defined realization(s): {math.degrees(np.mean(sp)) if sp else 0:.4g} '
          f'+- {math.degrees(se(sp)):.2g} deg, {np.mean(mo) if mo else 0:.3g} cracks')
    got = re.search(r'csname fsv@crackSpacing@%d\\endcsname\{(.*)\}$' % v, tex, re.M)
    check(got is not None and (got.group(1) == 'n/a') == (not sp), f'v{v}: \\fsv{{crackSpacing}}{{{v}}} = {got.group(1) if got else None}')
check(any(v[1] > 0 for v in crack.values()), f'some impacts have a defined crack spacing: {sorted(crack.values())}')
# --macro-prefix Wk: the same file with every defined name prefixed
plain, pref = open(sys.argv[1] + '/results.tex').read(), open(sys.argv[1] + '/results_Wk.tex').read()
defined = re.findall(r'\\newcommand\{\\([A-Za-z]+)\}', pref) + re.findall(r'\\csname ([A-Za-z]+)@', pref)
check(defined and all(d.startswith('Wk') for d in defined), f'results_Wk.tex: all {len(defined)} defined names start with Wk')
body = lambda t: [l for l in t.splitlines() if not l.startswith('%')]
strip = [l.replace('\\newcommand{\\Wk', '\\newcommand{\\').replace('csname Wkfsv@', 'csname fsv@') for l in body(pref)]
check(strip == body(plain), 'results_Wk.tex is results.tex with the prefix (and nothing else) added')
line_re = re.compile(r'^(\\newcommand\{\\Wk[A-Za-z]+\}(\[2\])?\{.*\}|\\expandafter\\newcommand\\csname Wkfsv@[A-Za-z]+@([0-9.]+|near|twopart)\\endcsname\{.*\})$')
check(all(line_re.match(l) for l in body(pref)), 'results_Wk.tex: every line a \\newcommand of a Wk name')
done()
PYEOF
if PYTHONPATH="$(dirname "$CHECKS"):$TMP" "$PY" "$TMP/scan.py" "$S" > "$TMP/scan.log" 2>&1; then
  sed 's/^/  /' "$TMP/scan.log"
else
  sed 's/^/  /' "$TMP/scan.log"
  echo "  FAIL: the scan's fit"
  FAILS=$((FAILS + 1))
fi

echo "-- the run-length table (pipeline/report/runlength.py) on the scan"
RL=("$PY" -B "$W/pipeline/report/runlength.py")
scan_frags=()
for v in 10 160 240; do for r in 0 1; do scan_frags+=("$S/frag_v${v}_r$r.h5"); done; done
expect "runlength.py on the six fragments artifacts" quiet "${RL[@]}" --out "$S/runlength.tex" --markdown "$S/runlength.md" \
  "${scan_frags[@]}"
cat > "$TMP/runlength_check.py" << 'PYEOF'
import math, sys, h5py, numpy as np
from artifact_checks import check, done
sys.path.insert(0, sys.argv[2])
import texlib as t
import runlength
S = sys.argv[1]
md = [l for l in open(S + '/runlength.md').read().splitlines() if l.startswith('|')]
tex = open(S + '/runlength.tex').read()
cut = [0.5, 1.0, 2.0, 4.0]
check(len(md) == 2 + 3 * 5 and md[0].split('|')[4:-1] == [f' {t.plain(c)} t_c ' for c in cut] + [' end '],
      f'runlength.md: a header, columns per cut-off and the end, 5 rows per speed ({len(md)} lines)')
check(tex.count('\\begin{table}') == 1 and '\\label{tab:runlength}' in tex and tex.count('\\addlinespace') == 2,
      'runlength.tex: one table float (one Weibull shape), tab:runlength, three speed groups')
bad = []
for i, v in enumerate((10, 160, 240)):
    fs = [h5py.File(f'{S}/frag_v{v}_r{r}.h5', 'r') for r in (0, 1)]
    for row, (name, kind) in enumerate((('time_after_contact_s', 'time'), ('largest', 'fraction'), ('second', 'fraction'),
                                        ('n_fragments', 'count'), ('n_breaks', 'count'))):
        cells = [c.strip() for c in md[2 + 5 * i + row].split('|')[4:-1]]
        for k in range(len(cut) + 1):
            ok = [f for f in fs if f['run_length/defined'][k]]  # (undefined rows: contact time not measured)
            x = np.array([f['run_length/' + name][k] * (1e6 if name.endswith('_s') else 1.0) for f in ok])
            se = float(x.std(ddof=1) / math.sqrt(len(x))) if len(x) > 1 else None
            # (its number format; the mean and se here)
            want = runlength.cell_text(float(x.mean()), se, kind)[1] if len(x) else 'n/a'
            late = k < len(cut) and any(f['run_length/after_end'][k] for f in ok)
            want += ('†' if late else '') + (f' ({len(ok)})' if len(ok) < len(fs) else '')
            if cells[k] != want:
                bad.append((v, name, k, cells[k], want))
check(not bad, f'runlength.md: every cell the mean +- standard error of the two realizations (bad: {bad[:3]})')
done()
PYEOF
if PYTHONPATH="$(dirname "$CHECKS")" "$PY" "$TMP/runlength_check.py" "$S" "$W/pipeline/report" > "$TMP/runlength.log" 2>&1; then
  sed 's/^/  /' "$TMP/runlength.log"
else
  sed 's/^/  /' "$TMP/runlength.log"
  echo "  FAIL: the run-length table"
  FAILS=$((FAILS + 1))
fi
mkdir -p "$S/other_cutoffs"
sed 's/^times_contact_times = \[0.5, 1.0, 2.0, 4.0\]/times_contact_times = [1.0]/' "$S/analysis.toml" > "$S/other_cutoffs/analysis.toml"
expect "label with other [run_length] cut-offs ([1.0])" quiet "$STAGES/fragsim-label" \
  --params "$S/other_cutoffs/analysis.toml" --in "$S/impact_v160_r0.h5" -o "$S/frag_cutoffs.h5"
rc=0
"${RL[@]}" --out "$S/bad_rl.tex" "$S/frag_v160_r1.h5" "$S/frag_cutoffs.h5" > "$TMP/rl_bad.log" 2>&1 || rc=$?
expect "runlength.py refuses fragments labelled with other cut-offs (exit $rc: $(grep -m1 error "$TMP/rl_bad.log" | cut -c1-120))" \
  bash -c "[ $rc != 0 ] && [ ! -e '$S/bad_rl.tex' ] && grep -q 'same parameters' '$TMP/rl_bad.log'"

# LaTeX takes both macro files side by side (no clash), and their values print.
if command -v pdflatex > /dev/null; then
  cat > "$S/both.tex" << 'TEXEOF'
\documentclass{article}
\input{results.tex}
\input{results_Wk.tex}
\begin{document}
\fsScale{} \Wkfsv{crackSpacingPM}{160} \fsv{crackSpacingPM}{160} \vth{} \Wkvth{} \Wkfsv{largestPM}{near}
\end{document}
TEXEOF
  rc=0
  (cd "$S" && timeout 120 pdflatex -interaction=nonstopmode -halt-on-error both.tex) > "$TMP/latex.log" 2>&1 || rc=$?
  # (a name defined by both files would stop it: "Command ... already defined")
  expect "pdflatex loads results.tex and results_Wk.tex together (exit $rc, $(grep -m1 '^!' "$TMP/latex.log" || echo 'no error'))" \
    [ $rc = 0 ]
else
  echo "  (no pdflatex: the two macro files are not loaded by LaTeX here)"
fi

echo "-- refusals: wrong artifacts, bad parameters"
# refused DESC OUT CMD...: CMD exits 1, leaves no OUT, and its message names what is wrong ($PATTERN)
refused() {
  local desc=$1 out=$2 pattern=$3 rc=0
  shift 3
  local ok=0
  "$@" > "$TMP/refused.log" 2>&1 || rc=$?
  [ $rc = 1 ] && [ ! -e "$out" ] && grep -q -- "$pattern" "$TMP/refused.log" && ok=1
  expect "$desc: exit $rc, no output, message: $(grep -m1 error "$TMP/refused.log" | cut -c1-160)" [ $ok = 1 ]
}
refused "label given a fragments artifact" "$S/bad.h5" "fragsim.fragments" \
  "$STAGES/fragsim-label" --params "$S/analysis.toml" --in "$S/frag_v160_r0.h5" -o "$S/bad.h5"
refused "fit given an impact artifact" "$S/bad.h5" "fragsim.impact" \
  "${FIT[@]}" --in "$S/impact_v160_r0.h5" -o "$S/bad.h5"
mkdir -p "$S/bad_bins" "$S/bad_start" "$S/bad_rule"  # (a file's section is its name)
sed 's/^per_decade = .*/per_decade = 0/' "$S/analysis.toml" > "$S/bad_bins/analysis.toml"
refused "fit with bins.per_decade = 0" "$S/bad.h5" "per_decade" \
  "$STAGES/fragsim-fit" --params "$S/bad_bins/analysis.toml" --in "$S/frag_v160_r0.h5" -o "$S/bad.h5"
sed 's/^m_o_start = .*/m_o_start = 100.0/' "$S/analysis.toml" > "$S/bad_start/analysis.toml"
refused "fit with m_o_start outside m_o_limits" "$S/bad.h5" "m_o_limits" \
  "$STAGES/fragsim-fit" --params "$S/bad_start/analysis.toml" --in "$S/frag_v160_r0.h5" -o "$S/bad.h5"
sed 's/^vth_rule = .*/vth_rule = "median"/' "$S/analysis.toml" > "$S/bad_rule/analysis.toml"
refused "fit with an unknown vth_rule" "$S/bad.h5" "vth_rule" \
  "$STAGES/fragsim-fit" --params "$S/bad_rule/analysis.toml" --in "$S/frag_v160_r0.h5" -o "$S/bad.h5"
# the study's definitions (issue 15): range-checked, the file and key named; a two-part speed not in the scan
for bad in 's/^onset_level = .*/onset_level = 1.0/:regimes.onset_level' 's/^split_mass = .*/split_mass = 0.0/:two_part.split_mass' \
           's/^large_size_range = .*/large_size_range = [0.5, 0.3]/:q3.large_size_range'; do
  mkdir -p "$S/bad_${bad##*:}"
  sed "${bad%%:*}" "$S/analysis.toml" > "$S/bad_${bad##*:}/analysis.toml"
  refused "fit with ${bad##*:} out of range" "$S/bad.h5" "bad_${bad##*:}/analysis.toml.*${bad##*:}" \
    "$STAGES/fragsim-fit" --params "$S/bad_${bad##*:}/analysis.toml" --in "$S/frag_v160_r0.h5" -o "$S/bad.h5"
done
refused "fit with --two-part-speed 170, not a speed of the scan" "$S/bad.h5" "two-part-speed 170" \
  "${FIT[@]}" --in "$S/frag_v160_r0.h5" --two-part-speed 170 -o "$S/bad.h5"
for prefix in k3 a_b "W k"; do
  refused "fit with --macro-prefix '$prefix'" "$S/bad.tex" "macro-prefix" \
    "${FIT[@]}" --in "$S/frag_v160_r0.h5" --macro-prefix "$prefix" --macros "$S/bad.tex" -o "$S/bad.h5"
  expect "  ... and no fit artifact either" [ ! -e "$S/bad.h5" ]
done
mkdir -p "$S/bad_smoothing" "$S/other_cracks"
sed 's/^peak_smoothing_deg = .*/peak_smoothing_deg = 0.0/' "$S/analysis.toml" > "$S/bad_smoothing/analysis.toml"
refused "label with cracks.peak_smoothing_deg = 0" "$S/bad.h5" "peak_smoothing_deg" \
  "$STAGES/fragsim-label" --params "$S/bad_smoothing/analysis.toml" --in "$S/impact_v160_r0.h5" -o "$S/bad.h5"
mkdir -p "$S/bad_cutoffs"
sed 's/^times_contact_times = \[0.5, 1.0, 2.0, 4.0\]/times_contact_times = [2.0, 1.0]/' "$S/analysis.toml" > "$S/bad_cutoffs/analysis.toml"
refused "label with run_length.times_contact_times = [2.0, 1.0]" "$S/bad.h5" "run_length.times_contact_times" \
  "$STAGES/fragsim-label" --params "$S/bad_cutoffs/analysis.toml" --in "$S/impact_v160_r0.h5" -o "$S/bad.h5"
sed 's/^theta_bins = .*/theta_bins = 18/' "$S/analysis.toml" > "$S/other_cracks/analysis.toml"
expect "label with other [cracks] (theta_bins = 18)" quiet "$STAGES/fragsim-label" --params "$S/other_cracks/analysis.toml" \
  --in "$S/impact_v160_r0.h5" -o "$S/frag_other.h5"
refused "fit given fragments labelled with other [cracks]" "$S/bad.h5" "other \[cracks\]" \
  "${FIT[@]}" --in "$S/frag_v160_r0.h5" --in "$S/frag_other.h5" -o "$S/bad.h5"


echo "-- make figures paper: every figure of SPEC §5 and the report, from the same DATA_ROOT"
rc=0
mk figures paper > "$TMP/make5.log" 2>&1 || rc=$?
expect "make figures paper exits 0 (got $rc)" [ $rc = 0 ]
[ $rc = 0 ] || tail -30 "$TMP/make5.log" | sed 's/^/     /'
missing=""
for fig in fig02_stress_strain fig03_wave_energy fig04_early_damage fig05_meridional_cracks fig06_cone \
           fig07_secondary_cracks fig08_crack_patterns fig09_regimes fig10_mass_size fig11_disorder; do
  [ "$(head -c 5 "$DATA/figures/$fig.pdf" 2> /dev/null)" = "%PDF-" ] || missing="$missing $fig.pdf"
  head -c 8 "$DATA/figures/$fig.png" 2> /dev/null | od -An -tx1 | grep -q "89 50 4e 47" || missing="$missing $fig.png"
done
expect "figures 2-11, each a PDF and a PNG (missing:${missing:- none})" [ -z "$missing" ]
expect "the provenance chain was verified before the report" grep -q "^verify: ok" "$TMP/make5.log"
expect "the report is a PDF" [ "$(head -c 5 "$DATA/report/fragsim_report.pdf" 2> /dev/null)" = "%PDF-" ]
expect "no undefined reference or citation in the report's log" \
  bash -c "! grep -qiE 'undefined (reference|citation)|There were undefined' '$DATA/report/fragsim_report.log'"
rc=0
mk figures paper > "$TMP/make6.log" 2>&1 || rc=$?
ran=$(grep -cE 'pipeline/(figures|report)/|latexmk|fragsim-(verify|pack|bond|calibrate|impact|label|fit) ' "$TMP/make6.log" || true)
expect "make figures paper again exits 0 (got $rc) and runs nothing ($ran commands)" [ $rc = 0 -a "$ran" = 0 ]

finish
