"""Shared by the report's macro scripts (docs/report.md): artifact access, the provenance chain,
number formatting, and writing a macro file atomically.

Every script is `NAME.py --out FILE.tex [options] ARTIFACT...`, runs under /usr/bin/python3
(Debian's h5py and numpy), reads artifacts only (docs/artifacts.md), and exits non-zero with a
message naming the file when one is unusable or a quantity is missing: a report must never quote
a number the artifacts do not hold. Numbers are formatted by pipeline/pylib/numfmt.py, the one
formatter of the report and the figures (its docstring states the rule). Artifacts of a schema the
stages declare (pipeline/pylib/artifact_schema.json) are read through it: a dataset or attribute
it does not declare, or other units, fail naming the file.
"""
import argparse
import math
import os
import re
import sys
import tomllib

import h5py

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "pylib"))
import numfmt  # noqa: E402
import schema  # noqa: E402

NA = numfmt.NA


def fail(message):
    sys.exit(f"{os.path.basename(sys.argv[0])}: error: {message}")


def parse_args(doc, add=None):
    """--out FILE and the script's own options (added by `add(parser)`); the docstring is the help."""
    parser = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True, help="macro file to write (.tex)")
    parser.add_argument("--root", default=".", help="folder that relative input paths in provenance are taken from (default: .)")
    if add:
        add(parser)
    return parser.parse_args()


def parse_table_args(doc, inputs):
    """--markdown FILE, --tex FILE and the inputs (one or more, named `inputs`): the table scripts'
    command line; the docstring is the help."""
    parser = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--markdown", required=True, help="Markdown table to write")
    parser.add_argument("--tex", required=True, help="LaTeX table to write")
    parser.add_argument(inputs, nargs="+")
    return parser.parse_args()


# ---- artifacts ---------------------------------------------------------------------------------

def text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


class Artifact:
    """One artifact, opened read-only and checked to be of `schema` (any schema when None)."""

    def __init__(self, path, schema=None):
        self.path = path
        try:
            self.file = h5py.File(path, "r")
        except (OSError, FileNotFoundError) as e:
            fail(f"{path}: cannot read as HDF5 ({e})")
        found = text(self.file.attrs.get("fragsim_schema", ""))
        if not found:
            fail(f"{path}: not a fragsim artifact (no @fragsim_schema)")
        if schema is not None and found != schema:
            fail(f"{path}: is a '{found}' artifact, expected '{schema}'")
        self.schema = found
        if "provenance" not in self.file:
            fail(f"{path}: no /provenance group (not written by a fragsim stage)")
        prov = self.file["provenance"].attrs
        for key in ("stage", "code_version", "params_toml", "inputs"):
            if key not in prov:
                fail(f"{path}: /provenance has no @{key} (incomplete provenance)")
        self.stage = text(prov["stage"])
        self.code_version = text(prov["code_version"])
        self.params_toml = text(prov["params_toml"])
        self.inputs = [tuple(line.split(None, 1)) for line in text(prov["inputs"]).splitlines() if line.strip()]
        self._params = None

    def params(self):
        """The recorded parameters (@params_toml, canonical TOML) as a flat {dotted key: value}."""
        if self._params is None:
            try:
                self._params = flatten(tomllib.loads(self.params_toml))
            except tomllib.TOMLDecodeError as e:
                fail(f"{self.path}: /provenance@params_toml does not parse ({e})")
        return self._params

    def param(self, key):
        p = self.params()
        if key not in p:
            fail(f"{self.path}: no parameter '{key}' in /provenance@params_toml")
        return p[key]

    def _declared(self, check):
        if schema.covered(self.schema):
            try:
                return check()
            except schema.SchemaError as e:
                fail(f"{self.path}: {e.args[0]}")
        return None

    def attr(self, obj, name):
        """Attribute `name` of group `obj` ("/" the root); fails naming the file when absent."""
        self._declared(lambda: schema.attribute(self.schema, obj, name))
        if obj != "/" and obj not in self.file:
            fail(f"{self.path}: no group '{obj}'")
        o = self.file[obj] if obj != "/" else self.file
        if name not in o.attrs:
            fail(f"{self.path}: no attribute '{name}' of '{obj}'")
        v = o.attrs[name]
        return text(v) if isinstance(v, (bytes, str)) else v.item() if hasattr(v, "item") else v

    def dataset(self, name):
        if name not in self.file:
            fail(f"{self.path}: no dataset '{name}'")
        value = self._declared(lambda: schema.read(self.file, self.schema, name))
        return self.file[name][()] if value is None else value

    def input_paths(self, root="."):
        return [resolve(p, root) for _, p in self.inputs]


def flatten(d, prefix=""):
    out = {}
    for k, v in d.items():
        key = prefix + k
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def resolve(recorded, root="."):
    return recorded if os.path.isabs(recorded) else os.path.normpath(os.path.join(root, recorded))


def chain(roots, root="."):
    """Every artifact upstream of `roots` (roots included), each once: {normalised path: Artifact},
    in depth-first order. The provenance checks themselves are fragsim-verify's."""
    seen = {}

    def visit(path):
        key = os.path.realpath(path)
        if key in seen:
            return
        if not os.path.exists(path):
            fail(f"{path}: missing (recorded as an input in the provenance chain)")
        a = Artifact(path)
        seen[key] = a
        for p in a.input_paths(root):
            visit(p)
        a.file.close()

    for r in roots:
        visit(r)
    return seen


