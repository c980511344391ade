"""The report's parameter table (SPEC §3, the study's Table 1) read from the artifacts:

  params.py --out params.tex --calibration calibration.h5 --specimen specimen_sphere.h5
            --impact IMPACT [--fit FIT ...]

Beam values: calibrated from calibration.h5 /beams, initial (params/beams.toml as run) from
/beams_initial; spheres, contacts and plate from the impact's recorded parameters
(/provenance@params_toml); time steps from the impact and the calibration's last iteration; the
specimen's counts, size, solid fraction and mean beam length from specimen_sphere.h5; the Weibull
shape of every scan from its fit's chain (texlib.weibull_shape).

Writes macros \\fsPar<Name> (value in the table's unit) and \\fsParamsTable (a table float,
label tab:params).
"""
import math

import numpy as np

import texlib as t

GPA, MM, DEG = 1e-9, 1e3, 180.0 / math.pi


def main():
    def add(p):
        p.add_argument("--calibration", required=True)
        p.add_argument("--specimen", required=True, help="the impact specimen (specimen_sphere.h5)")
        p.add_argument("--impact", required=True, help="an impact artifact (its recorded parameters and dt)")
        p.add_argument("--fit", action="append", default=[], help="fit artifact of a scan (repeatable, first = main)")

    args = t.parse_args(__doc__, add)
    cal = t.Artifact(args.calibration, "fragsim.calibration")
    spec = t.Artifact(args.specimen, "fragsim.specimen")
    imp = t.Artifact(args.impact, "fragsim.impact")
    fits = [t.Artifact(f, "fragsim.fit") for f in args.fit]
    if t.text(spec.attr("/", "shape")) != "sphere":
        t.fail(f"{spec.path}: shape is '{spec.attr('/', 'shape')}', expected the impact sphere")

    m = t.Macros("fragsim parameter table (pipeline/report/params.py; do not edit). Names: docs/report.md.")
    rows = []  # (group, quantity, symbol, value, initial, unit, source)

    def row(group, quantity, symbol, name, value, unit, source, initial=None, formatted=False):
        v = value if formatted else t.plain(value) if not isinstance(value, float) or _is_round(value) else t.num(value)
        m.define("fsPar" + name, v)
        ini = ""
        if initial is not None:
            ini = t.plain(initial) if _is_round(initial) else t.num(initial)
            m.define("fsPar" + name + "Initial", ini)
        rows.append((group, quantity, symbol, f"\\fsPar{name}", f"\\fsPar{name}Initial" if initial is not None else "", unit, source))

    b, b0 = "beams", "beams_initial"
    row("beams", "Young's modulus", "$E_b$", "Eb", cal.attr(b, "youngs_modulus_Pa") * GPA, "GPa", "calibration",
        cal.attr(b0, "youngs_modulus_Pa") * GPA)
    row("beams", "shear modulus", "$G_b$", "Gb", cal.attr(b, "shear_modulus_Pa") * GPA, "GPa", "calibration",
        cal.attr(b0, "shear_modulus_Pa") * GPA)
    rest = spec.dataset("beams/rest_length_m")
    row("beams", "mean length", "$L$", "L", float(np.mean(rest)) * MM if rest.size else float("nan"), "mm", "specimen")
    row("beams", "diameter", "$d$", "BeamDiameter", cal.attr(b, "diameter_m") * MM, "mm", "calibration",
        cal.attr(b0, "diameter_m") * MM)
    row("beams", "strain threshold scale", "$\\varepsilon_0$", "EpsZero", cal.attr(b, "strain_threshold_scale"), "",
        "calibration", cal.attr(b0, "strain_threshold_scale"))
    row("beams", "bending threshold scale", "$\\theta_0$", "ThetaZero", cal.attr(b, "rotation_threshold_scale_rad") * DEG,
        "deg", "calibration", cal.attr(b0, "rotation_threshold_scale_rad") * DEG)
    shapes = [t.weibull_shape(f, args.root) for f in fits] or [float(cal.attr(b, "weibull_shape"))]
    m.define("fsParShapeCalibration", t.plain(float(cal.attr(b, "weibull_shape"))))
    row("beams", "Weibull shape" + ("s (scans)" if len(shapes) > 1 else ""), "$k$", "K",
        ", ".join(t.plain(k) for k in shapes), "", "fit chain" if fits else "calibration", formatted=True)
    row("beams", "beam law", "", "BendingVariant", t.tex_text(t.text(cal.attr(b, "bending_variant"))), "",
        "calibration", formatted=True)
    row("beams", "(P5) strain term", "", "StrainTerm", t.tex_text(t.text(cal.attr(b, "strain_term"))), "",
        "calibration", formatted=True)

    row("spheres", "Hertz modulus", "$E_p$", "Ep", imp.param("particles.spheres.hertz_modulus_Pa") * GPA, "GPa", "impact")
    row("spheres", "Poisson's ratio", "$\\nu_p$", "NuP", imp.param("particles.spheres.poisson_ratio"), "", "impact")
    row("spheres", "diameter", "$D_1$", "DOne", imp.param("particles.spheres.diameter_large_m") * MM, "mm", "impact")
    row("spheres", "diameter ratio", "$D_2/D_1$", "DRatio", imp.param("particles.spheres.diameter_ratio"), "", "impact")
    row("spheres", "density", "$\\rho$", "Rho", imp.param("particles.spheres.density_kg_m3"), "kg/m$^3$", "impact")
    row("plate", "Young's modulus", "$E_w$", "Ew", imp.param("particles.plate.youngs_modulus_Pa") * GPA, "GPa", "impact")
    row("plate", "Poisson's ratio", "$\\nu_w$", "NuW", imp.param("particles.plate.poisson_ratio"), "", "impact")
    row("contacts", "friction coefficient", "$\\mu$", "Mu", imp.param("particles.contacts.friction_coefficient"), "", "impact")
    law = imp.param("particles.contacts.damping_law")
    row("contacts", "damping law", "", "DampingLaw", t.tex_text(law), "", "impact", formatted=True)
    key, unit = ("viscous_{}_1_s", "s$^{-1}$") if law == "viscous" else ("tsuji_{}", "")
    row("contacts", "normal damping", "$\\gamma_n$", "GammaN", imp.param("particles.contacts." + key.format("normal")), unit,
        "impact")
    row("contacts", "tangential damping", "$\\gamma_t$", "GammaT",
        imp.param("particles.contacts." + key.format("tangential")), unit, "impact")
    row("contacts", "Hertz between bonded spheres", "", "HertzBonded",
        "yes" if imp.param("particles.contacts.hertz_between_bonded") else "no", "", "impact", formatted=True)

    row("system", "time step, impact", "$\\Delta t$", "Dt", imp.attr("/", "dt_s") * 1e9, "ns", "impact")
    row("system", "critical step, impact", "", "DtCritical", imp.attr("/", "dt_critical_s") * 1e9, "ns", "impact")
    row("system", "integrator, impact", "", "Integrator", t.tex_text(t.text(imp.attr("/", "integrator"))), "", "impact",
        formatted=True)
    dts = cal.dataset("iterations/dt_s")
    row("system", "time step, tensile test", "", "DtTensile", float(dts[-1]) * 1e9 if dts.size else float("nan"), "ns",
        "calibration")
    row("system", "spheres in the sphere", "$N_p$", "Np", int(spec.attr("/", "n_particles")), "", "specimen")
    row("system", "beams in the sphere", "$N_b$", "Nb", int(spec.attr("/", "n_beams")), "", "specimen")
    row("system", "beams per sphere", "", "BeamsPerParticle", spec.attr("/", "beams_per_particle"), "", "specimen")
    row("system", "solid fraction", "", "SolidFraction", spec.attr("/", "solid_fraction"), "", "specimen")
    row("system", "bulk density", "", "BulkDensity", spec.attr("/", "bulk_density_kg_m3"), "kg/m$^3$", "specimen")
    row("system", "sphere diameter", "$D$", "D", spec.attr("/", "shape_x_m") * MM, "mm", "specimen")
    bar = "\\ensuremath{" + "\\times".join(t.plain(cal.attr("/", f"bar_{c}_m") * MM) for c in "xyz") + "}"
    row("system", "tensile bar", "", "Bar", bar, "mm", "calibration", formatted=True)
    row("system", "spheres / beams in the bar", "", "BarCounts",
        f"{int(cal.attr('/', 'n_particles'))} / {int(cal.attr('/', 'n_beams'))}", "", "calibration", formatted=True)

    m.comment("The table: quantity, symbol, value (calibrated where calibrated), initial value, unit, source.")
    body = []
    group = None
    for g, q, s, v, ini, u, src in rows:
        if g != group:
            if group is not None:
                body.append("\\midrule")
            group = g
            first = g
        else:
            first = ""
        body.append(f"{first} & {q} & {s} & {v} & {ini} & {u} & {src} \\\\")
    src_note = (f"calibration: {t.tex_path(args.calibration)} (\\texttt{{/beams}}, initial: \\texttt{{/beams\\_initial}}); "
                f"specimen: {t.tex_path(args.specimen)}; impact: {t.tex_path(args.impact)} (recorded parameters)")
    m.raw("\\newcommand{\\fsParamsTable}{%")
    m.raw("\\begin{table}[tbp]\\centering\\small")
    m.raw("\\caption{Parameters of this run, read from the artifacts (the study's Table~1, SPEC~\\S3). "
          "\\emph{Initial}: the value before the calibration loop. Sources: " + src_note + ".}\\label{tab:params}")
    m.raw("\\begin{tabular}{lllrrll}\\toprule")
    m.raw("group & quantity & symbol & value & initial & unit & source \\\\ \\midrule")
    for line in body:
        m.raw(line)
    m.raw("\\bottomrule\\end{tabular}\\end{table}}")
    m.write(args.out)


def _is_round(x):
    """A value as typed (few digits: 6, 0.02, 1e-8) rather than computed (4345148947.9)."""
    if isinstance(x, bool) or isinstance(x, int):
        return True
    if not math.isfinite(x) or x == 0:
        return True
    r = repr(float(f"{x:.12g}"))
    digits = r.split("e")[0].replace("-", "").replace(".", "").strip("0")
    return len(digits) <= 4


if __name__ == "__main__":
    main()
