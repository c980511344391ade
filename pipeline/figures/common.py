"""Shared by the figure scripts (SPEC §5): command line, artifact access, saving, the fragment
colours and the small drawing and reading helpers more than one figure uses.

Every script is `figNN_name.py --out STEM INPUT...` and writes STEM.pdf and STEM.png; it reads
artifacts only (docs/artifacts.md) and fails with a message naming the file when one is unusable.
The helpers below read datasets and attributes through the schemas the stages declare
(pipeline/pylib/schema.py) and format "value ± se" with the report's formatter (numfmt.py).
"""
import argparse
import contextlib
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402  (re-exported for the scripts)
import numpy as np  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402
from matplotlib.colors import to_rgb  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "pylib"))
import numfmt  # noqa: E402
import schema  # noqa: E402

__all__ = [  # what the scripts import, by section below
    "parse_args", "open_artifact", "check_pair", "open_pair", "read_pair", "text_attr", "param", "save", "plt",
    "US", "MJ", "MM", "KN", "speed_label",
    "load_axis", "slab_half_width", "in_slab", "cut_coords",
    "TOP", "MORE", "SMALL", "small_limit", "fragment_colours", "fragment_legend",
    "discs", "letter", "panel_letter",
    "threshold", "speed_groups", "fit_group", "fmt_param",
]

# --- command line & artifacts ------------------------------------------------------------------


def parse_args(doc, inputs_help="input artifacts", count=None):
    """--out STEM and one or more inputs (exactly `count` when given); the module docstring is the
    help text."""
    parser = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True, help="output stem: writes STEM.pdf and STEM.png")
    parser.add_argument("inputs", nargs="+", help=inputs_help)
    args = parser.parse_args()
    if count is not None and len(args.inputs) != count:
        parser.error(f"expected {count} input(s), {inputs_help}; got {len(args.inputs)}")
    return args


def open_artifact(path, schema):
    """The HDF5 file at `path`, checked to hold `schema` (e.g. "fragsim.impact")."""
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        sys.exit(f"{path}: cannot read as HDF5 ({e})")
    found = f.attrs.get("fragsim_schema")
    if isinstance(found, bytes):
        found = found.decode()
    if found != schema:
        sys.exit(f"{path}: schema {found!r}, expected {schema!r}")
    return f


def check_pair(impact, frags, ipath, fpath):
    """Exit unless the fragments artifact `frags` was labelled from the impact `impact`
    (same speed and realization seed, as many spheres)."""
    for key in ("speed_m_s", "realization_seed"):
        if impact.attrs[key] != frags.attrs[key]:
            raise SystemExit(f"{fpath}: {key} {frags.attrs[key]} differs from {ipath}'s {impact.attrs[key]}")
    if len(frags["particles/fragment"]) != len(impact["particles/radius_m"]):
        raise SystemExit(f"{fpath}: not the fragments of {ipath} (sphere counts differ)")


@contextlib.contextmanager
def open_pair(ipath, fpath):
    """`with open_pair(IMPACT, FRAGMENTS) as (f, g)`: both artifacts, checked to belong together."""
    with open_artifact(ipath, "fragsim.impact") as f, open_artifact(fpath, "fragsim.fragments") as g:
        check_pair(f, g, ipath, fpath)
        yield f, g


def read_pair(f, g):
    """What the 3D views read of an impact and its fragments: the impact's attributes, initial
    positions, radii, masses and beam ends; each sphere's fragment, the fragments' sphere counts
    and mass fractions, and their number."""
    def imp(path):
        return schema.read(f, "fragsim.impact", path)

    def frag(path):
        return schema.read(g, "fragsim.fragments", path)

    return (dict(f.attrs), imp("initial/position_m"), imp("particles/radius_m"), imp("particles/mass_kg"),
            imp("beams/end_i").astype(np.int64), imp("beams/end_j").astype(np.int64),
            frag("particles/fragment").astype(np.int64), frag("fragments/particles"),
            frag("fragments/mass_fraction"), int(schema.attr(g, "fragsim.fragments", "/", "n_fragments")))


