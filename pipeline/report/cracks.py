"""Cracks over time and the first diffuse damage, over the realizations of each speed,
from the fragments artifacts' /cracks and /first_damage groups (docs/artifacts.md,
fragsim.fragments):

  cracks.py --out cracks.tex [--markdown cracks.md] --fit FIT.h5 --shown IMPACT.h5 FRAGMENTS...

Per impact (the label stage): the crack onset, the first of the recorded times (multiples of the
contact time t_c after first contact, analysis.cracks.times_contact_times, and the end of the run)
at which at least analysis.cracks.onset_min_cracks cracks stand out of the null band by the
[cracks] peak rule; the spacing 2 pi / n at the onset and at the end; the first diffuse damage,
the centroid of the first breaks (analysis.first_damage: the first break_fraction of the final
broken count, at least min_breaks): its height above the plate and offset from the load axis in
units of the specimen's diameter D, and the time after first contact by which they broke.

Per speed: the mean over the realizations where the value is defined, and a bootstrap interval
over those realizations (the independent unit): `resamples` resamples with replacement, the
(1 -+ confidence)/2 percentiles of the resampled means, with the fit artifact's
analysis.bootstrap settings (resamples, seed, confidence, min_realizations: fewer defined
realizations, no interval, "n/a"). Give the fragments of one Weibull shape (the main scan).

Macros: \\fsCrk{key}{speed} (speed as in the file names, 120 or 92.5, or `shown`: the speed of
--shown, the impact of the figures), keys in docs/report.md; the settings \\fsCrkOnsetMinCracks,
\\fsCrkTimes, \\fsFdFractionPercent, \\fsFdMinBreaks, \\fsCrkBootstrap, \\fsCrkConfidencePercent;
and \\fsCrackTimeTable, the per-speed table (label tab:cracktime). The table in Markdown goes to
--markdown (for docs/results.md) and to stdout.
"""
import math
import os

import numpy as np

import texlib as t

US = 1e6
DEG = 180.0 / math.pi

# (key, what, from the record): the per-impact quantities, None where undefined
QUANTITIES = [
    ("onsetUs", "crack onset after first contact (µs)", lambda r: r["onset_us"]),
    ("onsetTc", "crack onset after first contact (t_c)", lambda r: r["onset_tc"]),
    ("onsetCracks", "cracks at the onset", lambda r: r["onset_cracks"]),
    ("spacingOnset", "spacing at the onset (deg)", lambda r: r["spacing_onset"]),
    ("spacingEnd", "spacing at the end (deg)", lambda r: r["spacing_end"]),
    ("fdHeight", "first damage: height above the plate (D)", lambda r: r["fd_height"]),
    ("fdOffset", "first damage: offset from the load axis (D)", lambda r: r["fd_offset"]),
    ("fdSpread", "first damage: rms distance from the axis (D)", lambda r: r["fd_spread"]),
    ("fdUs", "first damage: time after first contact (µs)", lambda r: r["fd_us"]),
]


def speed_key(v):
    return t.plain(float(v)).replace("\\ensuremath{", "").replace("}", "")


def read(path):
    a = t.Artifact(path, "fragsim.fragments")
    for group in ("cracks", "first_damage"):
        if group not in a.file:
            t.fail(f"{path}: no /{group} group (labelled by an older label stage: label it again)")
    c, d = "cracks", "first_damage"
    onset_ok = a.attr(c, "onset_status") == "ok"
    onset_s = a.attr(c, "onset_time_after_contact_s")
    onset_tc = a.attr(c, "onset_contact_times")
    spacing_onset = a.attr(c, "onset_spacing_rad")
    spacing_end = a.attr(c, "spacing_rad")
    fd_ok = a.attr(d, "status") == "ok"
    fd_s = a.attr(d, "time_after_contact_s")
    r = {
        "path": path,
        "speed": float(a.attr("/", "speed_m_s")),
        "seed": int(a.attr("/", "realization_seed")),
        "onset_us": onset_s * US if onset_ok and onset_s >= 0 else None,
        "onset_tc": onset_tc if onset_ok and onset_tc >= 0 else None,
        "onset_cracks": float(a.attr(c, "onset_n_cracks")) if onset_ok else None,
        "spacing_onset": spacing_onset * DEG if onset_ok and spacing_onset > 0 else None,
        "spacing_end": spacing_end * DEG if spacing_end > 0 else None,
        "fd_height": a.attr(d, "height_diameters") if fd_ok else None,
        "fd_offset": a.attr(d, "radial_offset_diameters") if fd_ok else None,
        "fd_spread": a.attr(d, "radial_spread_diameters") if fd_ok else None,
        "fd_us": fd_s * US if fd_ok and fd_s >= 0 else None,
        "times": [float(x) for x in a.param("analysis.cracks.times_contact_times")],
        "onset_min_cracks": int(a.param("analysis.cracks.onset_min_cracks")),
        "fd_fraction": float(a.param("analysis.first_damage.break_fraction")),
        "fd_min_breaks": int(a.param("analysis.first_damage.min_breaks")),
    }
    a.file.close()
    return r


