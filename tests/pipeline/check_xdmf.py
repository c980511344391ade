#!/usr/bin/python3
"""Every XDMF sidecar against the HDF5 files it references (src/fragsim/io/xdmf.hpp).

usage: check_xdmf.py PATH...     (.xmf files, or folders searched recursively for them)
       check_xdmf.py --self-test (the checker on synthetic sidecars, good and broken)

For each sidecar: well-formed XML; every DataItem is Format="HDF" with text FILE:/DATASET, FILE
resolved from the sidecar's folder (its own artifact, or another one, as the fragments' sidecar
names the impact's snapshots), the file opens as HDF5 and holds the dataset, with exactly the
stated Dimensions and a NumberType/Precision matching its type; the sidecar references its own
artifact (the .h5 of the same stem) at least once; in each Uniform grid the Topology's
NumberOfElements equals the Geometry's rows and every Attribute's rows, its AttributeType fits
its columns (Scalar 1, Vector 3, Tensor6 6, Tensor 9, else Matrix); every Temporal collection
holds Uniform grids with a Time each, in ascending order. Prints one line per sidecar; exit 1
when any fails or when no sidecar is found. Runs under /usr/bin/python3 (h5py, numpy).
"""
import os
import sys
import tempfile
import xml.etree.ElementTree as ET

import h5py
import numpy as np

XDMF_TYPES = {('f', 8): ('Float', 8), ('f', 4): ('Float', 4), ('i', 8): ('Int', 8), ('i', 4): ('Int', 4),
              ('u', 1): ('UChar', 1), ('u', 8): ('UInt', 8), ('u', 4): ('UInt', 4)}
ATTRIBUTE_TYPES = {1: 'Scalar', 3: 'Vector', 6: 'Tensor6', 9: 'Tensor'}


def _rows(shape):
    return shape[0] if shape else 0


def _columns(shape):
    return shape[1] if len(shape) == 2 else 1


def check_sidecar(sidecar):
    """(number of DataItems, referenced {file: [datasets]}, problems) of one sidecar."""
    problems, referenced = [], {}
    try:
        root = ET.parse(sidecar).getroot()
    except (ET.ParseError, OSError) as e:
        return 0, referenced, [f'not well-formed XML ({e})']
    folder = os.path.dirname(os.path.abspath(sidecar))
    files = {}
    shapes = {}  # DataItem element -> shape found (None when unusable)

    def open_file(name):
        path = os.path.normpath(os.path.join(folder, name))
        if path not in files:
            try:
                files[path] = h5py.File(path, 'r')
            except OSError as e:
                files[path] = None
                problems.append(f'{name}: cannot open as HDF5 ({e})')
        return files[path]

    items = root.findall('.//DataItem')
    for item in items:
        text = (item.text or '').strip()
        file_part, colon, ds = text.partition(':')
        shapes[item] = None
        if item.get('Format') != 'HDF' or not colon or not ds.startswith('/'):
            problems.append(f'{text!r}: not Format="HDF" FILE:/DATASET')
            continue
        referenced.setdefault(file_part, []).append(ds)
        f = open_file(file_part)
        if f is None:
            continue
        if ds not in f or not isinstance(f[ds], h5py.Dataset):
            problems.append(f'{text}: no such dataset')
            continue
        d = f[ds]
        shapes[item] = d.shape
        try:
            dims = tuple(int(x) for x in item.get('Dimensions', '').split())
        except ValueError:
            dims = None
        if dims != d.shape:
            problems.append(f'{text}: Dimensions {item.get("Dimensions")!r} but the dataset is {d.shape}')
        want = XDMF_TYPES.get((d.dtype.kind, d.dtype.itemsize))
        got = (item.get('NumberType'), int(item.get('Precision', '0')))
        if want is None or got != want:
            problems.append(f'{text}: NumberType/Precision {got[0]}/{got[1]} but the dataset is {d.dtype}')

    own = os.path.splitext(os.path.basename(sidecar))[0] + '.h5'
    if own not in referenced:
        problems.append(f'references nothing in its own artifact {own} (files: {sorted(referenced)})')

    for grid in root.iter('Grid'):
        kind = grid.get('GridType', 'Uniform')
        name = grid.get('Name')
        if kind == 'Collection':
            if grid.get('CollectionType') != 'Temporal':
                continue
            times = []
            for step in grid.findall('Grid'):
                t = step.find('Time')
                try:
                    times.append(float(t.get('Value')) if t is not None else None)
                except (TypeError, ValueError):
                    times.append(None)
            if not times or None in times:
                problems.append(f'temporal collection {name}: {len(times)} grids, each needs a Time')
            elif any(b < a for a, b in zip(times, times[1:])):
                problems.append(f'temporal collection {name}: times not ascending')
            continue
        topo, geo = grid.find('Topology'), grid.find('Geometry/DataItem')
        if topo is None or geo is None:
            problems.append(f'grid {name}: no Topology or Geometry')
            continue
        n = int(topo.get('NumberOfElements', '-1'))
        g = shapes.get(geo)
        if g is not None and (len(g) != 2 or g[1] != 3 or g[0] != n):
            problems.append(f'grid {name}: NumberOfElements {n}, geometry {g} (want ({n}, 3))')
        for attr in grid.findall('Attribute'):
            item = attr.find('DataItem')
            a = shapes.get(item) if item is not None else None
            if item is None:
                problems.append(f'grid {name}: attribute {attr.get("Name")} without a DataItem')
            elif a is not None:
                if _rows(a) != n:
                    problems.append(f'grid {name}: attribute {attr.get("Name")} has {_rows(a)} rows, not {n}')
                if attr.get('AttributeType') != ATTRIBUTE_TYPES.get(_columns(a), 'Matrix'):
                    problems.append(f'grid {name}: attribute {attr.get("Name")} is {attr.get("AttributeType")} '
                                    f'with {_columns(a)} columns')
    for f in files.values():
        if f is not None:
            f.close()
    return len(items), referenced, problems