def text_attr(obj, name):
    """A string attribute, decoded when h5py gives bytes."""
    v = obj.attrs[name]
    return v.decode() if isinstance(v, bytes) else str(v)


def param(params_toml, key):
    """Value of `key = value` in a provenance's canonical parameter text (None if absent)."""
    m = re.search(r"^" + re.escape(key) + r"\s*=\s*(\S+)\s*$", params_toml, re.M)
    return float(m.group(1)) if m else None


def save(fig, stem):
    """STEM.pdf and STEM.png (150 dpi), without creation dates (same input, same bytes)."""
    fig.savefig(stem + ".pdf", metadata={"CreationDate": None, "ModDate": None})
    fig.savefig(stem + ".png", dpi=150, metadata={"Software": None})


# --- units -------------------------------------------------------------------------------------

US, MJ, MM, KN = 1e6, 1e3, 1e3, 1e-3  # s -> µs, J -> mJ, m -> mm, N -> kN


def speed_label(v):
    """An impact speed as the figures name it: "v = 200 m/s"."""
    return f"v = {v:g} m/s"


# --- specimen geometry: the load axis and slabs through it -------------------------------------


def load_axis(x0, mass):
    """The centre of mass of the positions x0 (N, 3); the load axis is the vertical through it."""
    return (mass[:, None] * x0).sum(axis=0) / mass.sum()


def slab_half_width(radius, diameters):
    """Half the thickness (m) of a slab `diameters` mean sphere diameters thick."""
    return 0.5 * diameters * (2.0 * radius.mean())


def in_slab(points, centre, half, axis=1):
    """Mask of the points (K, 3) within `half` of the vertical plane through `centre` normal to
    `axis` (1: the x–z cut, seen along y; 0: the y–z cut)."""
    return np.abs(points[:, axis] - centre[axis]) <= half


def cut_coords(points, centre, plate_z, axis=0):
    """(K, 2) in mm: distance from the load axis along `axis` (0: x, 1: y), height above the plate."""
    return np.column_stack([(points[:, axis] - centre[axis]) * MM, (points[:, 2] - plate_z) * MM])


# --- fragment colours (figs 6, 7, 8: the same colour for the same fragment rank) ----------------
# The nine largest fragments distinct (tab10 without its grey), further fragments with >= n_small
# spheres cycled through Set3 (without its grey and its pale yellow), the rest grey.

TOP = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#bcbd22", "#17becf"]
MORE = ["#8dd3c7", "#bebada", "#fb8072", "#80b1d3", "#fdb462", "#b3de69", "#fccde5", "#bc80bd",
        "#ccebc5", "#ffed6f"]
SMALL = "#cfcfcf"


def small_limit(n_particles):
    """n_small = max(3, N/2000): fragments of fewer spheres than this are drawn grey."""
    return max(3, int(np.ceil(n_particles / 2000.0)))


def fragment_colours(counts, n_particles):
    """RGB (F, 3) per fragment row (fragment 0 the largest) from its sphere counts."""
    counts = np.asarray(counts)
    cols = np.tile(np.array(to_rgb(SMALL)), (len(counts), 1))
    for f in np.flatnonzero(counts >= small_limit(n_particles)):
        cols[f] = to_rgb(TOP[f]) if f < len(TOP) else to_rgb(MORE[(f - len(TOP)) % len(MORE)])
    return cols


def fragment_legend(counts, fractions, n_particles, n_show=len(TOP), singletons=True):
    """Legend handles: the largest fragments with mass % and sphere counts, then the cycled and
    the grey class where present; `singletons`: the grey class includes single spheres (say so
    where spheres are drawn, not where beams are)."""
    cols = fragment_colours(counts, n_particles)
    ns = small_limit(n_particles)
    h = [Patch(fc=cols[f], ec="none", label=f"{f + 1}: {100 * fractions[f]:.3g} % ({counts[f]})")
         for f in range(min(n_show, len(counts))) if counts[f] >= ns]
    if len(counts) > len(TOP) and (counts[len(TOP):] >= ns).any():
        h.append(Patch(fc=MORE[0], ec="none", label=f"further fragments ≥ {ns} spheres (cycled)"))
    if (counts < ns).any():
        h.append(Patch(fc=SMALL, ec="none",
                       label=f"fragments < {ns} spheres" + (", singletons" if singletons else "")))
    return h


