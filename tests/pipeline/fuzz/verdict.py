"""The fuzz suite's verdict on a case: a refusal that names the file and the key or dataset and
leaves no output, or a result checked to be legitimate."""
import math
import os
import tomllib

import h5py
import numpy as np

import artifact_lib
from fuzz.common import flatten, good_output, has_nonfinite, literal, same_value
from fuzz.hdf5 import differing_items
from fuzz.stale import STALE


class Verdict:
    """The verdict on a case's run (a part of the Runner)."""

    def judge(self, case, d, rc, err, expect):
        """(ok, outcome text, failure category or None)"""
        out_dir = os.path.join(d, 'out')
        left = sorted(os.listdir(out_dir)) if os.path.isdir(out_dir) else []
        if rc is None:
            return False, 'timeout', 'runs without end (timeout)'
        if rc < 0 or rc >= 128:
            return False, f'signal (rc {rc})', 'signal'
        if case.group == 'design':
            return self.judge_design(case, d, rc, err, expect)
        if rc in (1, 2) and case.group == 'stale':
            missing = [g for g in expect['needles'] if not any(n in err for n in g)]
            if not case.what.startswith('ckpt_') or case.what == 'ckpt_tmp':
                return False, f'refused (rc {rc}) a good run because of a stale temporary', \
                    'stale temporary not removed: the run is refused'
            if missing:
                return False, f'refused (rc {rc}) without naming the checkpoint', refusal_category(expect, missing, err)
            if [n for n in left if n != expect['planted']]:
                return False, f'refused (rc {rc}) but left {left}', 'refusal leaves an output file'
            return True, f'refused (rc {rc})', None
        if rc in (1, 2):
            missing = [g for g in expect.get('needles', []) if not any(n in err for n in g)]
            if left:
                return False, f'refused (rc {rc}) but left {left}', 'refusal leaves an output file'
            if case.group == 'control' or (case.group == 'h5' and case.mut[0] == 'repack') or \
                    (case.group == 'variant' and case.kind == 'valid' and case.text) or \
                    getattr(case, 'kind', '') in ('same_int', 'same_exp'):
                return False, f'refused (rc {rc}) a valid input', 'valid input refused'
            if missing:
                names = ' and '.join('/'.join(repr(n) for n in g) for g in missing)
                return False, f'refused (rc {rc}) without naming {names}', refusal_category(expect, missing, err)
            return True, f'refused (rc {rc})', None
        if rc != 0:
            return False, f'exit status {rc}', 'unexpected exit status'
        problems, note = self.check_result(case, d, left)
        if problems:
            return False, 'accepted: ' + '; '.join(problems), 'accepted: ' + problems[0].split(':')[0]
        return True, 'accepted, checked' + (f' ({note})' if note else ''), None

    def check_result(self, case, d, left):
        """Problems with an accepted result (list of 'category: detail'), and a note."""
        problems, note = [], ''
        out = os.path.join(d, 'out', 'x.h5')
        if not os.path.isfile(out):
            return [f'no output: exit 0 without out/x.h5 (folder: {left})'], ''
        stray = [n for n in left if '.tmp.' in n or n.endswith('.ckpt')]
        if stray:
            problems.append(f'left-over temporaries: {stray}')
        rc, vout, verr, _ = self.run([os.path.join(self.stages, 'fragsim-verify'), '-q', 'out/x.h5'], d, 60)
        if rc != 0:
            msg = next((line for line in (verr + vout).splitlines() if 'error' in line.lower()), (verr + vout).strip())
            problems.append(f'verify fails: {msg[:200]}')
        good = good_output(case.stage, case.shape)
        base_params = self.base_params[good]
        try:
            with h5py.File(out, 'r') as f:
                recorded = flatten(tomllib.loads(f['provenance'].attrs['params_toml']))
                chash = f['provenance'].attrs['content_hash']
                problems += plausibility(f, self.base, good)
        except (OSError, KeyError, ValueError, tomllib.TOMLDecodeError) as e:
            return problems + [f'unreadable output: {type(e).__name__}: {e}'], ''
        if case.group == 'stale' and STALE[case.what] in left:
            problems.append(f'stale file not removed: out/{STALE[case.what]}')
        if case.group in ('control', 'cli', 'param', 'stale', 'variant'):
            expected, forbid = self.expected_params(case, base_params)
            if forbid:
                problems.append(forbid)
            diff = sorted(k for k in set(recorded) | set(expected)
                          if k not in recorded or k not in expected or not same_value(recorded[k], expected[k]))
            if diff:
                nonfin = [k for k in diff if has_nonfinite(expected.get(k))]
                if nonfin:
                    problems.append(f'non-finite value accepted: {nonfin[0]} = {literal(expected[nonfin[0]])} '
                                    f'(recorded {recorded.get(nonfin[0])!r})')
                else:
                    problems.append('recorded parameters are not the file\'s: ' + ', '.join(
                        f'{k}: recorded {recorded.get(k, "(none)")!r}, file {expected.get(k, "(none)")!r}'
                        for k in diff[:3]))
            same = all(k in recorded and same_value(recorded[k], base_params[k]) for k in base_params) and \
                len(recorded) == len(base_params)
            if same:
                note = 'unchanged parameters: bit-identical'
                if chash != self.base_hash[good]:
                    problems.append(f'result changed by a mutation that cannot change it: content hash '
                                    f'{chash[:12]}... vs the good {self.base_hash[good][:12]}...')
        elif case.group == 'h5':
            m = case.mut
            if m[0] == 'foreign':
                problems.append(f'wrong kind accepted: {m[1]} as {case.opt}')
            elif m[0] == 'repack':
                if chash != self.base_hash[good]:
                    problems.append('result changed by a repacked (same content) input')
            else:
                diff = differing_items(out, os.path.join(self.base, good))
                if diff:
                    problems.append(f'damaged input accepted and the result changed ({", ".join(diff[:3])})')
                else:
                    note = 'the damaged part is not read: same result'
        return problems, note


