# Called by test_label_fit.sh: ARTIFACT_CHECKS_PY DATA_ROOT. The checks of the fragments
# and fit artifacts and the macro file of a tiny `make fit`.
import glob, math, os, re, sys
import h5py, numpy as np
sys.path.insert(0, os.path.dirname(sys.argv[1]))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import artifact_lib as ac
from artifact_lib import check
from cracks_ref import check_cracks, check_run_length, components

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
    # the study's definitions: the M2/M1 peak is v_th's rule, the same number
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
# every XDMF sidecar under DATA_ROOT against the HDF5 files it references: the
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