def bootstrap(values, settings, rng):
    """(mean, lo, hi) over the defined values; lo, hi None with fewer than min_realizations."""
    v = np.asarray([x for x in values if x is not None], dtype=float)
    if v.size == 0:
        return None, None, None
    mean = float(v.mean())
    if v.size < settings["min_realizations"]:
        return mean, None, None
    picks = rng.integers(0, v.size, size=(settings["resamples"], v.size))
    means = v[picks].mean(axis=1)
    c = settings["confidence"]
    lo, hi = np.quantile(means, [(1 - c) / 2, (1 + c) / 2])
    return mean, float(lo), float(hi)


def interval_tex(mean, lo, hi):
    """`mean [lo, hi]`, all to the precision of the half-width (4 significant digits without one)."""
    if mean is None:
        return t.NA
    if lo is None:
        return t.num(mean)
    half = 0.5 * (hi - lo)
    se = half if half > 0 else None
    return f"{t.num(mean, se)}\\,[{t.num(lo, se)}, {t.num(hi, se)}]"


def md_num(x, se):
    """`x` as t.num formats it, in plain text."""
    return t.numfmt.text_value(x, x, se)


def interval_md(mean, lo, hi):
    if mean is None:
        return t.NA
    if lo is None:
        return md_num(mean, None)
    se = 0.5 * (hi - lo) if hi > lo else None
    return f"{md_num(mean, se)} [{md_num(lo, se)}, {md_num(hi, se)}]"


