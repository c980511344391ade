"""Impact observables per model variant, from the variants' impact and fragment
artifacts:

  variants.py --markdown variants.md --tex variants.tex DIR...

Each DIR is one variant's data folder ($(DATA_ROOT)/$(SCALE)/variants/<name>, with calibration.h5,
impact/v<speed>/r<r>.h5 and fragments/v<speed>/r<r>.h5). One row per (variant, speed): means with
standard errors over the realizations of
  - the contact time by two definitions: t_1% (first contact until the plate force falls below 1 %
    of its peak) and the main pulse's full width at half maximum (FWHM);
  - the wave speed, broken beams (% of all), m_1 (largest fragment / total mass), the fragment count;
  - the energy dissipated by contact damping and friction, and the work of a non-conservative beam
    law, both in % of the initial kinetic energy; the worst energy-balance error.
"""
import glob
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import texlib as t  # noqa: E402


def mean_se(xs):
    xs = [x for x in xs if math.isfinite(x) and x >= 0.0]  # -1: not measured
    n = len(xs)
    if n == 0:
        return float("nan"), float("nan"), 0
    m = sum(xs) / n
    se = math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1) / n) if n > 1 else float("nan")
    return m, se, n


def signed_mean_se(xs):
    n = len(xs)
    m = sum(xs) / n
    se = math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1) / n) if n > 1 else float("nan")
    return m, se, n


def fmt(m, se, digits):
    if not math.isfinite(m):
        return "n/a"
    return f"{m:.{digits}f} ± {se:.{digits}f}" if math.isfinite(se) else f"{m:.{digits}f}"


def fmt_sig(m, se):
    """Three significant digits (energies spanning 1e-5 to 60 % of E0)."""
    if not math.isfinite(m):
        return "n/a"
    return f"{m:.3g} ± {se:.2g}" if math.isfinite(se) else f"{m:.3g}"


def variant_rows(folder):
    name = os.path.basename(os.path.normpath(folder))
    cal = t.Artifact(os.path.join(folder, "calibration.h5"), "fragsim.calibration")
    law = cal.attr("beams", "bending_variant")
    rows = []
    speeds = sorted({float(os.path.basename(p)[1:]) for p in glob.glob(os.path.join(folder, "impact", "v*"))})
    for v in speeds:
        tag = f"v{v:g}"
        impacts = sorted(glob.glob(os.path.join(folder, "impact", tag, "r*.h5")))
        if not impacts:
            continue
        cols = {k: [] for k in ("t1", "fwhm", "wave", "broken", "m1", "nfrag", "diss", "nc", "balance")}
        for path in impacts:
            a = t.Artifact(path, "fragsim.impact")
            frag_path = os.path.join(folder, "fragments", tag, os.path.basename(path))
            if not os.path.exists(frag_path):
                t.fail(f"{frag_path}: missing (label the impact {path})")
            f = t.Artifact(frag_path, "fragsim.fragments")
            e0 = a.attr("/", "initial_kinetic_J")
            cols["t1"].append(a.attr("/", "contact_time_s") * 1e6)
            cols["fwhm"].append(a.attr("/", "pulse_fwhm_s") * 1e6)
            cols["wave"].append(a.attr("/", "wave_speed_m_s"))
            cols["broken"].append(100.0 * a.attr("/", "n_broken") / a.attr("/", "n_beams"))
            cols["m1"].append(f.attr("/", "largest_mass_fraction"))
            cols["nfrag"].append(float(f.attr("/", "n_fragments")))
            cols["diss"].append(100.0 * a.attr("/", "dissipated_J") / e0)
            cols["nc"].append(100.0 * a.attr("/", "beam_nonconservative_work_J") / e0)
            cols["balance"].append(a.attr("/", "energy_balance_max_rel_error"))
        rows.append(dict(variant=name, law=law, damping=cal.param("particles.contacts.damping_law"), speed=v, n=len(impacts), **{k: mean_se(c) if k != "nc" else signed_mean_se(c)
                                                     for k, c in cols.items()},
                         balance_max=max(cols["balance"]) if cols["balance"] else float("nan")))
    return rows


def main():
    args = t.parse_table_args(__doc__, "folders")
    rows = [r for d in args.folders for r in variant_rows(d)]
    if not rows:
        t.fail("no impacts found in " + " ".join(args.folders))
    head = ("| variant | speed (m/s) | n | t_1% (µs) | pulse FWHM (µs) | wave speed (m/s) | broken (%) | m_1 | "
            "fragments | dissipated (% E0) | non-conservative work (% E0) | worst balance |")
    md = ["Means ± standard errors over the realizations (n). Dissipated: contact damping and friction; "
          "non-conservative work: done by the printed (P3)'s missing shear (0 for the conservative laws, the frame element and study_literal).", "",
          head, "|" + "---|" * 12]
    tex = ["% Impact observables per model variant (pipeline/report/variants.py; do not edit).",
           "\\begin{tabular}{lrrllllllll}", "\\toprule",
           "variant & $v_i$ & $n$ & $t_{1\\%}$ ($\\mu$s) & FWHM ($\\mu$s) & wave (m/s) & broken (\\%) & $m_1$ & "
           "fragments & dissipated (\\%) & n.c. work (\\%) \\\\", "\\midrule"]
    for r in rows:
        cells = [fmt(*r["t1"][:2], 1), fmt(*r["fwhm"][:2], 1), fmt(*r["wave"][:2], 0), fmt(*r["broken"][:2], 1),
                 fmt(*r["m1"][:2], 3), fmt(*r["nfrag"][:2], 0), fmt_sig(*r["diss"][:2]), fmt_sig(*r["nc"][:2])]
        md.append(f"| {r['variant']} | {r['speed']:g} | {r['n']} | " + " | ".join(cells) + f" | {r['balance_max']:.1e} |")
        tex.append(f"{r['variant']} & {r['speed']:g} & {r['n']} & " + " & ".join(c.replace('±', '$\\pm$') for c in cells)
                   + " \\\\")
    tex += ["\\bottomrule", "\\end{tabular}", ""]
    for path, lines in ((args.markdown, md), (args.tex, tex)):
        t.write_text(path, "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
