"""results.tex: the numbers of one velocity scan (docs/artifacts.md, "results.tex"), from its fit
artifact (fragsim.fit). Every number the report quotes about the scan comes from here.

    results.py --out results.tex [--prefix NAME] [--scale NAME] FIT.h5

`--prefix` (ASCII letters only, may be empty) is prepended to every name the file defines (\\fsv
-> \\NAMEfsv, \\vth -> \\NAMEvth), so that a report can load two macro files side by side.
Numbers are formatted by pipeline/pylib/numfmt.py; `n/a` where undefined (no bootstrap with one
realization, a fit that is not ok, an undefined v_th).
"""
import math
import re

import texlib as t

FITS = [("power_law", "pl"), ("power_law_mle", "mle"), ("q3_weibull", "qthree"), ("combined", "comb"),
        ("q3_weibull_large", "qthreeLarge"), ("two_part", "tp")]
PARAMS = [("tau", "Tau"), ("amplitude", "Amplitude"), ("s_c", "Sc"), ("k_s", "Ks"), ("m_o", "Mo"), ("m_l", "Ml"),
          ("k_l", "Kl"), ("weibull_weight", "WeibullWeight")]
BELONGS = {"power_law": {"tau", "amplitude"}, "power_law_mle": {"tau"}, "q3_weibull": {"s_c", "k_s"},
           "q3_weibull_large": {"s_c", "k_s"}, "combined": {"tau", "m_o", "m_l", "k_l", "amplitude", "weibull_weight"},
           "two_part": {"tau", "m_o", "m_l", "k_l", "amplitude", "weibull_weight"}}
NA = t.NA


def g(x):
    """A setting as the C printf %g writes it (the speeds as in the file names: 120, 92.5)."""
    return f"{x:g}"


class Macros:
    """The macro file's lines; every name it defines starts with the prefix."""

    def __init__(self, prefix):
        self.prefix, self.lines, self.na = prefix, [], False

    def glob(self, name, value):
        self.lines.append(f"\\newcommand{{\\{self.prefix}{name}}}{{{value}}}")

    def value(self, key, where, v):
        self.lines.append(f"\\expandafter\\newcommand\\csname {self.prefix}fsv@{key}@{where}\\endcsname"
                          f"{{{NA if self.na else v}}}")

    def comment(self, c):
        self.lines.append(f"% {c}")


