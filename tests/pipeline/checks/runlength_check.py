# Called by test_label_fit.sh: RUN_DIR REPORT_DIR (pipeline/report). Checks the run-length
# report helper against the cracks reference (cracks_ref.py).
import math, sys, h5py, numpy as np
from artifact_lib import check, done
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
