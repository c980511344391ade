"""The speed-accuracy map's section of the report and its Markdown copy, from a
fragsim.tradeoff artifact:

  tradeoff.py --tex tradeoff.tex --markdown tradeoff.md TRADEOFF.h5

Five tables: the elastic scene per (integrator, dt) with its cost and errors against the
Richardson reference; the breaking impact per (knob, value) with the ensemble means, their
differences from the reference in standard errors, and the F(m) distance; the standard error of the
means against the number of realizations; the calibration's tensile test per (knob, value) with its
cost and its errors against the reference test (the slowest rate, mass scale 1); the scan's v_th
(with its bootstrap interval and standard error), m_1 and tau at the ensemble speed against the
number of realizations per speed, and the realizations a target standard error needs. The tex file
is a whole section (figure 12 included), \\input by paper/report.tex when it exists.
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


def rows(a, group):
    """The datasets of `group` (its subgroups left out) as {name: array}; {} when there is no such group."""
    if group not in a.file:
        return {}
    return {k: a.dataset(f"{group}/{k}") for k, v in a.file[group].items() if hasattr(v, "shape")}


def count(cols, key):
    return len(cols[key]) if key in cols else 0


def statuses(a, group, name, n):
    """A comma-separated status attribute, one per row (n rows)."""
    found = t.text(a.attr(group, name)) if n else ""
    out = [x.strip() for x in found.split(",")] if found else []
    if len(out) != n:
        t.fail(f"{a.path}: {group}@{name} has {len(out)} entries for {n} rows")
    return out


def two(x, tex):
    """2 significant digits; in TeX an exponent as \\times10^{e}."""
    s = f"{x:.2g}"
    if not tex or "e" not in s:
        return s
    mant, exp = s.split("e")
    return f"\\ensuremath{{{mant}\\times10^{{{int(exp)}}}}}"


def status_text(status, value, tex, digits=3):
    """A result that is not ok: its status, with its value when it has one."""
    name = t.tex_text(status) if tex else status.replace("_", " ")
    return f"{name} ({value:.{digits}g})" if value and value == value else name


def quantity_text(q, tex):
    """/scan/needed@quantity's entry as words: "v_th" or "tau at 200 m/s"."""
    if q == "v_th_m_s":
        return "$v_{th}$" if tex else "v_th"
    if q.startswith("tau@"):
        return f"$\\tau$ at {q[4:]}~m/s" if tex else f"tau at {q[4:]} m/s"
    return t.tex_text(q) if tex else q


def next_tabular(columns, header):
    """The lines that close one tabular of a section and open the next a \\medskip below: its column
    spec, its header row and the rules around it."""
    return ["\\bottomrule", "\\end{tabular}", "", "\\medskip", f"\\begin{{tabular}}{{{columns}}}", "\\toprule",
            header + " \\\\", "\\midrule"]