def speed_macros(m, f, k, where):
    """Per-speed macros of speed row k (`where`: its key, "near" or "twopart")."""
    def mean_se(key, mean, se, n):
        s = se if n >= 2 else None
        m.value(key, where, t.num_as(mean, mean, s))
        m.value(key + "Se", where, t.num_as(se, mean, s) if n >= 2 else NA)
        m.value(key + "PM", where, t.pm(mean, se) if n >= 2 else t.num(mean))

    reg = f["regimes"]
    n = int(reg["n_realizations"][k])
    speed = float(reg["speed_m_s"][k])
    m.value("speed", where, g(speed))
    m.value("realizations", where, str(n))
    m.value("notFragmented", where, str(int(reg["n_not_fragmented"][k])))
    m.value("belowLevel", where, str(int(reg["n_below_level"][k])))
    for key, q in (("largest", "largest"), ("second", "second"), ("mm", "m2_over_m1"), ("nFragments", "n_fragments")):
        mean_se(key, float(reg[q + "_mean"][k]), float(reg[q + "_se"][k]), n)
    # the meridional crack spacing (degrees) and count over the realizations where it is defined
    cr = f["cracks"]
    nd = int(cr["n_defined"][k])
    m.value("crackDefined", where, str(nd))
    deg = 180.0 / math.pi
    for key, mean, se in (("crackSpacing", deg * cr["spacing_mean_rad"][k], deg * cr["spacing_se_rad"][k]),
                          ("crackCount", cr["n_cracks_mean"][k], cr["n_cracks_se"][k])):
        if nd == 0:
            for s in ("", "Se", "PM"):
                m.value(key + s, where, NA)
        else:
            mean_se(key, float(mean), float(se), nd)
    d = f["distributions"][f"v{g(speed)}"]
    m.value("fragments", where, str(int(d["n_fragments"])))
    for name, pre in FITS:
        e = d[name]
        m.value(pre + "Status", where, t.tex_text(e["status"]))
        ok_range = e["range_hi"] > 0.0
        m.value(pre + "RangeLo", where, t.num(e["range_lo"]) if ok_range else NA)
        m.value(pre + "RangeHi", where, t.num(e["range_hi"]) if ok_range else NA)
        if name == "two_part":
            m.value(pre + "Split", where, t.num(e["range_split"]) if e["range_split"] > 0.0 else NA)
        m.value(pre + "Points", where, str(int(e["n_points"])))
        m.value(pre + "BootValid", where, str(int(e["boot_valid"])))
        for pname, pmac in PARAMS:
            if pname not in BELONGS[name]:
                continue
            key = pre + pmac
            p = e["params"].get(pname)
            if p is None:
                for s in ("", "Se", "PM", "BootSe", "BootLo", "BootHi"):
                    m.value(key + s, where, NA)
                continue
            v, se = p["value"], p["se"]
            m.value(key, where, t.num_as(v, v, se))
            m.value(key + "Se", where, t.num_as(se, v, se))
            m.value(key + "PM", where, t.pm(v, se))
            for s, b in (("BootSe", "boot_se"), ("BootLo", "boot_lo"), ("BootHi", "boot_hi")):
                m.value(key + s, where, t.num_as(p[b], v, se) if p["bootstrapped"] else NA)


def threshold_macros(m, name, th, rule):
    ok = th["status"] == "ok"
    boot = th["bootstrapped"]
    s = th["boot_se_m_s"] if boot else None
    v = th["speed_m_s"]
    m.glob(name + "Rule", rule)
    m.glob(name + "Status", t.tex_text(th["status"]))
    m.glob(name, t.num_as(v, v, s) if ok else NA)
    m.glob(name + "Edge", g(v) if th["status"] in ("at_lower_edge", "at_upper_edge") else NA)
    m.glob(name + "Low", t.num_as(th["boot_lo_m_s"], v, s) if ok and boot else NA)
    m.glob(name + "High", t.num_as(th["boot_hi_m_s"], v, s) if ok and boot else NA)
    m.glob(name + "Se", t.num_as(th["boot_se_m_s"], v, s) if ok and boot else NA)
    m.glob(name + "BootValid", str(int(th["boot_valid"])))