def upstream(artifact, schema, root="."):
    """The first artifact of `schema` found depth-first upstream of `artifact` (itself excluded), or None."""
    for p in artifact.input_paths(root):
        if not os.path.exists(p):
            continue
        a = Artifact(p)
        if a.schema == schema:
            return a
        found = upstream(a, schema, root)
        if found:
            return found
    return None


# ---- numbers -----------------------------------------------------------------------------------

def num(value, se=None):
    """`value` to the precision of `se` (or 4 significant digits); n/a for None or non-finite."""
    return numfmt.tex_value(value, value, se)


def num_as(x, value, se):
    """`x` in the notation of (value, se): a standard error or interval beside its value."""
    return numfmt.tex_value(x, value, se)


def pm(value, se):
    """`value \\pm se` in math; the value alone when se is None or not positive."""
    return numfmt.tex_pm(value, se)


def fixed(value, decimals):
    """`value` with a fixed number of decimals (counts, percentages)."""
    if value is None or not math.isfinite(value):
        return NA
    s = f"{value:.{decimals}f}"
    return _math_minus(s[1:] if s.startswith("-") and not s.strip("-0.") else s)


def _math_minus(s):
    """A negative number in math mode, so that its sign is a minus, not a hyphen."""
    return f"\\ensuremath{{{s}}}" if s.startswith("-") else s


def plain(value):
    """A parameter as typed in its file: the shortest text that reads back (after rounding to 12
    significant digits, so that a unit conversion's last-bit noise does not show: 3, not
    3.0000000000000004), with an exponent as \\times10^{e}; booleans and strings as text."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return NA
        r = repr(float(f"{value:.12g}"))
        m = re.fullmatch(r"(-?[0-9.]+)e([+-]?)0*([0-9]+)", r)
        if m:
            mant = m.group(1)[:-2] if m.group(1).endswith(".0") else m.group(1)
            sign = "-" if m.group(2) == "-" else ""
            return f"\\ensuremath{{{mant}\\times10^{{{sign}{m.group(3)}}}}}"
        return _math_minus(r[:-2] if r.endswith(".0") else r)
    return tex_text(str(value))


def sig3(x):
    """3 significant digits in plain notation (1234.5 -> 1230, 0.01234 -> 0.0123), no exponent
    below 1e5 (times are never that precise)."""
    if x >= 1e5:
        return num(x)
    if x == 0:
        return "0"
    digits = 2 - math.floor(math.log10(abs(x)))
    if abs(round(x, digits)) >= 10 ** (3 - digits):  # 99.96 rounds up into the next decade
        digits -= 1
    return f"{round(x, digits):.{max(digits, 0)}f}"


def duration(seconds):
    """Wall or CPU time in a readable unit: s, min or h, 3 significant digits."""
    if seconds is None:
        return "not recorded"
    if seconds < 120:
        return f"{sig3(seconds)}\\,s"
    if seconds < 7200:
        return f"{sig3(seconds / 60)}\\,min"
    return f"{sig3(seconds / 3600)}\\,h"


def tex_text(s):
    """Text for LaTeX's text mode: underscores become spaces, specials escaped."""
    out = []
    for c in s:
        if c == "_":
            out.append(" ")
        elif c in "&%$#{}":
            out.append("\\" + c)
        elif c in "\\^~":
            out.append(" ")
        else:
            out.append(c)
    return "".join(out)


def tex_path(s):
    """A file name for text mode (underscores kept, as \\_)."""
    return "".join("\\_" if c == "_" else "\\" + c if c in "&%$#{}" else c for c in s)


# ---- the macro file ----------------------------------------------------------------------------

class Macros:
    """Collects `\\newcommand{\\name}{value}` lines; names are letters only and unique."""

    def __init__(self, header):
        self.lines = [f"% {line}" for line in header.splitlines()]
        self.names = set()

    def define(self, name, value):
        if not re.fullmatch(r"[A-Za-z]+", name):
            raise ValueError(f"macro name {name!r}: letters only")
        if name in self.names:
            raise ValueError(f"macro \\{name} defined twice")
        value = str(value)
        if value.count("{") != value.count("}"):
            raise ValueError(f"macro \\{name}: unbalanced braces in {value!r}")
        self.names.add(name)
        self.lines.append(f"\\newcommand{{\\{name}}}{{{value}}}")

    def raw(self, line):
        self.lines.append(line)

    def comment(self, line):
        self.lines.append(f"% {line}")

    def write(self, path):
        write_text(path, "\n".join(self.lines) + "\n")


def write_text(path, text):
    """Atomically: a temporary file in the target's folder, flushed, synced, renamed."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    tmp = f"{path}.tmp.{os.getpid()}"
    try:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def weibull_shape(fit, root="."):
    """The Weibull shape k of (P6) behind a fit artifact's scan: an impact's own parameter when its
    provenance records one (a key ending in `weibull_shape`), else the calibrated beams'
    (/beams@weibull_shape of the calibration the impact read). Fails when neither is found."""
    impact = upstream(fit, "fragsim.impact", root)
    if impact is None:
        fail(f"{fit.path}: no fragsim.impact artifact upstream (cannot tell its Weibull shape)")
    for key, value in sorted(impact.params().items()):  # the impact stage records cli.weibull_shape
        if key.endswith("weibull_shape") and isinstance(value, (int, float)) and value > 0:
            return float(value)
    cal = upstream(impact, "fragsim.calibration", root)
    if cal is None:
        fail(f"{impact.path}: no calibration upstream and no weibull_shape parameter")
    return float(cal.attr("beams", "weibull_shape"))