# --- drawing helpers ---------------------------------------------------------------------------


def discs(ax, xy, diameter, facecolors, edgecolors="none", lw=None, zorder=1):
    """Circles of true size (data units) centred at xy (K, 2), rasterized in the PDF."""
    ec = EllipseCollection(diameter, diameter, np.zeros(len(diameter)), units="xy", offsets=xy,
                           offset_transform=ax.transData, facecolors=facecolors, edgecolors=edgecolors,
                           linewidths=lw, zorder=zorder)
    ec.set_rasterized(True)
    ax.add_collection(ec)
    return ec


def letter(k):
    """The panel letter of panel k (0: "(a)")."""
    return f"({chr(97 + k)})"


def panel_letter(ax, k, y=1.015):
    """Bold panel letter at the upper left, just above the axes."""
    ax.text(0.0, y, letter(k), transform=ax.transAxes, va="bottom", fontweight="bold")


# --- fit attribute access (fragsim.fit) --------------------------------------------------------


def threshold(f, rule=None):
    """/threshold/<rule> of a fit artifact as a dict (rule None: the quoted one, /threshold@rule)."""
    if rule is None:
        rule = str(schema.attr(f["threshold"], "fragsim.fit", "threshold", "rule"))
    g = f["threshold"][rule]

    def a(name):
        return schema.attr(g, "fragsim.fit", f"threshold/{rule}", name)

    return {"rule": rule, "status": str(a("status")), "speed": float(a("speed_m_s")), "boot": bool(int(a("bootstrapped"))),
            "lo": float(a("boot_lo_m_s")), "hi": float(a("boot_hi_m_s")), "valid": int(a("boot_valid")),
            "resamples": int(a("boot_resamples"))}


def speed_groups(f):
    """The /distributions/v<speed> groups of a fit artifact, in ascending speed."""
    groups = [g for name, g in f["distributions"].items() if name.startswith("v") and hasattr(g, "keys")]
    return sorted(groups, key=lambda g: float(schema.attr(g, "fragsim.fit", "distributions/v<speed>", "speed_m_s")))


def fit_group(g):
    """One fit group (/distributions/v<speed>/<fit>): status, note, range, objective, dof,
    n_points and params {name: {value, se, boot, lo, hi}}."""
    where = re.sub(r"^/?distributions/v[^/]+/", "distributions/v<speed>/", g.name.lstrip("/"))

    def a(name):
        return schema.attr(g, "fragsim.fit", where, name)

    names = [p for p in str(a("parameters")).split(",") if p]
    params = {p: {"value": float(a(p)), "se": float(a(p + "_se")), "boot": bool(int(a(p + "_bootstrapped"))),
                  "lo": float(a(p + "_boot_lo")), "hi": float(a(p + "_boot_hi"))} for p in names}
    return {"status": str(a("status")), "note": str(a("note")), "lo": float(a("range_lo")), "hi": float(a("range_hi")),
            "objective": float(a("objective")), "dof": int(a("dof")), "n_points": int(a("n_points")), "params": params}


def fmt_param(p):
    """A fit_group parameter as "value ± se" by the report's formatter (numfmt.text_pm), and its
    bootstrap interval " [lo, hi]" in the same notation when it was bootstrapped."""
    v, se = p["value"], p["se"]
    s = numfmt.text_pm(v, se)
    if p["boot"]:
        s += f" [{numfmt.text_value(p['lo'], v, se)}, {numfmt.text_value(p['hi'], v, se)}]"
    return s