def read_fit(path):
    """The fit artifact as plain dicts: groups of datasets and attributes, read through the schema."""
    a = t.Artifact(path, "fragsim.fit")
    f = {"/": {k: a.attr("/", k) for k in ("n_particles", "n_impacts", "bootstrap_resamples",
                                           "bootstrap_min_realizations", "confidence", "bins_per_decade",
                                           "largest_level", "range_min_particles", "range_max_mass",
                                           "combined_min_particles", "onset_level", "q3_large_size_lo",
                                           "q3_large_size_hi", "two_part_split_mass", "two_part_split_edge",
                                           "two_part_min_particles", "two_part_min_large_fragments",
                                           "two_part_speed_m_s")}}
    f["regimes"] = {q: a.dataset("regimes/" + q) for q in (
        "speed_m_s", "n_realizations", "n_not_fragmented", "n_below_level", "largest_mean", "largest_se",
        "second_mean", "second_se", "m2_over_m1_mean", "m2_over_m1_se", "n_fragments_mean", "n_fragments_se")}
    f["cracks"] = {q: a.dataset("cracks/" + q) for q in (
        "n_defined", "spacing_mean_rad", "spacing_se_rad", "n_cracks_mean", "n_cracks_se")}
    f["cracks@"] = {q: a.attr("cracks", q) for q in (
        "min_breaks", "peak_smoothing_deg", "peak_prominence", "axis_exclusion_fraction", "plate_exclusion_fraction",
        "theta_bins")}
    scan_speed = ("status", "speed_m_s", "bootstrapped", "boot_lo_m_s", "boot_hi_m_s", "boot_se_m_s", "boot_valid")

    def speed_group(group):
        return {q: a.attr(group, q) for q in scan_speed}

    rule = a.attr("threshold", "rule")
    other = "largest_level" if rule == "m2m1_peak" else "m2m1_peak"
    f["threshold"] = {"rule": rule, "other": other, rule: speed_group(f"threshold/{rule}"),
                      other: speed_group(f"threshold/{other}")}
    f["definitions"] = {d: speed_group(f"threshold_definitions/{d}") for d in ("onset", "second_peak", "m2m1_peak")}
    f["distributions"] = {}
    for speed in f["regimes"]["speed_m_s"]:
        gname = f"distributions/v{g(float(speed))}"
        d = {"n_fragments": a.attr(gname, "n_fragments")}
        for name, _ in FITS:
            fg = f"{gname}/{name}"
            e = {q: a.attr(fg, q) for q in ("status", "range_lo", "range_hi", "range_split", "n_points", "boot_valid")}
            names = [p for p in a.attr(fg, "parameters").split(",") if p]
            e["params"] = {p: {"value": a.attr(fg, p), "se": a.attr(fg, p + "_se"),
                               "bootstrapped": bool(a.attr(fg, p + "_bootstrapped")),
                               "boot_se": a.attr(fg, p + "_boot_se"), "boot_lo": a.attr(fg, p + "_boot_lo"),
                               "boot_hi": a.attr(fg, p + "_boot_hi")} for p in names}
            d[name] = e
        f["distributions"][f"v{g(float(speed))}"] = d
    return f


