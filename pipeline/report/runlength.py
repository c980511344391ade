"""The run-length table: fragment statistics against the cut-off time, from the
fragments artifacts' /run_length groups (docs/artifacts.md, fragsim.fragments):

  runlength.py --out runlength.tex [--markdown runlength.md] FRAGMENTS...

The impact stops once no beam broke for its quiet time (impact.scene.quiet_time_s, or at
max_time_s); /run_length holds the fragments counting only the beams broken by t_fc + f t_c (f of
analysis.run_length.times_contact_times: multiples of the impact's contact time t_c after first
contact t_fc) and by the end of the run. Per Weibull shape of the thresholds (the impacts'
cli.weibull_shape, in the order the artifacts are given: the main scan first) one table float
(label tab:runlength for the first shape, tab:runlength:k<k> for the others): per speed, rows for
the cut-off time after first contact (µs), m_1, m_2 (largest and second-largest fragment mass
fraction), the fragment count and the broken beams; one column per cut-off and one for the end;
each cell the mean over the realizations, \\pm the standard error sd/sqrt(R) (none with one). A
dagger marks a cut-off at or after the end of at least one realization's run (its end values
used: the run had stopped); a cell with fewer realizations than the speed (the contact time not
measured) shows their number in parentheses. The same tables in Markdown go to --markdown (for
docs/results.md) and to stdout. The file is \\input where the table goes (paper/report.tex,
subsection "Run length"), not in the preamble.
"""
import math
import os

import numpy as np

import texlib as t

US = 1e6
ROWS = [  # (dataset, LaTeX label, Markdown label, scale, kind)
    ("time_after_contact_s", "$t - t_\\mathrm{fc}$ (\\textmu s)", "t − t_fc (µs)", US, "time"),
    ("largest", "$m_1$", "m_1", 1.0, "fraction"),
    ("second", "$m_2$", "m_2", 1.0, "fraction"),
    ("n_fragments", "fragments", "fragments", 1.0, "count"),
    ("n_breaks", "broken beams", "broken beams", 1.0, "count"),
]
DATASETS = ["cutoff_contact_times", "defined", "after_end"] + [r[0] for r in ROWS]


def mean_se(values):
    a = np.asarray(values, dtype=float)
    if a.size == 0:
        return None, None
    se = float(a.std(ddof=1) / math.sqrt(a.size)) if a.size >= 2 else None
    return float(a.mean()), se


def md_num(value, se=None):
    """`value` (\\pm se) as t.num / t.pm format them, in plain text for Markdown."""
    return t.numfmt.text_pm(value, se)


def cell_text(mean, se, kind):
    """(LaTeX, Markdown) of a cell: mean \\pm se; without se a count as an integer, a time to 3
    significant digits, a fraction to 4."""
    if mean is None:
        return t.NA, t.NA
    if se is not None and se > 0:
        return t.pm(mean, se), md_num(mean, se)
    if kind == "count" and float(mean).is_integer():
        return str(int(mean)), str(int(mean))
    if kind == "time" and 0 < mean < 1e5:
        return t.sig3(mean), t.sig3(mean)
    return t.num(mean), md_num(mean)


def read(path, root):
    a = t.Artifact(path, "fragsim.fragments")
    if "run_length" not in a.file:
        t.fail(f"{path}: no /run_length group (labelled by an older label stage: label it again)")
    r = {name: a.dataset(f"run_length/{name}") for name in DATASETS}
    rows = len(r["defined"])
    if rows < 1 or any(len(v) != rows for v in r.values()) or not r["defined"][-1]:
        t.fail(f"{path}: /run_length datasets of different lengths, or no defined end row")
    f = {
        "path": path,
        "speed": float(a.attr("/", "speed_m_s")),
        "cutoffs": [float(x) for x in a.param("analysis.run_length.times_contact_times")],
        "rl": r,
    }
    if len(f["cutoffs"]) != rows - 1:
        t.fail(f"{path}: /run_length has {rows} rows for {len(f['cutoffs'])} cut-offs and the end")
    impacts = [p for p in a.input_paths(root) if os.path.exists(p)]
    if len(impacts) != 1:
        t.fail(f"{path}: expected its one impact artifact as input, found {len(impacts)} of {len(a.inputs)}")
    imp = t.Artifact(impacts[0], "fragsim.impact")
    f["shape"] = imp.params().get("cli.weibull_shape")
    f["quiet"] = float(imp.param("impact.scene.quiet_time_s"))
    f["max"] = float(imp.param("impact.scene.max_time_s"))
    f["end_reason"] = t.text(imp.attr("/", "end_reason"))
    imp.file.close()
    a.file.close()
    return f


def values_text(values, fmt):
    v = sorted(set(values))
    return fmt(v[0]) if len(v) == 1 else fmt(v[0]) + "--" + fmt(v[-1])


def cells(group, k):
    """Per row of ROWS the (mean, se, n, any after_end) of cut-off row k over the realizations."""
    out = []
    ok = [f for f in group if f["rl"]["defined"][k]]
    late = any(f["rl"]["after_end"][k] for f in ok)
    for name, _, _, scale, _ in ROWS:
        m, se = mean_se([f["rl"][name][k] * scale for f in ok])
        out.append((m, se, len(ok), late))
    return out


