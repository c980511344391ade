"""pipeline/pylib: the schema JSON read by the Python readers, and the one number formatter.

    test_pylib.py SOURCE_ROOT
"""
import os
import sys
import tempfile

import h5py
import numpy as np

root = sys.argv[1]
sys.path.insert(0, os.path.join(root, "pipeline", "pylib"))
sys.path.insert(0, os.path.join(root, "pipeline", "report"))
import numfmt  # noqa: E402
import schema  # noqa: E402
import texlib  # noqa: E402

fails = 0


def check(ok, what):
    global fails
    print(("ok: " if ok else "FAIL: ") + what)
    fails += not ok


# the schema table: exact paths, placeholders, attributes
check(schema.covered("fragsim.fit") and schema.covered("fragsim.impact") and schema.covered("fragsim.fragments"),
      "the fit, impact and fragments schemas are declared")
check(schema.units("fragsim.fit", "regimes/speed_m_s") == "m/s", "units of /regimes/speed_m_s")
check(schema.units("fragsim.fit", "/distributions/v92.5/counts") == "1", "a placeholder path: v<speed>")
check(schema.units("fragsim.impact", "snapshots/0003/acceleration_m_s2") == "m/s^2", "a placeholder path: NNNN")
check(schema.attribute("fragsim.fit", "distributions/v120/two_part", "tau_boot_se")["type"] == "float64",
      "a parameter's attribute <p>_boot_se")
for bad in (lambda: schema.units("fragsim.fit", "regimes/speed"), lambda: schema.attribute("fragsim.fit", "/", "nope")):
    try:
        bad()
        check(False, "an undeclared field is refused")
    except schema.SchemaError:
        check(True, "an undeclared field is refused")

# texlib reads through the schema: declared units pass, other units or undeclared fields fail
with tempfile.TemporaryDirectory() as d:
    path = os.path.join(d, "fit.h5")
    with h5py.File(path, "w") as f:
        f.attrs["fragsim_schema"] = "fragsim.fit"
        p = f.create_group("provenance")
        for k in ("stage", "code_version", "params_toml", "inputs"):
            p.attrs[k] = ""
        f.create_dataset("regimes/speed_m_s", data=np.array([100.0, 150.0])).attrs["units"] = "m/s"
        f.create_dataset("regimes/largest_mean", data=np.array([1.0, 0.5])).attrs["units"] = "m"
        f.attrs["n_particles"] = 1000
        f.attrs["undeclared"] = 1
    a = texlib.Artifact(path, "fragsim.fit")
    check(list(a.dataset("regimes/speed_m_s")) == [100.0, 150.0], "a declared dataset reads")
    check(a.attr("/", "n_particles") == 1000, "a declared attribute reads")
    for what, bad in (("other units", lambda: a.dataset("regimes/largest_mean")),
                      ("an undeclared attribute", lambda: a.attr("/", "undeclared"))):
        try:
            bad()
            check(False, f"{what} fail")
        except SystemExit as e:
            check("schema" in str(e), f"{what} fail naming the schema ({e})")

# the formatter: one rule for the report and the figures
cases = [((0.51234, 0.0123), "0.512 ± 0.012", r"\ensuremath{0.512 \pm 0.012}"),
         ((123456.0, 789.0), "(1.2346 ± 0.0079)×10^5", r"\ensuremath{(1.2346 \pm 0.0079)\times10^{5}}"),
         ((0.5, None), "0.5000", "0.5000"),
         ((0.5, 0.0), "0.5000", "0.5000"),
         ((-2.0e-4, None), "-2.000×10^-4", r"\ensuremath{-2.000\times10^{-4}}"),
         ((float("nan"), 0.1), "n/a", "n/a")]
for (v, se), text, tex in cases:
    check(numfmt.text_pm(v, se) == text, f"text_pm{(v, se)} = {numfmt.text_pm(v, se)!r} (want {text!r})")
    check(numfmt.tex_pm(v, se) == tex, f"tex_pm{(v, se)} = {numfmt.tex_pm(v, se)!r} (want {tex!r})")
check(texlib.num(-0.25) == r"\ensuremath{-0.2500}", "texlib.num is numfmt's")
sys.exit(1 if fails else 0)