def macros(f, scale, prefix):
    r = f["/"]
    speeds = [float(v) for v in f["regimes"]["speed_m_s"]]
    if not speeds:
        t.fail("the fit artifact holds no speeds")
    reals = [int(n) for n in f["regimes"]["n_realizations"]]
    m = Macros(prefix)
    fsv = prefix + "fsv"
    m.comment("fragsim results (written by pipeline/report/results.py from the fit artifact; do not edit). "
              "Names: docs/artifacts.md, results.tex.")
    m.comment(f"Per speed: \\{fsv}{{key}}{{speed}}, speed as in the file names (120, 92.5) or 'near' (nearest v_th).")
    if prefix:
        m.comment(f"Every name is prefixed with '{prefix}' (results.py --prefix).")
    m.lines.append(f"\\newcommand{{\\{fsv}}}[2]{{\\ifcsname {fsv}@#1@#2\\endcsname\\csname {fsv}"
                   f"@#1@#2\\endcsname\\else\\textbf{{??#1@#2}}\\fi}}")
    m.glob("fsScale", t.tex_text(scale))
    m.glob("fsParticles", str(r["n_particles"]))
    m.glob("fsImpacts", str(r["n_impacts"]))
    m.glob("fsNSpeeds", str(len(speeds)))
    m.glob("fsSpeeds", ", ".join(g(v) for v in speeds))
    m.glob("fsRealizations", str(min(reals)) if min(reals) == max(reals) else f"{min(reals)}--{max(reals)}")
    m.glob("fsBootstrap", str(r["bootstrap_resamples"]))
    m.glob("fsBootstrapMinRealizations", str(r["bootstrap_min_realizations"]))
    m.glob("fsConfidence", g(100.0 * r["confidence"]))
    m.glob("fsBinsPerDecade", str(r["bins_per_decade"]))
    for name, key in (("fsLargestLevel", "largest_level"), ("fsRangeMinParticles", "range_min_particles"),
                      ("fsRangeMaxMass", "range_max_mass"), ("fsCombinedMinParticles", "combined_min_particles")):
        m.glob(name, g(r[key]))
    c = f["cracks@"]
    m.glob("fsCrackMinBreaks", str(c["min_breaks"]))
    m.glob("fsCrackSmoothing", g(c["peak_smoothing_deg"]))
    m.glob("fsCrackProminence", g(c["peak_prominence"]))
    m.glob("fsCrackAxisExclusion", g(c["axis_exclusion_fraction"]))
    m.glob("fsCrackPlateExclusion", g(c["plate_exclusion_fraction"]))
    m.glob("fsCrackBinWidth", g(180.0 / c["theta_bins"]) if c["theta_bins"] > 0 else NA)
    th = f["threshold"]

    def rule_text(rule):
        return "the maximum of $M_2/M_1$" if rule == "m2m1_peak" else "the largest fragment crossing the level"

    threshold_macros(m, "vth", th[th["rule"]], rule_text(th["rule"]))
    threshold_macros(m, "vthAlt", th[th["other"]], rule_text(th["other"]))
    # The study's definitions: v_onset is its v_th; the peaks it reports on their own.
    m.glob("fsOnsetLevel", g(r["onset_level"]))
    d = f["definitions"]
    threshold_macros(m, "vOnset", d["onset"], "the mean largest fragment first below " + g(r["onset_level"]))
    threshold_macros(m, "vPeakSecond", d["second_peak"], "the maximum of the mean second-largest fragment")
    threshold_macros(m, "vPeakMM", d["m2m1_peak"], "the maximum of $M_2/M_1$")
    m.glob("fsQthreeLargeLo", g(r["q3_large_size_lo"]))
    m.glob("fsQthreeLargeHi", g(r["q3_large_size_hi"]))
    m.glob("fsTwoPartSplit", g(r["two_part_split_mass"]))
    m.glob("fsTwoPartSplitEdge", t.num(r["two_part_split_edge"]))
    m.glob("fsTwoPartMinParticles", g(r["two_part_min_particles"]))
    m.glob("fsTwoPartMinLarge", str(r["two_part_min_large_fragments"]))
    # The speed nearest v_th (its edge speed at an edge; the middle of the scan when undefined).
    quoted = th[th["rule"]]
    near = (len(speeds) - 1) // 2
    if quoted["status"] != "undefined":
        near = min(range(len(speeds)), key=lambda k: (abs(speeds[k] - quoted["speed_m_s"]), k))
    m.glob("fsSpeedNearVth", g(speeds[near]))
    for k, v in enumerate(speeds):
        m.comment(f"speed {g(v)} m/s")
        speed_macros(m, f, k, g(v))
    m.comment("the speed nearest v_th")
    speed_macros(m, f, near, "near")
    # The design's speed of the two-part fit (fit --two-part-speed): \fsv{...}{twopart}, every key
    # n/a when none is named.
    tp = r["two_part_speed_m_s"]
    named = tp > 0.0 and tp in speeds
    m.glob("fsTwoPartSpeed", g(tp) if named else NA)
    m.comment("the design's speed of the two-part fit" if named else "no speed of the two-part fit named: n/a")
    m.na = not named
    speed_macros(m, f, speeds.index(tp) if named else 0, "twopart")
    m.na = False
    return "\n".join(m.lines) + "\n"


def main():
    def add(p):
        p.add_argument("--prefix", default="", help="letters prepended to every macro name (default none)")
        p.add_argument("--scale", default="base", help="the scale's name as the report prints it")
        p.add_argument("fit", help="the fit artifact (fragsim.fit)")

    args = t.parse_args(__doc__, add)
    if not re.fullmatch(r"[A-Za-z]*", args.prefix):
        t.fail(f"--prefix '{args.prefix}': expected letters only (A-Z, a-z), e.g. 'kthree' -> \\kthreefsv, \\kthreevth")
    t.write_text(args.out, macros(read_fit(args.fit), args.scale, args.prefix))


if __name__ == "__main__":
    main()