def find_sidecars(paths):
    out = []
    for p in paths:
        if os.path.isdir(p):
            for folder, _, names in os.walk(p):
                out += [os.path.join(folder, n) for n in names if n.endswith('.xmf')]
        else:
            out.append(p)
    return sorted(out)


def self_test():
    """The checker passes a good sidecar and names each planted fault."""
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        os.makedirs(f'{tmp}/a')
        os.makedirs(f'{tmp}/b')
        with h5py.File(f'{tmp}/a/own.h5', 'w') as f:
            f['p/x'] = np.zeros((4, 3))
            f['p/id'] = np.arange(4, dtype=np.int32)
        with h5py.File(f'{tmp}/b/other.h5', 'w') as f:
            f['s/x'] = np.ones((4, 3))
            f['s/a'] = np.ones(4)

        def item(ref, dims, nt='Float', prec=8):
            return f'<DataItem Dimensions="{dims}" NumberType="{nt}" Precision="{prec}" Format="HDF">{ref}</DataItem>'

        def grid(geo, attrs, time=None, n=4):
            t = f'<Time Value="{time}"/>' if time is not None else ''
            a = ''.join(f'<Attribute Name="f{k}" AttributeType="{at}" Center="Node">{it}</Attribute>'
                        for k, (at, it) in enumerate(attrs))
            return (f'<Grid Name="g" GridType="Uniform">{t}<Topology TopologyType="Polyvertex" '
                    f'NumberOfElements="{n}" NodesPerElement="1"/><Geometry GeometryType="XYZ">{geo}</Geometry>{a}</Grid>')

        own_geo = item('own.h5:/p/x', '4 3')
        own_id = ('Scalar', item('own.h5:/p/id', '4', 'Int', 4))
        ext_geo = item('../b/other.h5:/s/x', '4 3')
        ext_a = ('Scalar', item('../b/other.h5:/s/a', '4'))

        def doc(*grids, series=()):
            coll = ''
            if series:
                coll = '<Grid Name="snapshots" GridType="Collection" CollectionType="Temporal">' + ''.join(series) + '</Grid>'
            return '<?xml version="1.0" ?><Xdmf Version="3.0"><Domain>' + ''.join(grids) + coll + '</Domain></Xdmf>'

        cases = {
            'good': (doc(grid(own_geo, [own_id]), series=[grid(ext_geo, [ext_a, own_id], t) for t in (0.0, 1e-6)]), None),
            'missing dataset': (doc(grid(item('own.h5:/p/nope', '4 3'), [])), 'no such dataset'),
            'wrong dimensions': (doc(grid(item('own.h5:/p/x', '5 3'), [])), 'Dimensions'),
            'wrong type': (doc(grid(own_geo, [('Scalar', item('own.h5:/p/id', '4', 'Int', 8))])), 'NumberType'),
            'missing file': (doc(grid(own_geo, []), grid(item('../b/gone.h5:/s/x', '4 3'), [])), 'cannot open'),
            'element count': (doc(grid(own_geo, [own_id], n=3)), 'NumberOfElements'),
            'attribute type': (doc(grid(own_geo, [('Vector', own_id[1])])), 'is Vector'),
            'no own artifact': (doc(grid(ext_geo, [ext_a])), 'own artifact'),
            'time missing': (doc(grid(own_geo, []), series=[grid(ext_geo, [], None)]), 'needs a Time'),
            'times descending': (doc(grid(own_geo, []), series=[grid(ext_geo, [], t) for t in (2.0, 1.0)]),
                                 'not ascending'),
        }
        for name, (text, expected) in cases.items():
            path = f'{tmp}/a/own.xmf'
            with open(path, 'w') as f:
                f.write(text)
            _, _, problems = check_sidecar(path)
            good = not problems if expected is None else any(expected in p for p in problems)
            print(f'{"ok" if good else "FAIL"}: self-test {name}: {problems or "no problems"}')
            ok &= good
    return ok


def main(argv):
    if argv == ['--self-test']:
        return 0 if self_test() else 1
    if not argv:
        sys.exit(__doc__)
    sidecars = find_sidecars(argv)
    failed = 0
    for s in sidecars:
        n, referenced, problems = check_sidecar(s)
        files = ', '.join(f'{k} ({len(v)})' for k, v in sorted(referenced.items()))
        if problems:
            failed += 1
            print(f'FAIL: {s}: {n} DataItems in {files}: ' + '; '.join(problems))
        else:
            print(f'ok: {s}: {n} DataItems, each an existing dataset of the stated dimensions and type, in {files}')
    if not sidecars:
        print(f'FAIL: no XDMF sidecar under {argv}')
        return 1
    print(f'{len(sidecars) - failed} of {len(sidecars)} sidecars match their HDF5 files')
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
