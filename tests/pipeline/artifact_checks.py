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
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # beside artifact_lib (checks/manifest.py)
from artifact_lib import all_items, check, check_generic, content_hash, done  # noqa: E402
from specimen_checks import (AGGLOMERATE_UNITS, SPECIMEN_UNITS, check_input, cmd_agglomerate,  # noqa: E402
                             cmd_specimen)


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
