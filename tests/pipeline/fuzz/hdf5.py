"""The HDF5 family of the fuzz suite: each stage's input artifacts damaged (truncated, bits flipped,
another kind, a dataset or attribute missing, reshaped, NaN, wrong units, empty, a directory, a
missing path) or repacked, and the edits that make them."""
import os
import random
import shutil

import h5py
import numpy as np

import artifact_lib
from fuzz.common import Case, stage_argv, stage_inputs, target_name, truncate_file, write_file


# HDF5 targets per input kind: datasets ("path") and attributes ("object@name") the readers use
H5_TARGETS = {
    'agglomerate': ['particles/id', 'particles/position_m', 'particles/orientation', 'particles/radius_m',
                    'particles/mass_kg', '/@box_length_m', '/@shape'],
    'specimen': ['particles/id', 'particles/position_m', 'particles/orientation', 'particles/radius_m',
                 'particles/mass_kg', 'beams/end_i', 'beams/end_j', 'beams/rest_length_m', 'beams/rest_frame_i',
                 'beams/rest_frame_j', 'beams/strain_threshold', 'beams/rotation_threshold_rad', 'beams/intact',
                 'beams/midpoint_m', '/@shape_x_m', '/@shape'],
    'calibration': ['beams@youngs_modulus_Pa', 'beams@shear_modulus_Pa', 'beams@diameter_m',
                    'beams@strain_threshold_scale', 'beams@rotation_threshold_scale_rad', 'beams@weibull_shape',
                    'beams@bending_variant', 'macroscopic@youngs_modulus_Pa'],
    'impact': ['particles/id', 'particles/mass_kg', 'particles/radius_m', 'beams/end_i', 'beams/intact',
               'beams/strain_threshold', 'breaks/time_s', 'breaks/beam', 'breaks/midpoint_m', 'final/position_m',
               'final/velocity_m_s', 'initial/position_m', 'series/time_s', '/@contact_time_s', '/@speed_m_s'],
    'fragments': ['particles/mass_kg', 'particles/fragment', 'fragments/mass_fraction', 'fragments/mass_kg',
                  'fragments/size', 'run_length/largest', 'cracks/n_cracks', '/@speed_m_s',
                  '/@largest_mass_fraction', '/@m2_over_m1'],
}
KIND_OF = {'agg_sphere.h5': 'agglomerate', 'agg_bar.h5': 'agglomerate', 'sphere.h5': 'specimen',
           'bar.h5': 'specimen', 'calibration.h5': 'calibration', 'impact.h5': 'impact', 'frag.h5': 'fragments',
           'fit.h5': 'fit', 'survey.h5': 'survey'}
H5_INPUTS = [  # (stage, shape, option, good input, foreign artifacts to give instead, mutation count)
    ('bond', 'sphere', '--in', 'agg_sphere.h5', ['sphere.h5', 'calibration.h5'], 'full'),
    ('bond', 'bar', '--in', 'agg_bar.h5', ['frag.h5'], 'full'),
    ('calibrate', 'sphere', '--in', 'bar.h5', ['agg_bar.h5', 'impact.h5'], 'full'),
    ('survey', 'sphere', '--in', 'bar.h5', ['calibration.h5'], 'short'),
    ('impact', 'sphere', '--specimen', 'sphere.h5', ['agg_sphere.h5', 'calibration.h5'], 'full'),
    ('impact', 'sphere', '--calibration', 'calibration.h5', ['survey.h5', 'sphere.h5'], 'full'),
    ('label', 'sphere', '--in', 'impact.h5', ['sphere.h5', 'frag.h5'], 'full'),
    ('fit', 'sphere', '--in', 'frag.h5', ['impact.h5', 'fit.h5'], 'full'),
]


def h5_cases(rng):
    out = []
    for stage, shape, opt, good, foreign, extent in H5_INPUTS:
        targets = H5_TARGETS[KIND_OF[good]]
        muts = [('truncate', 'half'), ('truncate', 'minus1'), ('bitflip', 0), ('bitflip', 1), ('bitflip', 2)]
        muts += [('foreign', f) for f in foreign]
        muts += [('missing', rng.choice(targets), False), ('missing', rng.choice(targets), True),
                 ('shape', rng.choice([t for t in targets if '@' not in t] or targets), True),
                 ('nan', rng.choice(targets), True), ('nan', rng.choice(targets), False),
                 ('units', rng.choice([t for t in targets if '@' not in t] or targets), True),
                 ('empty',), ('directory',), ('absent',), ('repack',), ('truncate', 'small')]
        if extent == 'short':
            muts = [muts[0], muts[2], muts[5], ('missing', rng.choice(targets), True), ('empty',)]
        for m in muts:
            what = {'truncate': lambda: f'truncated ({m[1]})', 'bitflip': lambda: f'a bit flipped in the data (#{m[1]})',
                    'foreign': lambda: f'another kind given: {m[1]}',
                    'missing': lambda: f'{m[1]} removed' + (' (hash recomputed)' if m[2] else ''),
                    'shape': lambda: f'{m[1]} with a wrong shape (hash recomputed)',
                    'nan': lambda: f'NaN written into {m[1]}' + (' (hash recomputed)' if m[2] else ''),
                    'units': lambda: f'{m[1]} in wrong units (hash recomputed)', 'empty': lambda: 'an empty file',
                    'directory': lambda: 'a directory', 'absent': lambda: 'a missing path',
                    'repack': lambda: 'repacked (same content)'}[m[0]]()
            out.append(Case(None, 'h5', stage, f'{stage} {opt} {good}: {what}', shape=shape, opt=opt, good=good,
                            mut=m, seed=rng.randrange(1 << 30)))
    return out


