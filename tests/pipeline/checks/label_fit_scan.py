# Called by test_label_fit.sh: SCAN_DIR. The scan of label/fit artifacts against the
# reference of cracks_ref.py.
import math, re, sys, h5py, numpy as np
from artifact_lib import check, done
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
