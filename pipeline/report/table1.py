"""Table 1 from the study's own micro parameters, from the survey artifacts:

  table1.py --markdown table1.md --tex table1.tex survey/*.h5

One row per (beam law, (P5) strain term, Hertz between bonded spheres, strain rate): E (GPa), nu,
strength (MPa), failure strain (%), linearity = strength / (E x failure strain) (1: linear up to the
peak), broken beams at the peak (% of all), and the distance to the targets the survey recorded
(/targets: calibrate.toml [targets], SPEC §3) in units of their tolerances: the score is the root
mean square of the four (E, nu, strength, failure strain), at the slowest rate.
Errors are the least-squares standard errors of one bar (no bar-to-bar scatter).
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import texlib as t  # noqa: E402

# (row key, /targets attribute, scale to the row's unit, unit)
TARGET_KEYS = (("E", "youngs_modulus_Pa", 1e-9, "GPa"), ("nu", "poisson_ratio", 1.0, ""),
               ("strength", "strength_Pa", 1e-6, "MPa"), ("eps_f", "failure_strain", 100.0, "%"))
LAW_NAMES = {"euler_bernoulli": "frame element", "printed": "printed (P3)", "study_literal": "study\\_literal"}


def rows_of(path):
    a = t.Artifact(path, "fragsim.survey")
    law = a.attr("/", "bending_variant")
    term = a.attr("/", "strain_term")
    bonded = int(a.attr("/", "hertz_between_bonded"))
    n_beams = int(a.attr("/", "n_beams"))
    d = {k: a.dataset("rates/" + k) for k in ("strain_rate_1_s", "youngs_modulus_Pa", "youngs_modulus_se_Pa",
                                              "poisson_ratio", "poisson_ratio_se", "strength_Pa", "failure_strain",
                                              "linearity", "broken_beams_at_peak")}
    targets = tuple((key, a.attr("targets", name) * s, a.attr("targets", name.replace("_Pa", "") + "_tol" +
                                                               ("_Pa" if name.endswith("_Pa") else "")) * s)
                    for key, name, s, _ in TARGET_KEYS)
    micro = (a.attr("/", "beam_youngs_modulus_Pa") * 1e-9, a.attr("/", "beam_shear_modulus_Pa") * 1e-9,
             a.attr("/", "beam_diameter_m") * 1e3, a.attr("/", "strain_threshold_scale"),
             math.degrees(a.attr("/", "rotation_threshold_scale_rad")))
    out = []
    for k in range(len(d["strain_rate_1_s"])):
        out.append(dict(law=law, term=term, bonded=bonded, rate=float(d["strain_rate_1_s"][k]),
                        E=d["youngs_modulus_Pa"][k] * 1e-9, E_se=d["youngs_modulus_se_Pa"][k] * 1e-9,
                        nu=float(d["poisson_ratio"][k]), nu_se=float(d["poisson_ratio_se"][k]),
                        strength=d["strength_Pa"][k] * 1e-6, eps_f=d["failure_strain"][k] * 100.0,
                        linearity=float(d["linearity"][k]),
                        broken=100.0 * d["broken_beams_at_peak"][k] / n_beams,
                        n_particles=int(a.attr("/", "n_particles")), targets=targets, micro=micro))
    return out


def score(r):
    return math.sqrt(sum(((r[k] - v) / tol) ** 2 for k, v, tol in r["targets"]) / len(r["targets"]))


def main():
    args = t.parse_table_args(__doc__, "surveys")
    rows = [r for path in args.surveys for r in rows_of(path)]
    slowest = {}
    for r in rows:
        key = (r["law"], r["term"], r["bonded"])
        if key not in slowest or r["rate"] < slowest[key]["rate"]:
            slowest[key] = r
    ranked = sorted(slowest.values(), key=score)
    n_particles = rows[0]["n_particles"]
    for r in rows:
        if r["targets"] != rows[0]["targets"] or r["micro"] != rows[0]["micro"]:
            t.fail(f"the surveys differ in their micro parameters or targets ({r['law']}, {r['term']})")
    eb, gb, d_mm, eps0, theta0 = rows[0]["micro"]
    goals = ", ".join(f"{k} = {v:g} +- {tol:g}{(' ' + u) if u else ''}"
                      for (k, v, tol), (_, _, _, u) in zip(rows[0]["targets"], TARGET_KEYS))

    md = [f"Bar of {n_particles} spheres, micro parameters E_b = {eb:g} GPa, G_b = {gb:g} GPa, d = {d_mm:g} mm, "
          f"eps0 = {eps0:g}, theta0 = {theta0:g} deg, uncalibrated. Targets: {goals}. Score: rms distance "
          "to the four targets in units of their tolerances at the slowest rate (0 = all met).", "",
          "| beam law | (P5) strain term | Hertz bonded | rate (1/s) | E (GPa) | nu | strength (MPa) | "
          "failure strain (%) | linearity | broken at peak (%) | score |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    tex = ["% Table 1 from the study's micro parameters (pipeline/report/table1.py; do not edit).",
           "\\newcommand{\\fsTableOneTable}{%",
           "\\begin{tabular}{lllrrrrrrrr}", "\\toprule",
           "beam law & (P5) term & bonded & rate & $E$ (GPa) & $\\nu$ & $\\sigma_c$ (MPa) & "
           "$\\varepsilon_f$ (\\%) & lin. & broken (\\%) & score \\\\", "\\midrule"]
    for best in ranked:
        group = sorted((r for r in rows if (r["law"], r["term"], r["bonded"]) ==
                        (best["law"], best["term"], best["bonded"])), key=lambda r: -r["rate"])
        for r in group:
            s = f"{score(r):.2f}" if r is best else ""
            md.append(f"| {r['law']} | {r['term']} | {'on' if r['bonded'] else 'off'} | {r['rate']:g} | "
                      f"{r['E']:.2f} +- {r['E_se']:.2f} | {r['nu']:.3f} +- {r['nu_se']:.3f} | {r['strength']:.1f} | "
                      f"{r['eps_f']:.2f} | {r['linearity']:.2f} | {r['broken']:.1f} | {s} |")
            tex.append(f"{LAW_NAMES.get(r['law'], t.tex_text(r['law']))} & {r['term']} & "
                       f"{'on' if r['bonded'] else 'off'} & {r['rate']:g} & {r['E']:.2f} & {r['nu']:.3f} & "
                       f"{r['strength']:.1f} & {r['eps_f']:.2f} & {r['linearity']:.2f} & {r['broken']:.1f} & {s} \\\\")
    tex += ["\\bottomrule", "\\end{tabular}}", ""]
    best = ranked[0]
    md += ["", f"Closest to Table 1: {best['law']}, {best['term']}, bonded Hertz {'on' if best['bonded'] else 'off'} "
               f"(score {score(best):.2f})."]
    tex.append(f"\\newcommand{{\\fsTableOneBest}}{{{LAW_NAMES.get(best['law'], best['law'])}, {best['term']}, "
               f"bonded Hertz {'on' if best['bonded'] else 'off'}}}")
    tex.append(f"\\newcommand{{\\fsTableOneBars}}{{{n_particles}}}")
    for path, lines in ((args.markdown, md), (args.tex, tex)):
        t.write_text(path, "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
