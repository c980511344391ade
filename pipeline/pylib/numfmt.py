"""The one number formatter of the figures and the report (docs/report.md).

The rule, for a value with a standard error `se`:
- with an uncertainty (se > 0 and finite): se to 2 significant digits, the value to the same
  decimal place;
- without one: 4 significant digits;
- when |value| is outside [1e-3, 1e5) (and not 0), value and se are scaled by the power of ten of
  the value, written (v ± se)×10^e;
- non-finite values and None are "n/a".
`tex_*` render it for LaTeX (a negative number in math mode, so that its sign is a minus),
`text_*` in plain Unicode for the figures and Markdown.
"""
import math

NA = "n/a"


def notation(value, se=None):
    """(exponent, decimals) of the rule above."""
    a = abs(value)
    exponent = int(math.floor(math.log10(a))) if a != 0.0 and (a < 1e-3 or a >= 1e5) else 0
    scale = 10.0 ** -exponent
    if se is not None and se > 0.0 and math.isfinite(se):
        decimals = max(0, 1 - int(math.floor(math.log10(se * scale))))
    else:
        v = a * scale
        decimals = 0 if v == 0.0 else max(0, 3 - int(math.floor(math.log10(v))))
    return exponent, min(decimals, 12)


def digits(x, exponent, decimals):
    """x / 10^exponent with `decimals` decimals, without a sign on zero."""
    s = f"{x * 10.0 ** -exponent:.{decimals}f}"
    if s.startswith("-") and not s.strip("-0."):
        s = s[1:]
    return s


def _finite(x):
    return x is not None and math.isfinite(x)


def _has_se(se):
    return se is not None and math.isfinite(se) and se > 0


def tex_value(x, value=None, se=None):
    """`x` in the notation of (value, se) (x's own, 4 significant digits, by default)."""
    if not _finite(x):
        return NA
    e, d = notation(x if value is None else value, se)
    s = digits(x, e, d)
    if e != 0:
        return f"\\ensuremath{{{s}\\times10^{{{e}}}}}"
    return f"\\ensuremath{{{s}}}" if s.startswith("-") else s


def _pm(value, se, single, both):
    if not _finite(value):
        return NA
    if not _has_se(se):
        return single(value)
    e, d = notation(value, se)
    return both(f"{digits(value, e, d)}", f"{digits(se, e, d)}", e)


def tex_pm(value, se):
    """`value \\pm se` in math; the value alone when se is None or not positive."""
    return _pm(value, se, tex_value, lambda v, s, e: f"\\ensuremath{{{v} \\pm {s}}}" if e == 0
               else f"\\ensuremath{{({v} \\pm {s})\\times10^{{{e}}}}}")


def text_value(x, value=None, se=None):
    """Plain text of tex_value."""
    if not _finite(x):
        return NA
    e, d = notation(x if value is None else value, se)
    s = digits(x, e, d)
    return s if e == 0 else f"{s}×10^{e}"


def text_pm(value, se):
    """Plain text of tex_pm: "v ± se", or "(v ± se)×10^e"."""
    return _pm(value, se, text_value, lambda v, s, e: f"{v} ± {s}" if e == 0 else f"({v} ± {s})×10^{e}")