def tensile_section(a, md, tex):
    """The calibration's tensile test, one row per (knob, value), after the reference test."""
    te = rows(a, "tensile")
    tex += ["\\subsection{The calibration's tensile test}\\label{sec:tradeoff-tensile}"]
    if not count(te, "knob"):
        md += ["", "**The calibration's tensile test.** Not measured at this scale."]
        tex += ["The calibration's tensile test against its knobs: not measured at this scale.", ""]
        return
    ref_rate = a.attr("tensile", "reference_strain_rate_1_s")
    ref_mass = a.attr("tensile", "reference_mass_scale")
    ref = {q: a.attr("tensile", f"reference_{q}") for q in
           ("cpu_s", "youngs_modulus_Pa", "poisson_ratio", "strength_Pa", "failure_strain")}
    rates = te["strain_rate_1_s"][te["knob"] == 0]
    slowest = "the slowest rate" if all(r > ref_rate for r in rates) else "the rate"
    mass_rates = sorted(set(te["strain_rate_1_s"][te["knob"] == 1].tolist()))
    # the mass scale's one rate in the text (the calibration's), else each row's in its value
    at_rate = f"at {mass_rates[0]:g}/s" if len(mass_rates) == 1 else "at the rate given"
    unbroken = not all(te["failed"])
    md += ["", f"**The calibration's tensile test.** The survey stage's tensile test on the bar (the study's micro "
           "parameters), one knob changed per row: the strain rate at mass scale 1, and the mass scale (masses and "
           f"inertias times it) {at_rate}. The reference is {slowest}, {ref_rate:g}/s, at mass scale "
           f"{ref_mass:g}; the errors are relative to it (nu's absolute, |nu - nu_ref|)."
           + (" Failure strain \"not broken\": the bar did not break in that test." if unbroken else ""), "",
           "| knob | value | dt (s) | steps | CPU s | E (GPa) | nu | strength (MPa) | failure strain | error E (%) | error strength (%) | error nu |",
           "|" + "---|" * 12,
           f"| reference | {ref_rate:g}/s, ×{ref_mass:g} |  |  | {ref['cpu_s']:.3g} | {ref['youngs_modulus_Pa'] / 1e9:.4g} | "
           f"{ref['poisson_ratio']:.4g} | {ref['strength_Pa'] / 1e6:.4g} | {ref['failure_strain']:.4g} |  |  |  |"]
    tex += ["The survey stage's tensile test on the bar (the study's micro parameters), with one knob changed per",
            "row: the strain rate at mass scale 1, and the mass scale (masses and inertias times it)",
            f"{at_rate}. The reference is {slowest}, {ref_rate:g}/s, at mass scale {ref_mass:g}; the errors are relative",
            "to it ($\\nu$'s absolute, $|\\nu-\\nu_\\mathrm{ref}|$)."
            + (" A failure strain ``not broken'': the bar did not break in that test." if unbroken else ""),
            "\\begin{center}\\small", "\\begin{tabular}{llrrrrrrrrrr}", "\\toprule",
            "knob & value & dt & steps & CPU & $E$ & $\\nu$ & strength & $\\varepsilon_f$ & \\multicolumn{3}{c}{error} \\\\",
            "\\cmidrule(lr){10-12}",
            "& & (ns) & & (s) & (GPa) & & (MPa) & & $E$ (\\%) & str.\\ (\\%) & $\\nu$ \\\\", "\\midrule",
            f"reference & {ref_rate:g}/s, $\\times${ref_mass:g} & & & {ref['cpu_s']:.3g} & {t.num(ref['youngs_modulus_Pa'] / 1e9)} & "
            f"{t.num(ref['poisson_ratio'])} & {t.num(ref['strength_Pa'] / 1e6)} & {t.num(ref['failure_strain'])} & & & \\\\",
            "\\midrule"]
    order = sorted(range(len(te["knob"])), key=lambda k: (te["knob"][k], te["value"][k]))
    for k in order:
        rate, v = te["strain_rate_1_s"][k], te["value"][k]
        mass = int(te["knob"][k]) == 1
        knob = "mass scale" if mass else "strain rate"
        broken = bool(te["failed"][k])
        eps_md = f"{te['failure_strain'][k]:.4g}" if broken else "not broken"
        eps_tex = t.num(te["failure_strain"][k]) if broken else "not broken"
        own = f" at {rate:g}/s" if len(mass_rates) > 1 else ""
        value_md, value_tex = (f"×{v:g}{own}", f"$\\times${v:g}{own}") if mass else (f"{v:g}/s", f"{v:g}/s")
        md.append(f"| {knob} | {value_md} | {te['dt_s'][k]:.3g} | "
                  f"{int(te['steps'][k])} | {te['cpu_s'][k]:.3g} | {te['youngs_modulus_Pa'][k] / 1e9:.4g} | "
                  f"{te['poisson_ratio'][k]:.4g} | {te['strength_Pa'][k] / 1e6:.4g} | {eps_md} | "
                  f"{two(100 * te['youngs_modulus_error'][k], False)} | {two(100 * te['strength_error'][k], False)} | "
                  f"{two(te['poisson_ratio_error'][k], False)} |")
        tex.append(f"{knob} & {value_tex} & {t.num(te['dt_s'][k] * 1e9)} & "
                   f"{int(te['steps'][k])} & {te['cpu_s'][k]:.3g} & {t.num(te['youngs_modulus_Pa'][k] / 1e9)} & "
                   f"{t.num(te['poisson_ratio'][k])} & {t.num(te['strength_Pa'][k] / 1e6)} & {eps_tex} & "
                   f"{two(100 * te['youngs_modulus_error'][k], True)} & {two(100 * te['strength_error'][k], True)} & "
                   f"{two(te['poisson_ratio_error'][k], True)} \\\\")
    tex += ["\\bottomrule", "\\end{tabular}", "\\end{center}", ""]