class Hdf5Family:
    """The HDF5 cases' input files (a part of the Runner)."""

    def prepare_h5(self, case, d):
        self.write_params(d)
        m = case.mut
        name = case.good
        path = os.path.join(d, name)
        needles = [[name]]
        given = name
        rng = random.Random(case.seed)
        if m[0] in ('truncate', 'bitflip', 'missing', 'shape', 'nan', 'units', 'empty', 'repack'):
            os.remove(path)  # the link to the good one
            src = os.path.join(self.base, name)
            if m[0] == 'empty':
                write_file(path, b'')
            elif m[0] == 'repack':
                repack(src, path)
            else:
                shutil.copyfile(src, path)
            if m[0] == 'truncate':
                size = os.path.getsize(path)
                truncate_file(path, {'half': size // 2, 'minus1': size - 1, 'small': 512}[m[1]])
            elif m[0] == 'bitflip':
                flip_data_bit(path, rng)
            elif m[0] in ('missing', 'shape', 'nan', 'units'):
                target = m[1]
                spoil(path, m[0], target, rng)
                names = [target_name(target)]
                if m[0] == 'shape' and '@' not in target:
                    # a row count is a relation between a group's datasets: naming either side is right
                    names.append(target.rsplit('/', 1)[0] + '/')
                if len(m) > 2 and m[2]:
                    restamp(path)
                else:
                    names.append('content hash')
                needles.append(names)
        elif m[0] == 'foreign':
            given = m[1]
            needles = [[given]]
        elif m[0] == 'directory':
            given = 'dir.h5'
            os.makedirs(os.path.join(d, given))
            needles = [[given]]
        elif m[0] == 'absent':
            given = 'absent.h5'
            needles = [[given]]
        inputs = dict(stage_inputs(case.stage, case.shape))
        inputs[case.opt] = given
        return stage_argv(self.stages, case.stage, case.shape, inputs=inputs), \
            {'needles': needles, 'labels': ['file', 'dataset or attribute']}


# ---------------------------------------------------------------------------------------------
# HDF5 edits

def repack(src, dst):
    """A copy with the same content, written anew by h5py (another layout, other bytes)."""
    with h5py.File(src, 'r') as a, h5py.File(dst, 'w') as b:
        for k, v in a.attrs.items():
            b.attrs[k] = v
        for k in a:
            a.copy(a[k], b, name=k)


def flip_data_bit(path, rng):
    """Flips one bit of one element of a dataset's stored data (contiguous storage), in the file's bytes."""
    spans = []
    with h5py.File(path, 'r') as f:
        def visit(name, o):
            if isinstance(o, h5py.Dataset) and o.size:
                off = o.id.get_offset()
                if off is not None:
                    spans.append((name, off, o.id.get_storage_size()))
        f.visititems(visit)
    spans.sort()
    name, off, size = rng.choice(spans)
    pos = off + rng.randrange(size)
    with open(path, 'r+b') as f:
        f.seek(pos)
        b = f.read(1)[0]
        f.seek(pos)
        f.write(bytes([b ^ (1 << rng.randrange(8))]))


def spoil(path, what, target, rng):
    with h5py.File(path, 'r+') as f:
        if '@' in target:
            obj, attr = target.split('@')
            o = f[obj or '/']
            if what == 'missing':
                del o.attrs[attr]
            elif what == 'nan':
                v = o.attrs[attr]
                o.attrs[attr] = np.nan if not isinstance(v, str) else 'nan'
            elif what == 'shape':
                v = o.attrs[attr]
                # (a text attribute: a number instead, as the content hash knows no text arrays)
                o.attrs[attr] = np.int64(3) if isinstance(v, str) else np.array([v, v])
            elif what == 'units':
                o.attrs[attr] = 'mm'
            return
        ds = f[target]
        if what == 'missing':
            del f[target]
        elif what == 'units':
            ds.attrs['units'] = {'m': 'mm', 'kg': 'g', '1': 'm', 'rad': 'deg', 's': 'ms', 'm/s': 'km/h'}.get(
                ds.attrs.get('units'), 'furlong')
        elif what == 'shape':
            a, units = ds[()], ds.attrs.get('units')
            a = a[:, :-1] if a.ndim == 2 else a[:-1]
            del f[target]
            f[target] = a
            f[target].attrs['units'] = units
        elif what == 'nan':
            a = ds[()]
            flat = a.reshape(-1)
            j = rng.randrange(flat.size)
            if a.dtype.kind == 'f':
                flat[j] = np.nan
            else:
                flat[j] = -1 if a.dtype.kind == 'i' else np.iinfo(a.dtype).max  # no NaN: out of range
            ds[...] = a


def restamp(path):
    h = artifact_lib.content_hash(path)
    with h5py.File(path, 'r+') as f:
        f['provenance'].attrs['content_hash'] = h


def differing_items(a, b):
    """Datasets and attributes of a and b that differ, but the provenance's created_utc,
    content_hash and inputs (an input changed in place has another hash)."""
    with h5py.File(a, 'r') as fa, h5py.File(b, 'r') as fb:
        ia, ib = artifact_lib.all_items(fa), artifact_lib.all_items(fb)
    skip = {'A provenance@created_utc', 'A provenance@content_hash', 'A provenance@inputs'}
    return sorted(k for k in set(ia) | set(ib) if k not in skip and (k not in ia or k not in ib or
                                                                      not equal_item(ia[k], ib[k])))


def equal_item(x, y):
    return x == y if not isinstance(x, tuple) else (isinstance(y, tuple) and x == y)
