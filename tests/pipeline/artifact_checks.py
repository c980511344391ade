#!/usr/bin/python3
"""Checks of fragsim artifacts for the pipeline tests (tests/pipeline/*.sh).

Run with /usr/bin/python3 (Debian's h5py and numpy). Every check prints one line, "ok:" or
"FAIL:", with the measured value; the exit status is 1 when any check failed, 2 on misuse.

  artifact_checks.py agglomerate FILE --shape S --src SRC --scale SCALE_TOML
  artifact_checks.py specimen FILE --agglomerate AGG --shape S --src SRC --scale SCALE_TOML
  artifact_checks.py valid FILE...               schema, units, stored hash == recomputed hash
  artifact_checks.py same A B [--created-differs]  same data, attributes and content hash
  artifact_checks.py differ A B [--dataset DS] [--same DS...]   DS (positions), hashes, seeds differ
  artifact_checks.py inputs SPEC AGG             SPEC records AGG's content hash as its input
  artifact_checks.py hash FILE                   prints the recomputed content hash
  artifact_checks.py attr FILE OBJECT NAME       prints an attribute

The content hash is recomputed here from the text of docs/artifacts.md section 5, independently
of the C++ implementation, so "stored == recomputed" checks the writer against the contract.
"""
import argparse
import datetime
import hashlib
import math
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
    """The artifact's sidecar against every HDF5 file it references (check_xdmf.py, issue 15): each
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


# ---------------------------------------------------------------------------------------------
# The agglomerate (pack) and specimen (bond) artifacts.

AGGLOMERATE_UNITS = {'particles/id': '1', 'particles/position_m': 'm', 'particles/orientation': '1',
                     'particles/radius_m': 'm', 'particles/mass_kg': 'kg'}
SPECIMEN_UNITS = dict(AGGLOMERATE_UNITS, **{
    'beams/end_i': '1', 'beams/end_j': '1', 'beams/rest_length_m': 'm', 'beams/rest_frame_i': '1',
    'beams/rest_frame_j': '1', 'beams/strain_threshold': '1', 'beams/rotation_threshold_rad': 'rad',
    'beams/intact': '1', 'beams/midpoint_m': 'm'})


def check_particles(name, f, prm):
    ids = f['particles/id'][()]
    x = f['particles/position_m'][()]
    q = f['particles/orientation'][()]
    r = f['particles/radius_m'][()]
    m = f['particles/mass_kg'][()]
    n = len(ids)
    check(x.shape == (n, 3) and q.shape == (n, 4) and r.shape == (n,) and m.shape == (n,),
          f'{name}: particle datasets have {n} rows (position (N,3), orientation (N,4))')
    check(len(np.unique(ids)) == n, f'{name}: particle ids unique')
    d1 = prm['particles.spheres.diameter_large_m']
    d2 = d1 * prm['particles.spheres.diameter_ratio']
    big = np.isclose(r, d1 / 2, rtol=1e-14, atol=0)
    small = np.isclose(r, d2 / 2, rtol=1e-14, atol=0)
    check(bool(np.all(big | small)), f'{name}: every radius is D1/2 or D2/2 ({d1 / 2:g}, {d2 / 2:g} m)')
    frac = big.mean() if n else 0
    # Each sphere is D1 or D2 with probability 1/2: the D1 fraction is binomial; 4 sigma.
    sigma = 0.5 / math.sqrt(max(n, 1))
    check(abs(frac - 0.5) < 4 * sigma, f'{name}: D1 fraction {frac:.3f} within 4 sigma ({4 * sigma:.3f}) of 1/2')
    rho = prm['particles.spheres.density_kg_m3']
    mass_err = np.max(np.abs(m / (rho * 4 / 3 * np.pi * r ** 3) - 1)) if n else 0
    check(mass_err < 1e-12, f'{name}: mass = rho 4/3 pi r^3 (max rel. error {mass_err:.1e})')
    qn = np.max(np.abs(np.linalg.norm(q, axis=1) - 1)) if n else 0
    check(qn < 1e-12, f'{name}: orientations are unit quaternions (max |1-|q|| {qn:.1e})')
    return ids, x, r, m, d1


def cmd_agglomerate(a):
    check_generic(a.file, 'fragsim.agglomerate', 'pack', AGGLOMERATE_UNITS, documented=False)
    name = os.path.basename(a.file)
    with h5py.File(a.file, 'r') as f:
        shape = f.attrs.get('shape')
        check(shape == a.shape, f'{name}: @shape {shape!r} == {a.shape!r} (the specimen it was packed for)')
        text = f['provenance'].attrs['params_toml']
        prm = read_params(f)
        exp = expected_params(a.src, ['particles', 'packing'], a.scale,
                              ['particles', 'packing.gas', 'packing.compaction', f'packing.{a.shape}'])
        check_params(name, prm, exp, text)
        check(f['provenance'].attrs['inputs'] == '', f'{name}: @inputs empty (pack reads no artifact)')
        seeds = dict(f['provenance/seeds'].attrs)
        want = exp[f'packing.{a.shape}.seed']
        check(seeds == {'packing': want}, f'{name}: seeds {seeds} == {{packing: {want}}}')
        ids, x, r, m, d1 = check_particles(name, f, prm)
        n = len(ids)
        count = exp[f'packing.{a.shape}.count']
        check(n == count and f.attrs['n_particles'] == n,
              f'{name}: {n} particles == packing.{a.shape}.count {count} == @n_particles {f.attrs["n_particles"]}')
        check(f.attrs['compaction_acceleration_m_s2'] == exp['packing.compaction.acceleration_m_s2'],
              f'{name}: @compaction_acceleration_m_s2 {f.attrs["compaction_acceleration_m_s2"]:g} == params')
        core = exp['packing.compaction.core_radius_diameters'] * exp['particles.spheres.diameter_large_m']
        check(abs(f.attrs['compaction_core_radius_m'] - core) <= 1e-15 * core,
              f'{name}: @compaction_core_radius_m {f.attrs["compaction_core_radius_m"]:g} == core_radius_diameters D1 {core:g}')
        check(f.attrs['gas_steps'] == exp['packing.gas.steps'],
              f'{name}: @gas_steps {f.attrs["gas_steps"]} == packing.gas.steps')
        cs = f.attrs['compaction_steps']
        check(exp['packing.compaction.min_steps'] <= cs <= exp['packing.compaction.max_steps'],
              f'{name}: @compaction_steps {cs} within [min_steps, max_steps]')
        # informational, not asserted: whether compaction met its stop criterion
        print(f'  info: {name}: settled={f.attrs["settled"]}, final rms speed '
              f'{f.attrs["final_rms_speed_m_s"]:.3g} m/s (stop_speed {exp["packing.compaction.stop_speed_m_s"]:g})')
    done()


def cmd_specimen(a):
    check_generic(a.file, 'fragsim.specimen', 'bond', SPECIMEN_UNITS)
    name = os.path.basename(a.file)
    shape = a.shape
    with h5py.File(a.file, 'r') as f, h5py.File(a.agglomerate, 'r') as g:
        text = f['provenance'].attrs['params_toml']
        prm = read_params(f)
        exp = expected_params(a.src, ['particles', 'beams', 'bonding'], a.scale,
                              ['particles', 'beams', 'bonding.delaunay', 'bonding.stiffening',
                               'bonding.rest_check', f'bonding.{shape}'])
        check_params(name, prm, exp, text)
        seeds = dict(f['provenance/seeds'].attrs)
        want = exp[f'bonding.{shape}.threshold_seed']
        check(seeds == {'thresholds': want}, f'{name}: seeds {seeds} == {{thresholds: {want}}}')
        check_input(f, a.file, a.agglomerate)

        ids, x, r, m, d1 = check_particles(name, f, prm)
        n = len(ids)
        agg_ids = g['particles/id'][()]
        check(0 < n < len(agg_ids) and bool(np.all(np.isin(ids, agg_ids))),
              f'{name}: {n} particles, a proper subset of the agglomerate\'s {len(agg_ids)} ids')
        check(f.attrs['shape'] == shape, f'{name}: @shape = {f.attrs["shape"]!r}')
        if shape == 'sphere':
            size = np.array([exp['bonding.sphere.diameter_m']] * 3)
            volume = np.pi * size[0] ** 3 / 6
        else:
            size = np.array(exp['bonding.bar.size_m'], dtype=float)
            volume = float(np.prod(size))
        got = np.array([f.attrs['shape_x_m'], f.attrs['shape_y_m'], f.attrs['shape_z_m']])
        check(np.array_equal(got, size), f'{name}: @shape_x/y/z_m {got} == params {size}')
        # Expected count from the solid-fraction band below and the mean sphere volume.
        v_mean = np.mean(4 / 3 * np.pi * r ** 3)
        lo, hi = 0.55 * volume / v_mean, 0.72 * volume / v_mean
        check(lo <= n <= hi, f'{name}: {n} particles within [{lo:.0f}, {hi:.0f}] = [0.55, 0.72] x '
                             f'shape volume / mean sphere volume')
        check(f.attrs['n_particles'] == n, f'{name}: @n_particles {f.attrs["n_particles"]} == {n} rows')
        # Carved by centre inside the shape, then shifted to its centre of mass: every centre is
        # within the shape grown by one D1 (the shift is far below D1), and the shape is filled.
        com = (m[:, None] * x).sum(0) / m.sum()
        check(np.linalg.norm(com) < 1e-12 * size.max(), f'{name}: centre of mass at the origin ({np.linalg.norm(com):.1e} m)')
        if shape == 'sphere':
            rmax = np.linalg.norm(x, axis=1).max()
            check(size[0] / 2 - d1 <= rmax <= size[0] / 2 + d1,
                  f'{name}: max centre distance {rmax * 1e3:.3f} mm within D/2 +- D1 ({size[0] / 2 * 1e3:g} mm)')
        else:
            ext = np.abs(x).max(0)
            check(bool(np.all((size / 2 - d1 <= ext) & (ext <= size / 2 + d1))),
                  f'{name}: max |x|,|y|,|z| {np.round(ext * 1e3, 3)} mm within half-size +- D1 {size / 2 * 1e3} mm')

        # Beams.
        ei, ej = f['beams/end_i'][()], f['beams/end_j'][()]
        nb = len(ei)
        L = f['beams/rest_length_m'][()]
        intact = f['beams/intact'][()]
        check(nb > 0 and f.attrs['n_beams'] == nb, f'{name}: {nb} beams == @n_beams {f.attrs["n_beams"]}')
        shapes_ok = all(f[d].shape[0] == nb for d in SPECIMEN_UNITS if d.startswith('beams/'))
        check(shapes_ok and f['beams/rest_frame_i'].shape == (nb, 4) and f['beams/midpoint_m'].shape == (nb, 3),
              f'{name}: every beam dataset has {nb} rows')
        ends_ok = bool(np.all((0 <= ei) & (ei < ej) & (ej < n)))
        check(ends_ok, f'{name}: 0 <= end_i < end_j < N for every beam')
        pairs = ei.astype(np.int64) * n + ej
        check(len(np.unique(pairs)) == nb, f'{name}: no duplicate beams')
        check(bool(np.all(intact == 1)), f'{name}: every beam intact in a fresh specimen')
        if not ends_ok:
            done()
        dist = np.linalg.norm(x[ej] - x[ei], axis=1)
        lerr = np.max(np.abs(L / dist - 1))
        check(lerr < 1e-9, f'{name}: rest_length_m == |x_j - x_i| at rest (max rel. error {lerr:.1e})')
        mid = f['beams/midpoint_m'][()]
        merr = np.max(np.abs(mid - 0.5 * (x[ei] + x[ej])))
        check(merr < 1e-15, f'{name}: midpoint_m == (x_i + x_j)/2 (max error {merr:.1e} m)')
        # Delaunay length rule (bonding.delaunay.max_length_factor) at the packed positions; the
        # stiffening moves spheres by far less than 1 % of a radius, and overlaps in the packing
        # are far below 5 % (Hertz forces would exceed the compaction field by orders of magnitude).
        factor = exp['bonding.delaunay.max_length_factor']
        ratio = L / (r[ei] + r[ej])
        check(0.95 <= ratio.min() and ratio.max() <= 1.01 * factor,
              f'{name}: rest length / (R_i + R_j) in [{ratio.min():.4f}, {ratio.max():.4f}] within '
              f'[0.95, 1.01 x {factor}]')
        deg = np.bincount(np.r_[ei, ej], minlength=n)
        check(deg.min() >= 1, f'{name}: every particle has a beam (min {deg.min()}, max {deg.max()} beams per particle)')

        # Beams per particle (= Z/2, Z the mean number of beams at a sphere). Upper bound, hard:
        # at phi <= 0.72 a sphere has at most phi (2.8)^3 - 1 = 14.8 neighbours within the Delaunay
        # cut 1.4 (R_i + R_j) = 2.8 R, so Z/2 <= 7.4 even in the bulk. In the bulk of a dense random
        # packing the Delaunay graph has Z ~ 13-14, of which the length rule drops ~1/6, so Z/2 >= 5
        # (asserted below on the sphere's interior). At tiny scale the specimen is 3 to 6 diameters
        # across: most spheres lie within one cut length of the surface and lose the beams to
        # spheres carved away; a sphere at a face keeps at least the inward half of its shell, so
        # even a specimen all at faces (the 3 x 3 x 6 diameter bar) keeps >= half the bulk: 2.5.
        bpp = nb / n
        check(f.attrs['beams_per_particle'] == bpp,
              f'{name}: @beams_per_particle {f.attrs["beams_per_particle"]:.4f} == n_beams / n_particles')
        check(2.5 <= bpp <= 7.4, f'{name}: beams per particle {bpp:.3f} within [2.5, 7.4]')
        if shape == 'sphere':
            cut = 2 * factor * d1 / 2  # largest beam length
            inner = np.linalg.norm(x, axis=1) <= size[0] / 2 - cut
            if inner.sum() >= 10:
                b_in = deg[inner].mean() / 2
                check(bpp < b_in and 5 <= b_in <= 7.4,
                      f'{name}: interior spheres (>= one cut length {cut * 1e3:.2f} mm inside, {inner.sum()} '
                      f'of them) have {b_in:.3f} beams each: in the bulk range [5, 7.4] and more than '
                      f'the mean {bpp:.3f} '
                      f'(surface-dominated)')
            else:
                print(f'  info: {name}: only {inner.sum()} interior spheres, interior check skipped')

        # Solid fraction and bulk density from the datasets.
        phi = np.sum(4 / 3 * np.pi * r ** 3) / volume
        check(abs(f.attrs['solid_fraction'] - phi) <= 1e-12 * phi,
              f'{name}: @solid_fraction {f.attrs["solid_fraction"]:.6f} == sum of sphere volumes / shape volume {phi:.6f}')
        check(0.55 <= phi <= 0.72, f'{name}: solid fraction {phi:.4f} within [0.55, 0.72]')
        rho_b = m.sum() / volume
        check(abs(f.attrs['bulk_density_kg_m3'] - rho_b) <= 1e-12 * rho_b,
              f'{name}: @bulk_density_kg_m3 {f.attrs["bulk_density_kg_m3"]:.2f} == mass / volume')

        # Fabric tensor of the beam directions. For M independent isotropic directions an
        # eigenvalue scatters about 1/3 with s.d. ~ sqrt(4/45 / M) (0.011 at M = 780, 0.017 at
        # M = 300) and the carving of a 1:1:2 bar cuts more x/y than z beams (~0.02 at tiny), so
        # 0.05 is ~3 s.d. of the scatter plus the bar's surface anisotropy; a packing or carving
        # bias of 15 % along one axis fails it.
        nvec = (x[ej] - x[ei]) / dist[:, None]
        fab = nvec.T @ nvec / nb
        ev = np.linalg.eigvalsh(fab)
        stored = np.array([f.attrs[f'fabric_eigenvalue_{k}'] for k in range(3)])
        check(np.max(np.abs(np.sort(stored) - ev)) < 1e-12,
              f'{name}: @fabric_eigenvalue_0..2 {np.round(stored, 4)} == recomputed {np.round(ev, 4)}')
        check(abs(ev.sum() - 1) < 1e-12, f'{name}: fabric trace {ev.sum():.15f} == 1')
        check(bool(np.all(np.abs(ev - 1 / 3) < 0.05)),
              f'{name}: fabric eigenvalues {np.round(ev, 4)} each within 0.05 of 1/3 '
              f'(max deviation {np.max(np.abs(ev - 1 / 3)):.4f})')

        # Residuals after the rest-state reset. Force scale of a beam at 1e-3 strain: E_b A 1e-3.
        eb = exp['beams.elastic.youngs_modulus_Pa']
        db = exp['beams.elastic.diameter_m']
        area = np.pi * db ** 2 / 4
        f_scale = eb * area * 1e-3
        fmax = f.attrs['residual_max_force_N']
        check(0 <= fmax < 1e-6 * f_scale,
              f'{name}: residual max force {fmax:.2e} N < 1e-6 x E_b A 1e-3 = {1e-6 * f_scale:.2e} N')
        tmax = f.attrs['residual_max_torque_N_m']
        check(0 <= tmax < 1e-6 * f_scale * db,
              f'{name}: residual max torque {tmax:.2e} N m < 1e-6 x E_b A 1e-3 d = {1e-6 * f_scale * db:.2e} N m')
        # Speed scale: particle speed of a 1e-3 strain wave, 1e-3 sqrt(E_b / rho).
        v_scale = 1e-3 * math.sqrt(eb / prm['particles.spheres.density_kg_m3'])
        v0 = f.attrs['residual_max_speed_m_s']
        check(0 <= v0 < 1e-6 * v_scale, f'{name}: speed after reset {v0:.2e} m/s < 1e-6 x {v_scale:.2f} m/s')
        steps = f.attrs['rest_check_steps']
        check(steps == exp['bonding.rest_check.steps'] and steps > 0,
              f'{name}: rest check ran {steps} steps == bonding.rest_check.steps')
        v1 = f.attrs['rest_check_max_speed_end_m_s']
        check(0 <= v1 < 1e-6 * v_scale, f'{name}: rest check max speed {v1:.2e} m/s < 1e-6 x {v_scale:.2f} m/s')
        u1 = f.attrs['rest_check_max_displacement_m']
        check(0 <= u1 < 1e-6 * 1e-3 * d1,
              f'{name}: rest check max displacement {u1:.2e} m < 1e-6 x 1e-3 x D1 = {1e-9 * d1:.1e} m')

        # Thresholds (P6): Weibull(scale, shape); Kolmogorov-Smirnov at a 1e-4 false-alarm rate
        # (a wrong shape k = 10 for 3, or a wrong scale by 10 %, gives D > 0.15 at M = 300).
        k = exp['beams.thresholds.weibull_shape']
        for ds, scale in (('beams/strain_threshold', exp['beams.thresholds.strain_scale']),
                          ('beams/rotation_threshold_rad', math.radians(exp['beams.thresholds.rotation_scale_deg']))):
            v = np.sort(f[ds][()])
            cdf = -np.expm1(-(v / scale) ** k)
            i = np.arange(1, nb + 1)
            ks = max(np.max(i / nb - cdf), np.max(cdf - (i - 1) / nb))
            crit = math.sqrt(-math.log(1e-4 / 2) / (2 * nb))
            check(v[0] > 0 and ks < crit,
                  f'{name}: {ds} Weibull(x0={scale:.4g}, k={k:g}): KS statistic {ks:.4f} < {crit:.4f} (alpha 1e-4)')
    done()


def check_input(f, path, agglomerate):
    name = os.path.basename(path)
    line = f['provenance'].attrs['inputs']
    with h5py.File(agglomerate, 'r') as g:
        stored = g['provenance'].attrs['content_hash']
    m = re.fullmatch(r'([0-9a-f]{64})  (.+)\n', line)
    if not check(m is not None, f'{name}: @inputs is one sha256sum-style line ({line!r})'):
        return
    check(m.group(1) == stored == content_hash(agglomerate),
          f'{name}: @inputs hash {m.group(1)[:12]}... == the agglomerate\'s stored and recomputed content hash')
    check(os.path.realpath(m.group(2)) == os.path.realpath(agglomerate) or
          os.path.basename(m.group(2)) == os.path.basename(agglomerate),
          f'{name}: @inputs names the agglomerate ({m.group(2)})')


def cmd_valid(a):
    for path in a.files:
        with h5py.File(path, 'r') as f:
            schema = f.attrs.get('fragsim_schema')
            stage = f['provenance'].attrs.get('stage') if 'provenance' in f else None
        units = {'fragsim.agglomerate': AGGLOMERATE_UNITS, 'fragsim.specimen': SPECIMEN_UNITS}.get(schema)
        check(units is not None, f'{os.path.basename(path)}: known schema {schema!r}')
        if units is not None:
            check_generic(path, schema, stage, units, documented=schema == 'fragsim.specimen')
    done()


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


def cmd_same(a):
    na, nb = os.path.basename(a.a), os.path.basename(a.b)
    with h5py.File(a.a, 'r') as fa, h5py.File(a.b, 'r') as fb:
        ia, ib = all_items(fa), all_items(fb)
        ca, cb = fa['provenance'].attrs['created_utc'], fb['provenance'].attrs['created_utc']
        ha, hb = fa['provenance'].attrs['content_hash'], fb['provenance'].attrs['content_hash']
    nds = sum(1 for k in ia if k.startswith('D '))
    differ = sorted(k for k in set(ia) | set(ib) if ia.get(k) != ib.get(k))
    check(differ == ['A provenance@created_utc'] or differ == [],
          f'{na} vs {nb}: {nds} datasets bit-identical, every attribute equal except created_utc '
          f'(differ: {differ})')
    check(ha == hb, f'{na} vs {nb}: stored content hashes equal ({ha[:12]}... vs {hb[:12]}...)')
    check(content_hash(a.a) == content_hash(a.b), f'{na} vs {nb}: recomputed content hashes equal')
    if a.created_differs:
        check(ca != cb, f'{na} vs {nb}: created_utc differs ({ca} vs {cb}) and is in no hash')
    done()


def cmd_differ(a):
    """A and B differ in dataset a.dataset (every row), in content hash, params hash and the
    seeds; the datasets in a.same are bit-identical."""
    with h5py.File(a.a, 'r') as fa, h5py.File(a.b, 'r') as fb:
        xa, xb = fa[a.dataset][()], fb[a.dataset][()]
        ha, hb = fa['provenance'].attrs['content_hash'], fb['provenance'].attrs['content_hash']
        pa, pb = fa['provenance'].attrs['params_hash'], fb['provenance'].attrs['params_hash']
        sa, sb = dict(fa['provenance/seeds'].attrs), dict(fb['provenance/seeds'].attrs)
        for ds in a.same:
            check(fa[ds].dtype == fb[ds].dtype and np.array_equal(fa[ds][()], fb[ds][()]),
                  f'{ds} bit-identical ({fa[ds].shape[0]} rows)')
    rows = lambda v: v.reshape(len(v), -1)
    same_rows = int(np.sum(np.all(rows(xa) == rows(xb), axis=1))) if xa.shape == xb.shape else 0
    check(same_rows == 0, f'{a.dataset} differs in every row ({same_rows} of {len(xa)} rows identical; '
                          f'shapes {xa.shape} vs {xb.shape})')
    check(ha != hb, f'content hashes differ ({ha[:12]}... vs {hb[:12]}...)')
    check(pa != pb, 'params hashes differ')
    check(sa != sb, f'recorded seeds differ ({sa} vs {sb})')
    done()


def cmd_inputs(a):
    with h5py.File(a.spec, 'r') as f:
        check_input(f, a.spec, a.agg)
    done()


def main():
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest='cmd', required=True)
    for nm in ('agglomerate', 'specimen'):
        s = sub.add_parser(nm)
        s.add_argument('file')
        s.add_argument('--shape', required=True, choices=['sphere', 'bar'])
        s.add_argument('--src', required=True)
        s.add_argument('--scale', required=True)
        if nm == 'specimen':
            s.add_argument('--agglomerate', required=True)
    s = sub.add_parser('valid')
    s.add_argument('files', nargs='+')
    s = sub.add_parser('same')
    s.add_argument('a')
    s.add_argument('b')
    s.add_argument('--created-differs', action='store_true')
    s = sub.add_parser('differ')
    s.add_argument('a')
    s.add_argument('b')
    s.add_argument('--dataset', default='particles/position_m')
    s.add_argument('--same', nargs='*', default=[])
    s = sub.add_parser('inputs')
    s.add_argument('spec')
    s.add_argument('agg')
    s = sub.add_parser('hash')
    s.add_argument('file')
    s = sub.add_parser('attr')
    s.add_argument('file')
    s.add_argument('object')
    s.add_argument('name')
    a = ap.parse_args()
    if a.cmd == 'hash':
        print(content_hash(a.file))
        return
    if a.cmd == 'attr':
        with h5py.File(a.file, 'r') as f:
            print(f[a.object].attrs[a.name])
        return
    try:
        {'agglomerate': cmd_agglomerate, 'specimen': cmd_specimen, 'valid': cmd_valid, 'same': cmd_same,
         'differ': cmd_differ, 'inputs': cmd_inputs}[a.cmd](a)
    except (OSError, KeyError, ValueError) as e:  # a missing or malformed artifact is a failure
        check(False, f'{a.cmd}: {type(e).__name__}: {e}')
        done()


if __name__ == '__main__':
    main()