def scan_section(a, md, tex, speed):
    """v_th, m_1 and tau at the ensemble speed against the realizations per speed of the scan, and
    the realizations a target standard error needs."""
    sc, sp, need = rows(a, "scan"), rows(a, "scan/speeds"), rows(a, "scan/needed")
    n_rows = count(sc, "realizations")
    tex += ["\\subsection{Statistical error against realizations}\\label{sec:tradeoff-scan}"]
    if not n_rows:
        md += ["", "**Statistical error against realizations.** The scan with more realizations: not measured at this scale."]
        tex += ["The scan with more realizations per speed: not measured at this scale.", ""]
        return
    vth_status = statuses(a, "scan", "vth_status", n_rows)
    n_sp = count(sp, "realizations")
    tau_status = statuses(a, "scan/speeds", "tau_status", n_sp)
    # tau where the stage quotes it: the ensemble speed, or the lowest speed where it was bootstrapped
    tau_speed = a.attr("scan", "tau_speed_m_s") or speed
    def at_speed(v):
        return {int(sp["realizations"][k]): k for k in range(n_sp) if abs(sp["speed_m_s"][k] - v) <= 1e-9 * abs(v)}
    at, at_tau = at_speed(speed), at_speed(tau_speed)
    conf = a.params().get("analysis.bootstrap.confidence")
    interval = f"{100 * conf:g} % interval" if isinstance(conf, float) else "bootstrap interval"
    interval_tex = interval.replace(" %", "\\,\\%")
    md += ["", "**Statistical error against realizations.** The main design's scan analysed as the fit stage analyses it, "
           f"with the first n realizations of each speed: v_th with its bootstrap {interval} and standard error, at "
           f"{speed:g} m/s the mean m_1 ± its standard error, and at {tau_speed:g} m/s tau ± its bootstrap standard "
           "error (a blank interval, a value without ±: not bootstrapped; otherwise the result's status).", "",
           f"| n | CPU s | v_th (m/s) | {interval} (m/s) | se v_th (m/s) | m_1 at {speed:g} m/s | tau at {tau_speed:g} m/s |",
           "|" + "---|" * 7]
    tex += ["The main design's scan, analysed as the fit stage analyses it with the first $n$ realizations of",
            f"each speed: $v_{{th}}$ with its bootstrap {interval_tex} and standard error, at {speed:g}~m/s the mean",
            f"$m_1$ with its standard error, and at {tau_speed:g}~m/s $\\tau$ with its bootstrap standard error (a blank",
            "interval, a value without $\\pm$: not bootstrapped; otherwise the result's status).",
            "\\begin{center}\\small", "\\begin{tabular}{rrlllll}", "\\toprule",
            f"$n$ & CPU s & $v_{{th}}$ (m/s) & {interval_tex} & s.e. $v_{{th}}$ & $m_1$ at {speed:g}~m/s & "
            f"$\\tau$ at {tau_speed:g}~m/s \\\\", "\\midrule"]
    for k in range(n_rows):
        n = int(sc["realizations"][k])
        v, lo, hi, se = (sc[q][k] for q in ("vth_m_s", "vth_boot_lo_m_s", "vth_boot_hi_m_s", "vth_boot_se_m_s"))
        if vth_status[k] == "ok":
            boot = se > 0
            v_md, v_tex = f"{v:.1f}", t.num(v, se if boot else None)
            i_md = f"[{lo:.1f}, {hi:.1f}]" if boot else ""
            i_tex = f"[{t.num(lo, se)}, {t.num(hi, se)}]" if boot else ""
            s_md, s_tex = (f"{se:.2g}", t.num(se, se)) if boot else ("", "")
        else:
            v_md, v_tex = status_text(vth_status[k], v, False), status_text(vth_status[k], v, True)
            i_md = i_tex = s_md = s_tex = ""
        m_md = m_tex = tau_md = tau_tex = "not in the scan"
        if n in at:
            j = at[n]
            m_md = f"{sp['largest_mean'][j]:.3f} ± {sp['largest_se'][j]:.3f}"
            m_tex = t.pm(sp["largest_mean"][j], sp["largest_se"][j])
        if n in at_tau:
            j = at_tau[n]
            tau, tse = sp["tau"][j], sp["tau_boot_se"][j]
            if tau_status[j] == "ok":
                tau_md = f"{tau:.3f} ± {tse:.3f}" if tse > 0 else f"{tau:.3f}"
                tau_tex = t.pm(tau, tse)
            else:
                tau_md, tau_tex = status_text(tau_status[j], tau, False), status_text(tau_status[j], tau, True)
        md.append(f"| {n} | {sc['cpu_s'][k]:.1f} | {v_md} | {i_md} | {s_md} | {m_md} | {tau_md} |")
        tex.append(f"{n} & {sc['cpu_s'][k]:.1f} & {v_tex} & {i_tex} & {s_tex} & {m_tex} & {tau_tex} \\\\")
    tex += ["\\bottomrule", "\\end{tabular}", "\\end{center}"]
    n_need = count(need, "realizations")
    quantities = [q.strip() for q in t.text(a.attr("scan/needed", "quantity")).split(",")] if n_need else []
    if len(quantities) != n_need:
        t.fail(f"{a.path}: scan/needed@quantity has {len(quantities)} entries for {n_need} rows")
    if not n_need:
        md += ["", "The realizations per speed that v_th and tau need for a target standard error: not measured at "
               "this scale (no bootstrapped standard error)."]
        tex += ["The realizations per speed that $v_{th}$ and $\\tau$ need for a target standard error: not measured",
                "at this scale (no bootstrapped standard error).", ""]
        return
    largest = int(max(sc["realizations"]))
    md_s, tex_s = [], []
    for k, q in enumerate(quantities):
        target, r = need["target_se"][k], int(need["realizations"][k])
        unit_md, unit_tex = (" m/s", "~m/s") if q == "v_th_m_s" else ("", "")
        per = " per speed" if k == 0 else ""
        md_s.append(f"{quantity_text(q, False)} to ±{target:g}{unit_md} needs {r} realizations{per}.")
        tex_s.append(f"{quantity_text(q, True)} to $\\pm${target:g}{unit_tex} needs {r} realizations{per}.")
    md += ["", f"From the bootstrap standard errors with {largest} realizations per speed (a standard error falls as "
           "1/sqrt(n)): " + " ".join(md_s)]
    tex += [f"From the bootstrap standard errors with {largest} realizations per speed (a standard error falls",
            "as $1/\\sqrt{n}$): " + " ".join(tex_s), ""]


