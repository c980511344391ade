"""The fit stage's macro files, for the report: which to read and which Weibull shape each is.

  fits.py --out fits.tex --fit FIT --results RESULTS [--fit FIT2 --results RESULTS2]

The fit stage writes one macro file per scan (docs/artifacts.md "results.tex"); the first scan's
macros have no prefix (\\fsv, \\vth, \\fsScale, ...), the second's the prefix `alt` (\\altfsv,
\\altvth, ...). This file \\input's them (by absolute path: one report.tex serves every scale)
and adds, per scan, the Weibull shape of (P6) found in its fit's chain (texlib.weibull_shape):
\\fsShapeK, \\fsAltShapeK (n/a without a second scan), \\fsNScans, and the switch \\iffsAltScan
(true when there is a second scan). Each macro file is checked against its fit artifact (its
\\fsParticles and \\fsImpacts equal the fit's @n_particles and @n_impacts) and to define its
prefix's \\fsv, so a stale or swapped file fails here, not in the PDF.
"""
import os
import re

import texlib as t

PREFIXES = ["", "alt"]


def main():
    def add(p):
        p.add_argument("--fit", action="append", required=True, help="fit artifact of a scan (repeatable)")
        p.add_argument("--results", action="append", required=True, help="its macro file (same order)")

    args = t.parse_args(__doc__, add)
    if len(args.fit) != len(args.results):
        t.fail(f"{len(args.fit)} --fit but {len(args.results)} --results: one macro file per fit")
    if len(args.fit) > len(PREFIXES):
        t.fail(f"{len(args.fit)} scans: the report knows the prefixes {PREFIXES} only")
    m = t.Macros("fragsim: the fit stage's macro files and their scans (pipeline/report/fits.py; do not edit).")
    shapes = []
    for prefix, fit_path, tex_path in zip(PREFIXES, args.fit, args.results):
        fit = t.Artifact(fit_path, "fragsim.fit")
        path = os.path.abspath(tex_path)
        if re.search(r"[\s%#$&{}\\~^]", path):
            t.fail(f"{path}: a path LaTeX cannot \\input (spaces or special characters)")
        try:
            tex = open(path, encoding="utf-8").read()
        except OSError as e:
            t.fail(f"{path}: cannot read ({e})")
        fsv = f"\\newcommand{{\\{prefix}fsv}}[2]"
        if fsv not in tex:
            t.fail(f"{path}: does not define \\{prefix}fsv (expected the prefix '{prefix}' for scan {len(shapes) + 1})")
        for macro, attr in (("fsParticles", "n_particles"), ("fsImpacts", "n_impacts")):
            mm = re.search(r"^\\newcommand\{\\" + prefix + macro + r"\}\{([0-9]+)\}$", tex, re.M)
            want = int(fit.attr("/", attr))
            if not mm or int(mm.group(1)) != want:
                t.fail(f"{path}: \\{prefix}{macro} is {mm.group(1) if mm else 'missing'}, but {fit_path} has "
                       f"@{attr} = {want}: the macro file is not this fit's (rerun the fit)")
        k = t.weibull_shape(fit, args.root)
        shapes.append(k)
        m.raw(f"\\input{{{path}}}% scan {len(shapes)}: {fit_path}, Weibull shape k = {t.plain(k)}")
    m.define("fsNScans", str(len(shapes)))
    m.define("fsShapeK", t.plain(shapes[0]))
    m.define("fsAltShapeK", t.plain(shapes[1]) if len(shapes) > 1 else t.NA)
    m.raw("\\newif\\iffsAltScan")
    if len(shapes) > 1:
        m.raw("\\fsAltScantrue")
    m.write(args.out)


if __name__ == "__main__":
    main()
