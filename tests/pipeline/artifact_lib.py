"""Shared helpers of the artifact checks (artifact_checks.py, specimen_checks.py, checks/*.py, the
fuzz suite): the ok/FAIL check lines, the content hash recomputed from docs/artifacts.md section 5,
the expected parameters, and the generic checks every artifact passes."""
import datetime
import hashlib
import os
import re
import struct
import sys
import tomllib

import h5py
import numpy as np

FAILED = []


def check(ok, what):
    print(("  ok: " if ok else "  FAIL: ") + what, flush=True)
    if not ok:
        FAILED.append(what)
    return ok


def done():
    if FAILED:
        print(f"  {len(FAILED)} check(s) failed")
        sys.exit(1)
    sys.exit(0)


# ---------------------------------------------------------------------------------------------
# Content hash, docs/artifacts.md section 5.

TYPE_NAMES = {np.dtype('<f8'): 'float64', np.dtype('<i8'): 'int64', np.dtype('<i4'): 'int32',
              np.dtype('|u1'): 'uint8', np.dtype('<u8'): 'uint64'}


def _le(dt):
    dt = np.dtype(dt)
    return dt if dt.byteorder == '|' else dt.newbyteorder('<')


def content_hash(path):
    h = hashlib.sha256()

    def field(b):
        if isinstance(b, str):
            b = b.encode()
        h.update(struct.pack('<Q', len(b)))
        h.update(b)

    def numeric(dt, shape, data):
        dt = _le(dt)
        field(TYPE_NAMES[dt])
        field(np.asarray(shape, dtype='<u8').tobytes())
        field(np.ascontiguousarray(data, dtype=dt).tobytes())

    def attributes(obj, path):
        for name in sorted(obj.attrs.keys(), key=lambda s: s.encode()):
            if path == '/provenance' and name in ('created_utc', 'content_hash'):
                continue
            field('attribute')
            field(name)
            aid = obj.attrs.get_id(name)
            if h5py.check_string_dtype(aid.dtype) is not None:
                v = obj.attrs[name]
                field('string')
                field(v if isinstance(v, str) else v.decode())
            else:
                numeric(aid.dtype, aid.shape, obj.attrs[name])

    def visit(obj, path):
        if isinstance(obj, h5py.Group):
            field('group')
            field(path)
            attributes(obj, path)
            for name in sorted(obj.keys(), key=lambda s: s.encode()):
                visit(obj[name], ('/' if path == '/' else path + '/') + name)
        else:
            field('dataset')
            field(path)
            numeric(obj.dtype, obj.shape, obj[()])
            attributes(obj, path)

    field('fragsim-content-hash-v1')
    with h5py.File(path, 'r') as f:
        visit(f, '/')
    return h.hexdigest()


# ---------------------------------------------------------------------------------------------
# Parameters: what the stage should have recorded, from the source files.

def flatten(table, prefix=''):
    out = {}
    for k, v in table.items():
        key = f'{prefix}.{k}' if prefix else k
        if isinstance(v, dict):
            out.update(flatten(v, key))
        else:
            out[key] = v
    return out


def expected_params(src, base_names, scale_file, scope):
    """Base files params/<name>.toml as sections, scale overrides applied, keys under scope."""
    flat = {}
    for name in base_names:
        with open(os.path.join(src, 'params', name + '.toml'), 'rb') as f:
            flat.update(flatten(tomllib.load(f), name))
    with open(scale_file, 'rb') as f:
        for key, value in flatten(tomllib.load(f)).items():
            if key.split('.')[0] in base_names:
                assert key in flat, f'scale key {key} overrides nothing'
                flat[key] = value
    return {k: v for k, v in flat.items() if any(k == s or k.startswith(s + '.') for s in scope)}


# ---------------------------------------------------------------------------------------------
# Generic artifact checks (docs/artifacts.md sections 1, 2, 5, 7).