def main():
    def add(p):
        p.add_argument("--markdown", help="also write the table in Markdown to this file")
        p.add_argument("--fit", required=True, help="the scan's fit artifact (its analysis.bootstrap settings)")
        p.add_argument("--shown", required=True, help="the impact of the figures (its speed is `shown`)")
        p.add_argument("fragments", nargs="+", help="the fragments artifacts of one Weibull shape")

    args = t.parse_args(__doc__, add)
    fit = t.Artifact(args.fit, "fragsim.fit")
    settings = {k: fit.param(f"analysis.bootstrap.{k}") for k in ("resamples", "seed", "confidence", "min_realizations")}
    fit.file.close()
    shown = t.Artifact(args.shown, "fragsim.impact")
    shown_speed = float(shown.attr("/", "speed_m_s"))
    shown.file.close()
    records = [read(p) for p in args.fragments]
    for key in ("times", "onset_min_cracks", "fd_fraction", "fd_min_breaks"):
        if len({str(r[key]) for r in records}) != 1:
            t.fail(f"the fragments were labelled with different analysis settings ({key}): label them again")
    first = records[0]
    speeds = sorted({r["speed"] for r in records})
    if shown_speed not in speeds:
        t.fail(f"{args.shown}: its speed {shown_speed} m/s is not among the fragments' {speeds}")
    rng = np.random.default_rng(int(settings["seed"]))

    m = t.Macros("fragsim cracks over time and first damage (pipeline/report/cracks.py; do not edit). "
                 "Names: docs/report.md.")
    m.raw("\\newcommand{\\fsCrk}[2]{\\ifcsname fsCrk@#1@#2\\endcsname\\csname fsCrk@#1@#2\\endcsname"
          "\\else\\textbf{??#1@#2}\\fi}")

    def per_speed(key, where, value):
        m.raw(f"\\expandafter\\def\\csname fsCrk@{key}@{where}\\endcsname{{{value}}}")

    m.define("fsCrkOnsetMinCracks", str(first["onset_min_cracks"]))
    m.define("fsCrkTimes", ", ".join(t.plain(x) for x in first["times"]))
    m.define("fsFdFractionPercent", t.plain(100.0 * first["fd_fraction"]))
    m.define("fsFdMinBreaks", str(first["fd_min_breaks"]))
    m.define("fsCrkBootstrap", str(int(settings["resamples"])))
    m.define("fsCrkConfidencePercent", t.plain(100.0 * float(settings["confidence"])))
    m.define("fsCrkMinRealizations", str(int(settings["min_realizations"])))

    rows_tex, rows_md = [], []
    for v in speeds:
        group = sorted((r for r in records if r["speed"] == v), key=lambda r: r["seed"])
        wheres = [speed_key(v)] + (["shown"] if v == shown_speed else [])
        cells = {}
        for key, _, get in QUANTITIES:
            values = [get(r) for r in group]
            mean, lo, hi = bootstrap(values, settings, rng)
            n = sum(x is not None for x in values)
            cells[key] = (mean, lo, hi, n)
            for w in wheres:
                per_speed(key, w, interval_tex(mean, lo, hi))
                per_speed(key + "Mean", w, t.num(mean, 0.5 * (hi - lo) if lo is not None and hi > lo else None))
                per_speed(key + "Lo", w, t.num(lo) if lo is not None else t.NA)
                per_speed(key + "Hi", w, t.num(hi) if hi is not None else t.NA)
                per_speed(key + "N", w, str(n))
        for w in wheres:
            per_speed("realizations", w, str(len(group)))
            per_speed("speed", w, t.plain(v))

        def tex(key, with_n=False):
            mean, lo, hi, n = cells[key]
            s = interval_tex(mean, lo, hi)
            return f"{s} ({n})" if with_n and n < len(group) else s

        def md(key, with_n=False):
            mean, lo, hi, n = cells[key]
            s = interval_md(mean, lo, hi)
            return f"{s} ({n})" if with_n and n < len(group) else s

        rows_tex.append(f"{t.plain(v)} & {len(group)} & {tex('onsetUs', True)} & {tex('onsetTc', True)} & "
                        f"{tex('spacingOnset', True)} & {tex('spacingEnd', True)} & {tex('fdHeight', True)} & "
                        f"{tex('fdOffset', True)} & {tex('fdUs', True)} \\\\")
        rows_md.append(f"| {t.plain(v)} | {len(group)} | {md('onsetUs', True)} | {md('onsetTc', True)} | "
                       f"{md('spacingOnset', True)} | {md('spacingEnd', True)} | {md('fdHeight', True)} | "
                       f"{md('fdOffset', True)} | {md('fdUs', True)} |")

    conf = t.plain(100.0 * float(settings["confidence"]))
    m.raw("\\newcommand{\\fsCrackTimeTable}{%")
    m.raw("\\begin{table}[tbp]\\centering\\scriptsize")
    m.raw("\\caption{Cracks over time and the first diffuse damage, per speed: the mean over the "
          f"realizations where the value is defined (their number in parentheses when not all), [the {conf}\\,\\% "
          f"bootstrap interval of the mean over them, {int(settings['resamples'])} resamples; none with fewer than "
          f"{int(settings['min_realizations'])}]. Onset: the first recorded time after first contact "
          f"(multiples {', '.join(t.plain(x) for x in first['times'])} of $t_c$, and the end) with at least "
          f"{first['onset_min_cracks']} significant cracks; spacing $360^\\circ/n$ there and at the end of the run. "
          f"First damage: centroid of the first {t.plain(100.0 * first['fd_fraction'])}\\,\\% of the final broken "
          f"beams (at least {first['fd_min_breaks']}): height above the plate and offset from the load axis in units "
          "of $D$, and the time after first contact by which they broke.}\\label{tab:cracktime}")
    m.raw("\\begin{tabular}{rrlllllll}\\toprule")
    m.raw("$v_i$ (m/s) & $R$ & onset (\\textmu s) & onset ($t_c$) & spacing, onset ($^\\circ$) & spacing, end "
          "($^\\circ$) & damage $h/D$ & damage $\\rho/D$ & damage $t$ (\\textmu s) \\\\ \\midrule")
    for line in rows_tex:
        m.raw(line)
    m.raw("\\bottomrule\\end{tabular}\\end{table}}")
    m.write(args.out)

    md = ["| v_i (m/s) | R | onset (µs) | onset (t_c) | spacing at onset (°) | spacing at end (°) | "
          "first damage h/D | first damage ρ/D | first damage t (µs) |",
          "|---:|---:|---|---|---|---|---|---|---|"] + rows_md
    text = "\n".join(md) + "\n"
    if args.markdown:
        t.write_text(args.markdown, text)
    print(text, end="")


if __name__ == "__main__":
    main()