def resolution_section(a, md, tex, speed):
    """Elements across the sphere at fixed D and material: each resolution recalibrated (its micro
    parameters and macroscopic figures), its tensile test with the study's micro parameters held
    fixed, and the reference ensemble on its specimens against the scale's own resolution (row 0)."""
    rs = rows(a, "resolution")
    tex += ["\\subsection{Resolution}\\label{sec:tradeoff-resolution}"]
    if count(rs, "elements_across") < 2:
        md += ["", "**Resolution.** Not measured at this scale."]
        tex += ["Resolution: not measured at this scale.", ""]
        return
    rate = a.attr("resolution", "fixed_micro_strain_rate_1_s")
    md += ["", f"**Resolution** (spheres across the sphere at fixed D and material; the first row is the scale's own). "
           "Recalibrated: each resolution's own calibration on its own bar (the beam modulus E_b, the beam diameter d "
           f"and the threshold scales fitted to the targets) and the reference ensemble at {speed:g} m/s on its own "
           f"specimens (z: against the first row). Held fixed: the tensile test at {rate:g}/s with the study's micro "
           "parameters at every resolution.", "",
           "| across | spheres | R | CPU s per impact | E_b (GPa) | d (mm) | eps0 | E (GPa) | nu | strength (MPa) "
           "| m_1 | z m_1 | broken fraction | z broken | fixed micro: E (GPa) | nu | strength (MPa) |",
           "|" + "---|" * 17]
    tex += ["Spheres across the impact sphere at fixed $D$ and material; the first row is the scale's own.",
            "Recalibrated: each resolution's own calibration on its own bar ($E_b$, $d$ and the threshold scales",
            f"fitted to the targets) and the reference ensemble at {speed:g}~m/s on its own specimens ($z$ against",
            f"the first row). Held fixed: the tensile test at {rate:g}/s with the study's micro parameters.",
            "\\begin{center}\\footnotesize", "\\begin{tabular}{rrrrrrrrrlrrrrr}", "\\toprule",
            "& & & \\multicolumn{6}{c}{recalibrated} & & & & \\multicolumn{3}{c}{micro held fixed} \\\\",
            "\\cmidrule(lr){4-9}\\cmidrule(lr){13-15}",
            "across & spheres & CPU s & $E_b$ & $d$ & $\\varepsilon_0$ & $E$ & $\\nu$ & strength & $m_1$ & $z$ & "
            "broken & $E$ & $\\nu$ & strength \\\\",
            "& & /impact & (GPa) & (mm) & & (GPa) & & (MPa) & & & & (GPa) & & (MPa) \\\\", "\\midrule"]
    for k in range(len(rs["elements_across"])):
        n = rs["elements_across"][k]
        md.append(f"| {n:g} | {int(rs['particles'][k])} | {int(rs['realizations'][k])} | {rs['cpu_s_per_impact'][k]:.3g} | "
                  f"{rs['beam_youngs_modulus_Pa'][k] / 1e9:.3g} | {rs['beam_diameter_m'][k] * 1e3:.3g} | "
                  f"{rs['strain_threshold_scale'][k]:.4g} | {rs['calibrated_youngs_modulus_Pa'][k] / 1e9:.3g} | "
                  f"{rs['calibrated_poisson_ratio'][k]:.3f} | {rs['calibrated_strength_Pa'][k] / 1e6:.4g} | "
                  f"{rs['largest_mean'][k]:.3f} ± {rs['largest_se'][k]:.3f} | {rs['z_largest'][k]:+.2f} | "
                  f"{rs['broken_fraction_mean'][k]:.3f} ± {rs['broken_fraction_se'][k]:.3f} | {rs['z_broken_fraction'][k]:+.2f} | "
                  f"{rs['fixed_micro_youngs_modulus_Pa'][k] / 1e9:.3g} | {rs['fixed_micro_poisson_ratio'][k]:.3f} | "
                  f"{rs['fixed_micro_strength_Pa'][k] / 1e6:.4g} |")
        tex.append(f"{n:g} & {int(rs['particles'][k])} & {rs['cpu_s_per_impact'][k]:.3g} & "
                   f"{t.num(rs['beam_youngs_modulus_Pa'][k] / 1e9)} & {t.num(rs['beam_diameter_m'][k] * 1e3)} & "
                   f"{t.num(rs['strain_threshold_scale'][k])} & {t.num(rs['calibrated_youngs_modulus_Pa'][k] / 1e9)} & "
                   f"{t.num(rs['calibrated_poisson_ratio'][k])} & {t.num(rs['calibrated_strength_Pa'][k] / 1e6)} & "
                   f"{t.pm(rs['largest_mean'][k], rs['largest_se'][k])} & {rs['z_largest'][k]:+.2f} & "
                   f"{t.num(rs['broken_fraction_mean'][k])} & {t.num(rs['fixed_micro_youngs_modulus_Pa'][k] / 1e9)} & "
                   f"{t.num(rs['fixed_micro_poisson_ratio'][k])} & {t.num(rs['fixed_micro_strength_Pa'][k] / 1e6)} \\\\")
    tex += ["\\bottomrule", "\\end{tabular}", "\\end{center}", ""]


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
    tex += next_tabular("lrrrlllll", "knob & value & $R$ & CPU s & $m_1$ & broken & fragments & max $|z|$ & $F(m)$")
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
    tex += next_tabular("rrllll", "$n$ & CPU s & s.e. $m_1$ & s.e. broken & s.e. fragments & s.e. dissipated")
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
            "reference's spread (Fig.~\\ref{fig:tradeoff}).", ""]
    tensile_section(a, md, tex)
    scan_section(a, md, tex, speed_en)
    resolution_section(a, md, tex, speed_en)
    tex += ["\\begin{figure}[htbp]\\centering",
            "\\includegraphics[width=\\textwidth]{fig12_tradeoff.pdf}",
            "\\caption{Speed against accuracy (\\texttt{make tradeoff}): (a) the elastic scene's plate-force error",
            "against cost per integrator and dt, the Pareto front ringed; (b) each setting's largest difference from",
            "the reference ensemble in standard errors against its cost; (c) the standard error of $m_1$ against the",
            "cost of $n$ realizations; (d) the calibration's tensile test: the larger relative error of $E$ and",
            "strength against its cost, per strain rate (mass scale 1) and per mass scale; (e), (f) the bootstrap",
            f"standard errors of $v_{{th}}$ and of $\\tau$ at {speed_en:g}~m/s against the cost of the scan with $n$",
            "realizations per speed.}\\label{fig:tradeoff}", "\\end{figure}", ""]
    t.write_text(args.markdown, "\n".join(md) + "\n")
    t.write_text(args.tex, "\n".join(tex) + "\n")


if __name__ == "__main__":
    main()