def main():
    def add(p):
        p.add_argument("--markdown", help="also write the tables in Markdown to this file")
        p.add_argument("fragments", nargs="+", help="fragments artifacts (every impact of the scans)")

    args = t.parse_args(__doc__, add)
    every = [read(p, args.root) for p in args.fragments]
    cutoffs = every[0]["cutoffs"]
    for f in every:
        if f["cutoffs"] != cutoffs:
            t.fail(f"{f['path']}: labelled with [run_length] times_contact_times {f['cutoffs']}, "
                   f"{every[0]['path']} with {cutoffs}: label them with the same parameters")
    shapes = []
    for f in every:
        if f["shape"] not in shapes:
            shapes.append(f["shape"])

    m = t.Macros("fragsim run-length tables (pipeline/report/runlength.py; do not edit). docs/report.md.")
    md = []
    heads_tex = [f"${t.plain(c)}\\,t_c$" for c in cutoffs] + ["end"]
    heads_md = [f"{t.plain(c)} t_c" for c in cutoffs] + ["end"]
    for i, k in enumerate(shapes):
        scan = [f for f in every if f["shape"] == k]
        speeds = sorted({f["speed"] for f in scan})
        k_tex = t.plain(float(k)) if k is not None else t.NA
        label = "tab:runlength" if i == 0 else f"tab:runlength:k{k_tex}"
        quiet = values_text([f["quiet"] * US for f in scan], t.sig3)
        limit = values_text([f["max"] * US for f in scan], t.sig3)
        n_quiet = sum(f["end_reason"] == "quiet" for f in scan)
        m.raw("\\begin{table}[tbp]\\centering\\small")
        m.raw(f"\\caption{{Run length, Weibull shape $k = {k_tex}$: fragment statistics counting only the beams "
              f"broken by the cut-off $t = t_\\mathrm{{fc}} + f\\,t_c$ (first contact $t_\\mathrm{{fc}}$, the impact's "
              f"contact time $t_c$), and by the end of the run, which stops once no beam broke for "
              f"{quiet}\\,\\textmu s (so ended {n_quiet} of the {len(scan)} runs) or at {limit}\\,\\textmu s. Mean $\\pm$ "
              f"standard error over the $R$ realizations (none with one); $m_1$, $m_2$: largest and second-largest "
              f"fragment mass fraction. $^\\dagger$: after the end of at least one run (which had stopped: its end "
              f"values); (n): only n realizations with a measured contact time.}}\\label{{{label}}}")
        # (in a box, shrunk to the text width when wider: many cut-offs, wide uncertainties)
        m.raw("\\sbox0{\\begin{tabular}{rrl" + "r" * len(heads_tex) + "}\\toprule")
        m.raw("$v_i$ (m/s) & $R$ & & " + " & ".join(heads_tex) + " \\\\ \\midrule")
        md.append(f"Run length, Weibull shape k = {t.plain(float(k)) if k is not None else 'n/a'} (quiet time "
                  f"{quiet.replace('--', '–')} µs, which ended {n_quiet} of the {len(scan)} runs, the others at "
                  f"{limit.replace('--', '–')} µs; mean ± standard error "
                  f"over R realizations; † after the end of at least one run):")
        md.append("")
        md.append("| v_i (m/s) | R | | " + " | ".join(heads_md) + " |")
        md.append("|---|---|---|" + "---|" * len(heads_md))
        for j, v in enumerate(speeds):
            group = [f for f in scan if f["speed"] == v]
            table = [cells(group, c) for c in range(len(heads_tex))]  # [column][row]
            for r, (_, tex_label, md_label, _, kind) in enumerate(ROWS):
                tex_cells, md_cells = [], []
                for c in range(len(heads_tex)):
                    mean, se, n, late = table[c][r]
                    mark = "^\\dagger" if late and c < len(cutoffs) else ""
                    few = f"\\,({n})" if n < len(group) else ""
                    tex, text = cell_text(mean, se, kind)
                    tex_cells.append(f"{tex}{f'$' + mark + '$' if mark else ''}{few}")
                    md_cells.append(text + ("†" if mark else "") + (f" ({n})" if few else ""))
                first = r == 0
                m.raw((f"{t.plain(v)} & {len(group)}" if first else " & ") + f" & {tex_label} & "
                      + " & ".join(tex_cells) + " \\\\")
                md.append(f"| {t.plain(v) if first else ''} | {len(group) if first else ''} | {md_label} | "
                          + " | ".join(md_cells) + " |")
            if j != len(speeds) - 1:
                m.raw("\\addlinespace")
        m.raw("\\bottomrule\\end{tabular}}%")
        m.raw("\\ifdim\\wd0>\\linewidth\\resizebox{\\linewidth}{!}{\\usebox0}\\else\\usebox0\\fi")
        m.raw("\\end{table}")
        md.append("")
    m.write(args.out)
    text = "\n".join(md)
    if args.markdown:
        t.write_text(args.markdown, text + "\n")
    print(text)


if __name__ == "__main__":
    main()