HEX64 = re.compile(r'^[0-9a-f]{64}$')
ALLOWED_UNITS = {'m', 'kg', 's', 'rad', 'Pa', 'N', 'J', 'm/s', 'rad/s', 'm/s^2', 'kg/m^3', 'N*m', '1'}
SUFFIX_UNITS = [('_m_s2', 'm/s^2'), ('_m_s', 'm/s'), ('_rad_s', 'rad/s'), ('_kg_m3', 'kg/m^3'),
                ('_N_m', 'N*m'), ('_m', 'm'), ('_kg', 'kg'), ('_s', 's'), ('_rad', 'rad'),
                ('_Pa', 'Pa'), ('_N', 'N'), ('_J', 'J')]


def unit_from_name(name):
    for suffix, unit in SUFFIX_UNITS:
        if name.endswith(suffix):
            return unit
    return '1'


def datasets(f):
    out = []
    f.visititems(lambda n, o: out.append(n) if isinstance(o, h5py.Dataset) else None)
    return sorted(out)


def schema_versions():
    """{schema name: version} as the stages write them: the kXSchema / kXVersion pairs of
    src/fragsim/stagelib/*.hpp beside this checker, so that a version bump needs no edit here."""
    import glob
    import re
    out = {}
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'src', 'fragsim', 'stagelib')
    for header in glob.glob(os.path.join(root, '*.hpp')):
        text = open(header).read()
        names = dict(re.findall(r'k(\w+)Schema = "([\w.]+)"', text))
        for key, version in re.findall(r'k(\w+)Version = (\d+)', text):
            if key in names:
                out[names[key]] = int(version)
    return out


def check_generic(path, schema, stage, documented_units=None, documented=True):
    """Schema (and its version), provenance, units, dtypes, finiteness, stored content hash, XDMF sidecar."""
    name = os.path.basename(path)
    with h5py.File(path, 'r') as f:
        check(f.attrs.get('fragsim_schema') == schema,
              f'{name}: @fragsim_schema = {f.attrs.get("fragsim_schema")!r} (want {schema!r})')
        version = schema_versions().get(schema)
        check(f.attrs.get('fragsim_schema_version') == version,
              f'{name}: @fragsim_schema_version = {f.attrs.get("fragsim_schema_version")} (want {version})')
        check('provenance' in f, f'{name}: /provenance group present')
        p = f['provenance'].attrs if 'provenance' in f else {}
        missing = [a for a in ('stage', 'params_toml', 'params_hash', 'inputs', 'code_version',
                               'created_utc', 'content_hash') if a not in p]
        check(not missing, f'{name}: provenance attributes present (missing: {missing})')
        if missing:
            return
        check(p['stage'] == stage, f'{name}: @stage = {p["stage"]!r}')
        ptoml = p['params_toml']
        check(len(ptoml) > 0, f'{name}: @params_toml non-empty ({len(ptoml.splitlines())} lines)')
        check(p['params_hash'] == hashlib.sha256(ptoml.encode()).hexdigest(),
              f'{name}: @params_hash = SHA-256(params_toml)')
        cv = p['code_version']
        check(len(cv) > 0, f'{name}: @code_version = {cv!r}')
        created = p['created_utc']
        try:
            t = datetime.datetime.strptime(created, '%Y-%m-%dT%H:%M:%SZ').replace(
                tzinfo=datetime.timezone.utc)
            age = (datetime.datetime.now(datetime.timezone.utc) - t).total_seconds()
            check(-120 < age < 3600, f'{name}: @created_utc = {created} ({age:.0f} s ago)')
        except ValueError:
            check(False, f'{name}: @created_utc = {created!r} is not ISO 8601 UTC')
        check('seeds' in f['provenance'], f'{name}: /provenance/seeds present')
        stored = p['content_hash']
        check(bool(HEX64.match(stored)), f'{name}: @content_hash is 64 lowercase hex digits')

        names = datasets(f)
        check(len(names) > 0, f'{name}: {len(names)} datasets')
        bad_units, bad_types, bad_rank, nonfinite, undocumented = [], [], [], [], []
        for d in names:
            ds = f[d]
            u = ds.attrs.get('units')
            if not isinstance(u, str) or u not in ALLOWED_UNITS or u != unit_from_name(d.split('/')[-1]):
                bad_units.append(f'{d}={u!r}')
            if documented_units is not None and documented_units.get(d) != u:
                undocumented.append(f'{d}={u!r} (docs: {documented_units.get(d)!r})')
            if _le(ds.dtype) not in (np.dtype('<f8'), np.dtype('<i8'), np.dtype('<i4'), np.dtype('|u1')):
                bad_types.append(f'{d}:{ds.dtype}')
            if ds.ndim not in (1, 2):
                bad_rank.append(d)
            if ds.dtype.kind == 'f' and not np.all(np.isfinite(ds[()])):
                nonfinite.append(d)
        check(not bad_units, f'{name}: every dataset has a units attribute matching its name '
                             f'(bad: {bad_units})')
        if documented_units is not None:
            check(sorted(documented_units) == names,
                  f'{name}: datasets are exactly those of ' +
                  ('docs/artifacts.md ' if documented else 'the writer (schema not in docs/artifacts.md) ') +
                  f'(extra {sorted(set(names) - set(documented_units))}, '
                  f'missing {sorted(set(documented_units) - set(names))})')
            check(not undocumented, f'{name}: units as ' + ('documented' if documented else 'written') +
                  f' (bad: {undocumented})')
        check(not bad_types, f'{name}: dataset types float64/int64/int32/uint8 (bad: {bad_types})')
        check(not bad_rank, f'{name}: datasets are 1-D or 2-D (bad: {bad_rank})')
        check(not nonfinite, f'{name}: no non-finite values (bad: {nonfinite})')
        shapes = {d: f[d].shape for d in names}
        dtypes = {d: f[d].dtype for d in names}
    recomputed = content_hash(path)
    check(recomputed == stored, f'{name}: stored content hash {stored[:12]}... == recomputed '
                                f'(docs section 5) {recomputed[:12]}...')
    check_xdmf(path, shapes, dtypes)


