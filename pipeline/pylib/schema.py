"""The artifacts' schemas as the C++ stages declare them (fragsim-schema --json, checked in as
artifact_schema.json beside this file; a ctest fails when it drifts from the code).

Readers name a dataset or attribute by its path in the schema, with the placeholders of
docs/artifacts.md standing for any name (`distributions/v<speed>/counts`), and get its units;
`read` checks the file's `units` against them, so a path or a unit the stages do not write fails
here, naming it, rather than reading the wrong thing.
"""
import json
import os
import re

_PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "artifact_schema.json")
_SCHEMAS = None


class SchemaError(KeyError):
    pass


def schemas():
    global _SCHEMAS
    if _SCHEMAS is None:
        with open(_PATH, encoding="utf-8") as f:
            _SCHEMAS = json.load(f)
    return _SCHEMAS


def covered(schema):
    """Whether `schema` (e.g. "fragsim.fit") is declared in the table."""
    return schema in schemas()


def _pattern(declared):
    parts = re.split(r"(<[^>]+>|NNNN)", declared)
    return re.compile("".join("[^/]+" if p.startswith("<") or p == "NNNN" else re.escape(p) for p in parts) + r"\Z")


def _find(entries, key, wanted):
    for e in entries:
        if e[key] == wanted:
            return e
    for e in entries:
        if _pattern(e[key]).match(wanted):
            return e
    return None


def dataset(schema, path):
    """The declared dataset at `path` ({"path", "type", "shape", "units", "doc"}); fails when none."""
    path = path.strip("/")
    e = _find(schemas()[schema]["datasets"], "path", path)
    if e is None:
        raise SchemaError(f"{schema}: no dataset '{path}' in its schema")
    return e


def units(schema, path):
    return dataset(schema, path)["units"]


def attribute(schema, obj, name):
    """The declared attribute `name` of group `obj` ("/" the root); fails when none."""
    obj = obj.strip("/") or "/"
    for e in schemas()[schema]["attributes"]:
        if (e["object"] == obj or _pattern(e["object"]).match(obj)) and (e["name"] == name or _pattern(e["name"]).match(name)):
            return e
    raise SchemaError(f"{schema}: no attribute '{name}' of '{obj}' in its schema")


def read(h5file, schema, path):
    """The dataset at `path` of an open h5py file, after checking it is declared and carries the
    declared units."""
    want = units(schema, path)
    ds = h5file[path]
    got = ds.attrs.get("units")
    got = got.decode() if isinstance(got, bytes) else got
    if got != want:
        raise SchemaError(f"{h5file.filename}: /{path.strip('/')} has units {got!r}, the schema {want!r}")
    return ds[()]


def attr(obj, schema, group, name):
    """Attribute `name` of the h5py object `obj` (at `group` in the schema), checked declared;
    strings decoded."""
    attribute(schema, group, name)
    v = obj.attrs[name]
    return v.decode() if isinstance(v, bytes) else v