def refusal_category(expect, missing, err):
    """'refusal names no file', '... no key', '... no file and no key', '... no option', ..."""
    needles = expect['needles']
    labels = expect.get('labels', ['file', 'key'])
    gone = [labels[i] for i, g in enumerate(needles) if g in missing]
    other = ' (it blames another parameter file)' if labels[0] == 'file' and 'file' in gone and \
        ('params/' in err or '.toml' in err) else ''
    return 'refusal names no ' + ' and no '.join(gone) + other

def plausibility(f, base, good):
    """Physically impossible or non-finite results (list of 'implausible result: ...')."""
    bad = []
    for name in artifact_lib.datasets(f):
        ds = f[name]
        if ds.dtype.kind == 'f' and not np.all(np.isfinite(ds[()])):
            bad.append(f'implausible result: non-finite values in {name}')
            break
    for k, v in f.attrs.items():
        if isinstance(v, (float, np.floating)) and not math.isfinite(v):
            bad.append(f'implausible result: @{k} = {v}')
    schema = f.attrs.get('fragsim_schema')
    P = None
    try:
        P = flatten(tomllib.loads(f['provenance'].attrs['params_toml']))
    except Exception:  # noqa: BLE001 (reported by the caller)
        pass
    if schema == 'fragsim.agglomerate' and 'particles/position_m' in f:
        x, r, L = f['particles/position_m'][()], f['particles/radius_m'][()], float(f.attrs.get('box_length_m', 0))
        rmax = float(np.max(r)) if r.size else 0.0
        if x.size and (np.min(x) < -rmax or np.max(x) > L + rmax):
            bad.append(f'implausible result: spheres outside the box (extent [{np.min(x):.3g}, {np.max(x):.3g}] m, '
                       f'box {L:.3g} m)')
        elif x.size:
            # compacted: the solid fraction inside the rms radius about the centroid (good: 0.67-0.70;
            # a random loose packing ~0.55; the gas before compaction ~0.12)
            c = x.mean(axis=0)
            dist = np.linalg.norm(x - c, axis=1)
            g = math.sqrt(float(np.mean(dist ** 2)))
            core = float(np.sum(r[dist < g] ** 3) / g ** 3) if g > 0 else 0.0
            if not core >= 0.45:
                bad.append(f'implausible result: not compacted (solid fraction {core:.3g} inside the rms radius '
                           f'{g:.3g} m; a packing has > 0.45)')
    if schema == 'fragsim.specimen':
        sf, n = float(f.attrs.get('solid_fraction', -1)), int(f.attrs.get('n_particles', 0))
        if not 0.3 <= sf <= 0.8 or n < 20:
            bad.append(f'implausible result: specimen of {n} spheres, solid fraction {sf:.4g}')
    if schema == 'fragsim.impact':
        eb = float(f.attrs.get('energy_balance_max_rel_error', 0))
        limit = P.get('impact.scene.max_energy_balance_error', 0.1) if P else 0.1
        peak = float(f.attrs.get('peak_plate_force_N', 0))
        rows = f['series/time_s'].shape[0] if 'series/time_s' in f else 0
        if not eb <= min(limit, 0.1):
            bad.append(f'implausible result: energy balance {eb:.3g} (> {min(limit, 0.1):g})')
        if not peak > 0 or rows < 3:
            bad.append(f'implausible result: peak plate force {peak:.3g} N from {rows} series rows')
    if P and 'particles/radius_m' in f and 'particles/mass_kg' in f and 'particles.spheres.density_kg_m3' in P:
        r, m = f['particles/radius_m'][()], f['particles/mass_kg'][()]
        rho, d1 = P['particles.spheres.density_kg_m3'], P['particles.spheres.diameter_large_m']
        ratio = P['particles.spheres.diameter_ratio']
        with np.errstate(all='ignore'):
            mrel = np.max(np.abs(m / (4.0 / 3.0 * np.pi * r ** 3 * rho) - 1)) if r.size else 0
            rok = np.all(np.isclose(r, d1 / 2, rtol=1e-9, atol=0) | np.isclose(r, d1 * ratio / 2, rtol=1e-9, atol=0))
        if not mrel <= 1e-9 or not rok:
            bad.append(f'recorded value not used: the particles\' masses/radii do not follow the recorded '
                       f'spheres (density {rho!r}, D1 {d1!r}, ratio {ratio!r}; mass rel. error {mrel:.3g})')
    return bad