def check_xdmf(path, shapes=None, dtypes=None):
    """The artifact's sidecar against every HDF5 file it references (check_xdmf.py): each
    dataset exists with the stated dimensions and type (`shapes`, `dtypes`: unused, kept for the
    callers; the files themselves are read)."""
    if os.path.dirname(os.path.abspath(__file__)) not in sys.path:
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import check_xdmf
    name = os.path.basename(path)
    sidecar = os.path.splitext(path)[0] + '.xmf'
    if not check(os.path.isfile(sidecar), f'{name}: XDMF sidecar {os.path.basename(sidecar)} exists'):
        return
    n, referenced, problems = check_xdmf.check_sidecar(sidecar)
    files = {k: sorted(set(v)) for k, v in referenced.items()}
    check(n > 0 and not problems,
          f'{name}: sidecar references {n} existing datasets with matching shapes and types '
          f'({files}; problems: {problems})')


def read_params(f):
    return flatten(tomllib.loads(f['provenance'].attrs['params_toml']))


def check_params(name, recorded, expected, text):
    check(recorded == expected,
          f'{name}: @params_toml holds exactly the stage\'s keys with the source values + scale '
          f'({len(recorded)} keys; differ: '
          f'{sorted(k for k in set(recorded) | set(expected) if recorded.get(k) != expected.get(k))})')
    keys = [line.split('=')[0].strip() for line in text.splitlines() if line.strip()]
    check(keys == sorted(keys) and len(keys) == len(recorded),
          f'{name}: @params_toml is canonical: one line per key, sorted')


def all_items(f):
    """{object path: (kind, value bytes or text)} for every dataset and attribute."""
    out = {}

    def add(n, o):
        if isinstance(o, h5py.Dataset):
            out['D ' + n] = (str(o.dtype), o.shape, o[()].tobytes())
        for an in o.attrs:
            v = o.attrs[an]
            out[f'A {n}@{an}'] = v if isinstance(v, str) else (str(np.asarray(v).dtype), np.asarray(v).tobytes())
    for an in f.attrs:
        v = f.attrs[an]
        out[f'A /@{an}'] = v if isinstance(v, str) else (str(np.asarray(v).dtype), np.asarray(v).tobytes())
    f.visititems(add)
    return out
