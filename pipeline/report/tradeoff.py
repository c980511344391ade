"""The speed-accuracy map's section of the report and its Markdown copy (issue 11), from a
fragsim.tradeoff artifact:

  tradeoff.py --tex tradeoff.tex --markdown tradeoff.md TRADEOFF.h5

Three tables: the elastic scene per (integrator, dt) with its cost and errors against the
Richardson reference; the breaking impact per (knob, value) with the ensemble means, their
differences from the reference in standard errors, and the F(m) distance; the standard error of the
means against the number of realizations. The tex file is a whole section (figure 12 included),
\\input by paper/report.tex when it exists.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import texlib as t  # noqa: E402

INTEGRATORS = {0: "Verlet", 1: "Gear PC6"}
KNOBS = {"reference": "reference (params/)", "dt_fraction": "Verlet dt / critical",
         "gear_dt_fraction": "Gear PC6 dt / critical", "quiet_contact_times": "quiet time / contact time",
         "neighbor_skin_diameters": "neighbour skin / diameter"}


def knob_label(name):
    return "preset " + name[len("preset_"):] if name.startswith("preset_") else KNOBS.get(name, name)


def columns(a, group):
    return {k: a.dataset(f"{group}/{k}") for k in a.file[group]}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--tex", required=True)
    p.add_argument("--markdown", required=True)
    p.add_argument("tradeoff")
    args = p.parse_args()
    a = t.Artifact(args.tradeoff, "fragsim.tradeoff")
    el, en, re = columns(a, "elastic"), columns(a, "ensemble"), columns(a, "realizations")
    floor = a.attr("elastic", "floor_force_rms_error")
    ref_dt = a.attr("elastic", "reference_dt_s")
    sig = a.attr("ensemble", "significance")
    speed_el, speed_en = a.attr("elastic", "speed_m_s"), a.attr("ensemble", "speed_m_s")
    knobs = t.text(a.attr("ensemble", "knob_names")).split(",")
    n001 = a.attr("realizations", "largest_realizations_for_se_0.01")
    n002 = a.attr("realizations", "largest_realizations_for_se_0.02")

    md = [f"Elastic scene (unbreakable beams, {speed_el:g} m/s, realization 0), errors against Verlet at "
          f"{ref_dt:.3g} s and twice that, Richardson-extrapolated (the finest run's own plate-force error: "
          f"{floor:.2g}):", "",
          "| integrator | dt / critical | dt (s) | CPU s | CPU s per µs | force rms | COM max / D | contact time | peak elastic | balance |",
          "|" + "---|" * 10]
    tex = ["% The speed-accuracy map (pipeline/report/tradeoff.py from tradeoff.h5; do not edit).",
           "\\section{Speed and accuracy}\\label{sec:tradeoff}",
           "Every knob that trades speed for accuracy is a parameter; \\texttt{make tradeoff} runs the impact stage",
           "with one knob changed at a time (\\texttt{params/tradeoff.toml}). Deterministic errors come from the",
           f"elastic scene (unbreakable beams, {speed_el:g}~m/s), against Verlet at {t.num(ref_dt)}~s and twice that,",
           f"Richardson-extrapolated (the finest run's own force error is {t.num(floor)}). Statistical errors",
           f"come from the breaking impact at {speed_en:g}~m/s: each setting's ensemble mean against the reference",
           f"ensemble's, in standard errors; above {sig:g} a change is detectable with these realizations.",
           "\\begin{center}\\small", "\\begin{tabular}{lrrrllll}", "\\toprule",
           "integrator & dt/crit. & CPU s & CPU s/$\\mu$s & force rms & COM/$D$ & contact time & balance \\\\",
           "\\midrule"]
    order = sorted(range(len(el["integrator"])), key=lambda k: (el["integrator"][k], el["dt_fraction"][k]))
    for k in order:
        per_us = el["cpu_s"][k] / (el["simulated_s"][k] * 1e6)
        name = INTEGRATORS[int(el["integrator"][k])]
        force = el["force_rms_error"][k]
        force_md = f"{force:.2e}" if force > floor else f"< {floor:.1e} (floor)"
        force_tex = t.num(force) if force > floor else f"$<$ {t.num(floor)}"
        md.append(f"| {name} | {el['dt_fraction'][k]:.3g} | {el['dt_s'][k]:.3g} | {el['cpu_s'][k]:.3g} | {per_us:.3g} | "
                  f"{force_md} | {el['com_max_error_D'][k]:.2e} | {el['contact_time_error'][k]:.2e} | "
                  f"{el['peak_elastic_error'][k]:.2e} | {el['energy_balance_error'][k]:.1e} |")
        tex.append(f"{name} & {el['dt_fraction'][k]:.3g} & {el['cpu_s'][k]:.3g} & {per_us:.3g} & "
                   f"{force_tex} & {t.num(el['com_max_error_D'][k])} & "
                   f"{t.num(el['contact_time_error'][k])} & {t.num(el['energy_balance_error'][k])} \\\\")
    tex += ["\\bottomrule", "\\end{tabular}", "", "\\medskip",
            "\\begin{tabular}{lrrrlllll}", "\\toprule",
            "knob & value & $R$ & CPU s & $m_1$ & broken & fragments & max $|z|$ & $F(m)$ \\\\", "\\midrule"]
    md += ["", f"Breaking impact at {speed_en:g} m/s: means ± standard errors over R realizations; z: difference "
           f"from the reference in standard errors (|z| > {sig:g}: detectable); F(m): rms over mass bins of the "
           "per-bin z of the fragment counts.", "",
           "| knob | value | R | CPU s per impact | m_1 | broken fraction | fragments | dissipated (E0) | z m_1 | z broken | z fragments | z dissipated | F(m) |",
           "|" + "---|" * 13]
    for k in range(len(en["knob"])):
        name = knobs[int(en["knob"][k])]
        value = "" if name == "reference" or name.startswith("preset_") else f"{en['value'][k]:g}"
        ms = lambda q, d: f"{en[q + '_mean'][k]:.{d}f} ± {en[q + '_se'][k]:.{d}f}"  # noqa: E731
        md.append(f"| {knob_label(name)} | {value} | {int(en['realizations'][k])} | {en['cpu_s_per_impact'][k]:.1f} | "
                  f"{ms('largest', 3)} | {ms('broken_fraction', 3)} | {ms('fragments', 0)} | {en['dissipated_fraction_mean'][k]:.3g} ± {en['dissipated_fraction_se'][k]:.2g} | "
                  f"{en['z_largest'][k]:+.2f} | {en['z_broken_fraction'][k]:+.2f} | {en['z_fragments'][k]:+.2f} | "
                  f"{en['z_dissipated_fraction'][k]:+.2f} | {en['histogram_distance'][k]:.2f} |")
        pmx = lambda q, d: f"${en[q + '_mean'][k]:.{d}f} \\pm {en[q + '_se'][k]:.{d}f}$"  # noqa: E731
        tex.append(f"{t.tex_text(knob_label(name))} & {value} & {int(en['realizations'][k])} & "
                   f"{en['cpu_s_per_impact'][k]:.1f} & {pmx('largest', 3)} & {pmx('broken_fraction', 3)} & "
                   f"{pmx('fragments', 0)} & {en['max_abs_z'][k]:.2f} & {en['histogram_distance'][k]:.2f} \\\\")
    tex += ["\\bottomrule", "\\end{tabular}", "", "\\medskip",
            "\\begin{tabular}{rrllll}", "\\toprule",
            "$n$ & CPU s & s.e. $m_1$ & s.e. broken & s.e. fragments & s.e. dissipated \\\\", "\\midrule"]
    md += ["", f"Standard errors of the reference ensemble's first n realizations (m_1 needs {n001} realizations "
           f"for a standard error of 0.01 and {n002} for 0.02 at this spread):", "",
           "| n | CPU s | se m_1 | se broken | se fragments | se dissipated |", "|" + "---|" * 6]
    for k in range(len(re["count"])):
        md.append(f"| {int(re['count'][k])} | {re['cpu_s'][k]:.1f} | {re['largest_se'][k]:.4f} | "
                  f"{re['broken_fraction_se'][k]:.4f} | {re['fragments_se'][k]:.1f} | {re['dissipated_fraction_se'][k]:.2g} |")
        tex.append(f"{int(re['count'][k])} & {re['cpu_s'][k]:.1f} & {re['largest_se'][k]:.4f} & "
                   f"{re['broken_fraction_se'][k]:.4f} & {re['fragments_se'][k]:.1f} & {re['dissipated_fraction_se'][k]:.2g} \\\\")
    tex += ["\\bottomrule", "\\end{tabular}", "\\end{center}",
            f"The mean $m_1$ needs {n001} realizations for a standard error of 0.01 and {n002} for 0.02 at the",
            "reference's spread (Fig.~\\ref{fig:tradeoff}).",
            "\\begin{figure}[htbp]\\centering",
            "\\includegraphics[width=\\textwidth]{fig12_tradeoff.pdf}",
            "\\caption{Speed against accuracy (\\texttt{make tradeoff}): (a) the elastic scene's plate-force error",
            "against cost per integrator and dt, the Pareto front ringed; (b) each setting's largest difference from",
            "the reference ensemble in standard errors against its cost; (c) the standard error of $m_1$ against the",
            "cost of $n$ realizations.}\\label{fig:tradeoff}", "\\end{figure}", ""]
    t.write_text(args.markdown, "\n".join(md) + "\n")
    t.write_text(args.tex, "\n".join(tex) + "\n")


if __name__ == "__main__":
    main()
