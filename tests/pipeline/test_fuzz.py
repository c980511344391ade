#!/usr/bin/python3
"""The fuzz suite of issue 12: generated bad input for every stage at the tiny scale.

Usage: test_fuzz.py STAGE_BIN_DIR SOURCE_DIR [--list] [--only SUBSTRING] [--keep] [--timeout S]

Makes one set of good artifacts (pack and bond of the tiny sphere and bar, calibrate, survey, one
impact, label, fit) once, then runs a fixed, seeded list of mutated cases, one stage process at a
time, each in a folder of its own (the good artifacts linked in under their own names, the
parameter files copied, the mutated file a real file, the output `out/x.h5`):

  - parameter mutations of the real params/*.toml files and of the scale file, sampled over the
    stages (pack, bond, calibrate, survey, impact, label, fit) and the files each reads: wrong
    type, missing key, unknown key, NaN, +inf, -inf, 0, negative, huge (1e30, 1e308; 1e9 and the
    largest int64 for integers), tiny (1e-30; 1 for integers), duplicated key, an empty file,
    binary garbage, an unknown section; same values written differently (must change nothing);
  - impact command-line values (--speed, --weibull-shape, --realization);
  - the design reader (the Makefile's recipe of design.mk: fragsim-params --design) on mutated
    [design] keys;
  - HDF5 mutations of each stage's input artifacts: truncation, bit flips in a dataset's data,
    a foreign artifact (another kind), a missing dataset or attribute, a wrong shape, NaN, a
    wrong units attribute (those four also with the content hash recomputed, as a faulty writer
    would leave them, so that only the reader's own checks can see them), an empty file, a
    directory, a missing path, and a repacked copy (same content: must change nothing);
  - files an earlier run left in the output folder: a stale temporary of the same target (every
    stage; it must be removed and the result be the good one), and for the impact a checkpoint
    that is empty, garbage, another artifact, truncated or a directory (discarded, with the good
    result from step 0, or refused naming it).

Verdict per case. PASS only for
  - a refusal: exit status 1 or 2, stderr names the file (the mutated parameter file or the HDF5
    path, as given) and the key (its dotted name in the file, or its last component) or the
    dataset/attribute where one is at fault, and the output folder holds no file afterwards; or
  - a legitimate result: exit 0, fragsim-verify passes the output, the parameters recorded in its
    provenance (@params_toml) are exactly those of the files as mutated (the value was used, not
    replaced; NaN or inf is never legitimate), the recorded sphere parameters describe the
    particles it holds, its figures are finite and physically possible (agglomerate inside its
    box and compacted (solid fraction > 0.45 inside its rms radius), specimen solid fraction in
    [0.3, 0.8] with >= 20 spheres, impact energy balance <= 0.1
    with a force pulse recorded), no temporary or checkpoint is left; where the mutation cannot
    change the result (same recorded parameters, a key the stage does not read, a repacked input,
    a damaged part of an input the stage does not read), the output is bit-identical to the good
    one (content hash; for an input changed in place, every dataset and attribute but the
    input's recorded hash).
Never: a signal, a timeout ("runs without end"), another exit status, exit 0 without a
legitimate result, a refusal that names neither file nor key, a left-over output file.

Prints one line per case, then a summary with the failures by category; exit 1 when any case
fails, 77 (ctest SKIP_RETURN_CODE) when cases failed but the executables were rebuilt meanwhile.
Runs under /usr/bin/python3 (Debian's h5py and numpy).
"""
import argparse
import errno
import math
import os
import random
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import tomllib

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import artifact_checks  # noqa: E402  (content_hash: docs/artifacts.md section 5)

SEED = 20261217
SKIP_RC = 77
INT64_MAX = 9223372036854775807

# ---------------------------------------------------------------------------------------------
# The stages: the parameter files each reads (as the Makefile gives them), its other arguments,
# and the good artifact it makes from the good inputs.

STAGE_FILES = {
    'pack': ['particles', 'packing'],
    'bond': ['particles', 'beams', 'bonding'],
    'calibrate': ['particles', 'beams', 'calibrate'],
    'survey': ['particles', 'beams', 'calibrate'],
    'impact': ['particles', 'impact'],
    'label': ['analysis'],
    'fit': ['analysis'],
}
SURVEY_FLAGS = ['--bending-variant', 'printed', '--strain-term', 'squared', '--hertz-between-bonded', '1']
IMPACT_FLAGS = ['--speed', '120', '--realization', '0']


def stage_inputs(stage, shape='sphere'):
    """{option: good artifact name} of a stage (the order of the command line)."""
    return {'pack': {}, 'bond': {'--in': f'agg_{shape}.h5'}, 'calibrate': {'--in': 'bar.h5'},
            'survey': {'--in': 'bar.h5'}, 'impact': {'--specimen': 'sphere.h5', '--calibration': 'calibration.h5'},
            'label': {'--in': 'impact.h5'}, 'fit': {'--in': 'frag.h5'}}[stage]


def good_output(stage, shape='sphere'):
    return {'pack': f'agg_{shape}.h5', 'bond': f'{shape}.h5', 'calibrate': 'calibration.h5',
            'survey': 'survey.h5', 'impact': 'impact.h5', 'label': 'frag.h5', 'fit': 'fit.h5'}[stage]


# The good chain, in order: (stage, shape, output)
CHAIN = [('pack', 'sphere'), ('bond', 'sphere'), ('pack', 'bar'), ('bond', 'bar'), ('calibrate', 'sphere'),
         ('survey', 'sphere'), ('impact', 'sphere'), ('label', 'sphere'), ('fit', 'sphere')]
ARTIFACTS = ['agg_sphere.h5', 'sphere.h5', 'agg_bar.h5', 'bar.h5', 'calibration.h5', 'survey.h5', 'impact.h5',
             'frag.h5', 'fit.h5']
SCALE = 'params/scale/tiny.toml'
# The survey's rates at the tiny scale: one (0.4 s rather than 5 s); read by the survey only.
# The impact at the tiny scale, shorter: 30 us (0.35 s) rather than quiet at ~54 us.
SCALE_IMPACT_MAX_TIME = '30.0e-6'
SCALE_EXTRA = '\n[calibrate]  # (test_fuzz.py: the survey at one rate)\nsurvey.strain_rates_1_s = [100.0]\n'


def stage_argv(stages_dir, stage, shape='sphere', params=None, scale=SCALE, inputs=None, extra=()):
    """The command line of a stage, relative to its case folder."""
    argv = [os.path.join(stages_dir, 'fragsim-' + stage)]
    for name in (params if params is not None else STAGE_FILES[stage]):
        argv += ['--params', f'params/{name}.toml']
    if scale is not None:
        argv += ['--scale', scale]
    argv += ['--threads', '1']
    if stage in ('pack', 'bond'):
        argv += ['--specimen', shape]
    for opt, name in (inputs if inputs is not None else stage_inputs(stage, shape)).items():
        if isinstance(name, list):
            for n in name:
                argv += [opt, n]
        else:
            argv += [opt, name]
    if stage == 'survey':
        argv += SURVEY_FLAGS
    if stage == 'impact':
        argv += IMPACT_FLAGS
    argv += list(extra)
    argv += ['-o', 'out/x.h5']
    return argv


# ---------------------------------------------------------------------------------------------
# TOML text edits (the params files: [section] headers, one `key = value` per line).

def toml_lines(text):
    """[(line index, section, key text)] of the key lines."""
    out, section = [], None
    for i, line in enumerate(text.splitlines()):
        s = line.strip()
        if s.startswith('['):
            section = s[1:s.index(']')].strip()
        elif '=' in s and not s.startswith('#'):
            out.append((i, section, s.split('=', 1)[0].strip()))
    return out


def edit_toml(text, section, key, op, value=None):
    """op: set | missing | duplicate | unknown (value: the TOML literal)."""
    lines = text.splitlines()
    for i, sec, k in toml_lines(text):
        if sec == section and k == key:
            if op == 'set':
                lines[i] = f'{key} = {value}'
            elif op == 'missing':
                del lines[i]
            elif op == 'duplicate':
                lines.insert(i + 1, lines[i])
            elif op == 'unknown':
                lines.insert(i + 1, f'{unknown_name(key)} = {value}')
            return '\n'.join(lines) + '\n'
    raise KeyError(f'{section}.{key}')


def unknown_name(key):
    return key + '_x'


def literal(v):
    if isinstance(v, bool):
        return 'true' if v else 'false'
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ('nan' if v != v else ('inf' if v > 0 else '-inf'))
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return '"' + v + '"'
    if isinstance(v, list):
        return '[' + ', '.join(literal(x) for x in v) + ']'
    raise TypeError(v)


def parse_literal(text):
    return tomllib.loads('v = ' + text)['v']


def same_value(a, b):
    """Recorded a equals b: bools only equal bools, numbers compare as floats (NaN never)."""
    if isinstance(a, bool) or isinstance(b, bool):
        return isinstance(a, bool) and isinstance(b, bool) and a == b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return float(a) == float(b)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same_value(x, y) for x, y in zip(a, b))
    return type(a) is type(b) and a == b


def has_nonfinite(v):
    if isinstance(v, float):
        return not math.isfinite(v)
    if isinstance(v, list):
        return any(has_nonfinite(x) for x in v)
    return False


def flatten(table, prefix=''):
    return artifact_checks.flatten(table, prefix)


# ---------------------------------------------------------------------------------------------
# The cases (a deterministic list: everything below depends on SEED and the source's params).

class Case:
    def __init__(self, cid, group, stage, desc, **kw):
        self.id, self.group, self.stage, self.desc = cid, group, stage, desc
        self.shape = kw.pop('shape', 'sphere')
        self.__dict__.update(kw)


# Mutation kinds of a value, by the base value's type: [(kind, TOML literal or a function of the
# base value giving it)]
def value_mutations(kind, v, rng):
    """The TOML literal of mutation `kind` of base value v, or None when it does not apply."""
    if isinstance(v, list):
        if kind == 'wrong_type':
            return rng.choice(['1.0', '"x"', '[[1.0]]', '["a", "b"]', 'true'])
        if kind == 'empty_array':
            return '[]'
        if not v or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            return None
        j = rng.randrange(len(v))
        el = value_mutations(kind, v[j], rng)
        if el is None:
            return None
        w = [literal(x) for x in v]
        w[j] = el
        return '[' + ', '.join(w) + ']'
    if isinstance(v, bool):
        return {'wrong_type': rng.choice(['1', '"yes"', '0.0'])}.get(kind)
    if isinstance(v, str):
        return {'wrong_type': rng.choice(['3', 'true', f'["{v}"]']), 'bad_name': '"' + v + 'x"',
                'empty_string': '""'}.get(kind)
    if isinstance(v, int):
        return {'wrong_type': rng.choice(['1.5', '"ten"', 'true', '[1]', '1979-05-27']), 'nan': 'nan', 'inf': 'inf',
                '-inf': '-inf', 'zero': '0', 'negative': str(-v if v > 0 else -1), 'huge': '1000000000',
                'huge_max': str(INT64_MAX), 'tiny': '1', 'same_float': f'{v}.0'}.get(kind)
    if isinstance(v, float):
        return {'wrong_type': rng.choice(['"fast"', 'true', '[1.0, 2.0]', '{ a = 1.0 }', '1979-05-27']),
                'nan': 'nan', 'inf': 'inf', '-inf': '-inf', 'zero': '0.0',
                'negative': literal(-v if v > 0 else -1.0), 'huge': '1e30', 'huge_max': '1e308', 'tiny': '1e-30',
                'same_int': str(int(v)) if v == int(v) and abs(v) < 1e15 else None,
                'same_exp': f'{v:.6e}' if float(f'{v:.6e}') == v else None}.get(kind)
    return None


VALUE_KINDS = ['wrong_type', 'missing', 'unknown', 'nan', 'inf', '-inf', 'zero', 'negative', 'huge', 'huge_max',
               'tiny', 'duplicate']
# extra kinds, one each per stage: an unknown enum name, an empty array, the same value written otherwise
EXTRA_KINDS = ['bad_name', 'empty_array', 'same_int', 'same_exp', 'same_float']


def load_params(src):
    """{stem: (text, flat {section.key: value})} of the base files, and the scale's."""
    out = {}
    for stem in ('particles', 'packing', 'beams', 'bonding', 'calibrate', 'impact', 'analysis'):
        path = os.path.join(src, 'params', stem + '.toml')
        with open(path) as f:
            text = f.read()
        out[stem] = (text, flatten(tomllib.loads(text)))
    with open(os.path.join(src, SCALE)) as f:
        text = edit_toml(f.read(), 'impact', 'scene.max_time_s', 'set', SCALE_IMPACT_MAX_TIME) + SCALE_EXTRA
    out['scale'] = (text, flatten(tomllib.loads(text)))
    return out


# The keys each stage reads (as it records them, @params_toml of its good artifact; pack and
# bond: of the sphere's, bar keys differ only in [sphere]/[bar]). Known without running anything:
# a section is read by a stage when the stage records any key of it. Out-of-scope sections:
OUT_OF_SCOPE = {  # (stage, shape): sections of its files that it does not read
    ('pack', 'sphere'): {'packing.bar'}, ('pack', 'bar'): {'packing.sphere'},
    ('bond', 'sphere'): {'bonding.bar'}, ('bond', 'bar'): {'bonding.sphere'},
    ('calibrate', 'sphere'): {'calibrate.survey'}, ('survey', 'sphere'): {'calibrate.loop'},
    ('impact', 'sphere'): {'impact.design'},
    ('label', 'sphere'): {'analysis.regimes', 'analysis.bins', 'analysis.power_law', 'analysis.combined',
                          'analysis.q3', 'analysis.two_part', 'analysis.solver', 'analysis.bootstrap'},
    ('fit', 'sphere'): set(),
}
# Files one stage reads whole (its scope is the file's section): it refuses any unknown section.
WHOLE_FILE_READERS = {'analysis': 'fit'}
# What each of these stage's runs costs, in relative units (accepted runs run the whole stage):
# The survey's command line replaces these keys of the files (it surveys them):
SURVEY_CLI_KEYS = {'beams.elastic.bending_variant', 'beams.thresholds.strain_term',
                   'particles.contacts.hertz_between_bonded'}
STAGE_REPS = {'pack': 2, 'bond': 2, 'calibrate': 2, 'survey': 1, 'impact': 2, 'label': 2, 'fit': 2}


def in_scope(stage, shape, scoped_key):
    sec = '.'.join(scoped_key.split('.')[:2])
    return sec not in OUT_OF_SCOPE[(stage, shape)]


def param_cases(src, rng):
    P = load_params(src)
    cases = []

    def add(stage, shape, group, desc, **kw):
        cases.append(Case(None, group, stage, desc, shape=shape, **kw))

    for stage in STAGE_FILES:
        reps = STAGE_REPS[stage]
        used = set()
        for rep in range(reps):
            kinds = list(VALUE_KINDS) + (EXTRA_KINDS if rep == 0 else [])
            for kind in kinds:
                shape = rng.choice(['sphere', 'sphere', 'bar']) if stage in ('pack', 'bond') else 'sphere'
                cands = []
                for stem in STAGE_FILES[stage]:
                    for k, v in P[stem][1].items():
                        scoped = f'{stem}.{k}'
                        if (kind, scoped) in used:
                            continue
                        if kind in ('missing', 'unknown', 'duplicate'):
                            lit = literal(v)
                        else:
                            lit = value_mutations(kind, v, random.Random(rng.random()))
                        if lit is None:
                            continue
                        read = in_scope(stage, shape, scoped) and scoped not in P['scale'][1] and \
                            not (stage == 'survey' and scoped in SURVEY_CLI_KEYS)
                        w = 10 if read else 1
                        cands += [(stem, k, v, lit)] * w
                if not cands:
                    continue
                stem, k, v, lit = rng.choice(cands)
                used.add((kind, f'{stem}.{k}'))
                section, key = k.split('.', 1)
                op = kind if kind in ('missing', 'unknown', 'duplicate') else 'set'
                if kind == 'unknown':
                    lit = literal(v)
                desc = {'missing': f'{stem}.toml: key {k} removed',
                        'unknown': f'{stem}.toml: unknown key {section}.{unknown_name(key)} = {lit}',
                        'duplicate': f'{stem}.toml: key {k} twice'}.get(kind, f'{stem}.toml: {k} = {lit}')
                add(stage, shape, 'param', desc, kind=kind, file=stem, section=section, key=key, op=op,
                    value=lit, base_value=v)
        # file-level: each file the stage reads, empty or garbage (alternating), and one unknown section
        for j, stem in enumerate(STAGE_FILES[stage]):
            kind = ['empty', 'garbage'][(j + len(stage)) % 2]
            add(stage, 'sphere', 'param', f'{stem}.toml: {"an empty file" if kind == "empty" else "binary garbage"}',
                kind=kind, file=stem, section=None, key=None, op=kind, value=None, base_value=None)
        stem = STAGE_FILES[stage][-1]
        sec = sorted({k.split('.')[0] for k in P[stem][1]})[0]
        add(stage, 'sphere', 'param', f'{stem}.toml: unknown section [{sec}x]', kind='unknown_section', file=stem,
            section=sec + 'x', key='typo_key', op='unknown_section', value='1.0', base_value=None)
    # the other files' file-level kind once more, for the first stage that reads each
    for stem, stage in (('particles', 'impact'), ('packing', 'pack'), ('beams', 'calibrate'),
                        ('bonding', 'bond'), ('calibrate', 'survey'), ('impact', 'impact'), ('analysis', 'fit')):
        add(stage, 'sphere', 'param', f'{stem}.toml: a duplicated section header', kind='duplicate_section',
            file=stem, section=None, key=None, op='duplicate_section', value=None, base_value=None)

    # the scale file: its keys (each read by one stage), numeric kinds and the rest
    scale_flat = P['scale'][1]
    consumer = {'packing': 'pack', 'bonding': 'bond', 'impact': 'impact', 'calibrate': 'survey'}
    kinds = ['wrong_type', 'nan', 'inf', 'zero', 'negative', 'huge', 'huge_max', 'tiny', 'unknown', 'duplicate',
             '-inf', 'missing']
    keys = sorted(scale_flat)
    rng.shuffle(keys)
    for i, kind in enumerate(kinds + kinds[:6]):
        for k in keys[i % len(keys):] + keys[:i % len(keys)]:
            v = scale_flat[k]
            stem = k.split('.')[0]
            if stem not in consumer:
                continue  # [tradeoff]: read by fragsim-params --tradeoff-design (tests/pipeline/test_tradeoff.sh)
            if kind == 'missing' and not (k.startswith('impact.design') or k == 'bonding.sphere.diameter_m'):
                continue  # the base values: the real scale's sizes (minutes); only these are cheap
            lit = literal(v) if kind in ('unknown', 'duplicate', 'missing') else \
                value_mutations(kind, v, random.Random(rng.random()))
            if lit is None:
                continue
            stage = consumer[stem]
            shape = 'bar' if '.bar.' in k else 'sphere'
            section, key = stem, k.split('.', 1)[1]
            op = kind if kind in ('missing', 'unknown', 'duplicate') else 'set'
            desc = {'missing': f'scale: key {k} removed', 'unknown': f'scale: unknown key {k}_x = {lit}',
                    'duplicate': f'scale: key {k} twice'}.get(kind, f'scale: {k} = {lit}')
            add(stage, shape, 'param', desc, kind=kind, file='scale', section=section, key=key, op=op, value=lit,
                base_value=v)
            break
    add('bond', 'sphere', 'param', 'scale: unknown section [bondnig]', kind='unknown_section', file='scale',
        section='bondnig', key='sphere.diameter_m', op='unknown_section', value='3.0e-3', base_value=None)
    # Issue 12's own cases (items 4, 6-11), as parameter mutations
    for stage, stem, k, lit, shape in [
            ('pack', 'packing', 'compaction.damping_normal', '1e6', 'sphere'),
            ('pack', 'packing', 'gas.box_volume_factor', '2.0001', 'sphere'),
            ('pack', 'packing', 'compaction.acceleration_m_s2', '1e30', 'sphere'),
            ('pack', 'packing', 'gas.speed_m_s', '1e30', 'sphere'),
            ('pack', 'packing', 'compaction.drag_rate_1_s', '1e30', 'sphere'),
            ('impact', 'particles', 'contacts.viscous_normal_1_s', '1e6', 'sphere'),
            ('impact', 'particles', 'contacts.viscous_tangential_1_s', '1e6', 'sphere'),
            ('impact', 'particles', 'spheres.density_kg_m3', '1e308', 'sphere'),
            ('impact', 'impact', 'recording.series_interval_steps', '1000000000', 'sphere'),
            ('impact', 'impact', 'scene.dt_s', '1e-15', 'sphere'),
            ('impact', 'particles', 'plate.youngs_modulus_Pa', '1e-300', 'sphere'),
            ('bond', 'bonding', 'delaunay.max_length_factor', '0.1', 'sphere'),
            ('calibrate', 'calibrate', 'test.mass_scale', '1e-30', 'sphere'),
            ('calibrate', 'calibrate', 'test.max_strain', '1e-9', 'sphere'),
            ('calibrate', 'beams', 'elastic.diameter_m', '1.0', 'sphere'),
            ('calibrate', 'calibrate', 'targets.youngs_modulus_Pa', '-7.4e9', 'sphere'),
            ('calibrate', 'calibrate', 'targets.poisson_ratio', '1.5', 'sphere')]:
        section, key = k.split('.', 1)
        add(stage, shape, 'param', f'issue 12: {stem}.toml: {k} = {lit}', kind='issue12', file=stem, section=section,
            key=key, op='set', value=lit, base_value=P[stem][1][k])
    for stage, k, lit, shape in [('pack', 'packing.compaction.min_steps', '9000', 'sphere'),
                                 ('bond', 'bonding.sphere.diameter_m', '1.0', 'sphere'),
                                 ('bond', 'bonding.sphere.diameter_m', '1e-6', 'sphere')]:
        stem, rest = k.split('.', 1)
        add(stage, shape, 'param', f'issue 12: scale: {k} = {lit}', kind='issue12', file='scale', section=stem,
            key=rest, op='set', value=lit, base_value=scale_flat[k])
    return cases


VARIANT = 'params/variants/fuzz.toml'


def variant_cases(src):
    """--variant files (applied after the scale; the keys named in full): the identity variant
    (the base files' own beam law and damping law) must change nothing; real and broken variants."""
    base = load_params(src)
    law, damping = base['beams'][1]['elastic.bending_variant'], base['particles'][1]['contacts.damping_law']
    identity = f'[beams.elastic]\nbending_variant = "{law}"\n[particles.contacts]\ndamping_law = "{damping}"\n' \
               '[impact.design]\nspeeds_m_s = [120.0]\nrealizations = 3\nweibull_shapes = [3.0]\n'
    out = []
    for stage, desc, text, key, value, kind in [
            ('bond', f'the identity variant ({law}, {damping})', identity, None, None, 'valid'),
            ('impact', f'the identity variant ({law}, {damping})', identity, None, None, 'valid'),
            ('bond', 'an empty variant', '', None, None, 'valid'),
            ('bond', 'binary garbage', None, None, None, 'garbage'),
            ('calibrate', 'strain_term = "stretching"', '[beams.thresholds]\nstrain_term = "stretching"\n',
             'beams.thresholds.strain_term', '"stretching"', 'valid'),
            ('bond', 'bending_variant = "euler_bernoulli"', '[beams.elastic]\nbending_variant = "euler_bernoulli"\n',
             'beams.elastic.bending_variant', '"euler_bernoulli"', 'valid'),
            ('bond', 'damping_law = "tsujix"', '[particles.contacts]\ndamping_law = "tsujix"\n',
             'particles.contacts.damping_law', '"tsujix"', 'bad_name'),
            ('bond', 'bending_variant = 3', '[beams.elastic]\nbending_variant = 3\n', 'beams.elastic.bending_variant',
             '3', 'wrong_type'),
            ('impact', 'density_kg_m3 = nan', '[particles.spheres]\ndensity_kg_m3 = nan\n',
             'particles.spheres.density_kg_m3', 'nan', 'nan'),
            ('impact', 'scene.dt_s = -1e-8', '[impact.scene]\ndt_s = -1e-8\n', 'impact.scene.dt_s', '-1e-8', 'negative'),
            ('label', 'cracks.theta_bins = 0', '[analysis.cracks]\ntheta_bins = 0\n', 'analysis.cracks.theta_bins', '0',
             'zero'),
            ('fit', 'bootstrap.confidence = 1e30', '[analysis.bootstrap]\nconfidence = 1e30\n',
             'analysis.bootstrap.confidence', '1e30', 'huge'),
            ('bond', 'a duplicated key', '[beams.elastic]\nbending_variant = "printed"\nbending_variant = "printed"\n',
             'beams.elastic.bending_variant', None, 'duplicate'),
            ('impact', 'design.realizations = true (the stage does not read [design])',
             '[impact.design]\nrealizations = true\n', 'impact.design.realizations', 'true', 'design'),
            ('pack', 'an unknown section [particles.contact]', '[particles.contact]\ndamping_law = "viscous"\n',
             'particles.contact', None, 'unknown')]:
        out.append(Case(None, 'variant', stage, f'{stage} --variant: {desc}', text=text, vkey=key, value=value,
                        kind=kind))
    return out


def cli_cases():
    out = []
    for opt, val in [('--speed', 'nan'), ('--speed', 'inf'), ('--speed', '0'), ('--speed', '-120'),
                     ('--speed', '1e30'), ('--speed', '1e-30'), ('--weibull-shape', '0'),
                     ('--weibull-shape', 'nan'), ('--weibull-shape', '1e308'), ('--weibull-shape', '-3'),
                     ('--realization', str(INT64_MAX)), ('--realization', '-1')]:
        out.append(Case(None, 'cli', 'impact', f'impact {opt} {val}', opt=opt, value=val))
    return out


def design_cases():
    """The design reader: the scale's [impact] design.* (tiny overrides speeds, realizations and
    shapes) and impact.toml's [design]."""
    out = []
    for where, key, lit in [('scale', 'design.realizations', 'true'), ('scale', 'design.realizations', '0'),
                            ('scale', 'design.realizations', '1.5'), ('scale', 'design.realizations', '2'),
                            ('scale', 'design.speeds_m_s', '[100.0, 100.0001]'),
                            ('scale', 'design.speeds_m_s', '[1234567.8]'), ('scale', 'design.speeds_m_s', '[true]'),
                            ('scale', 'design.speeds_m_s', '[nan]'), ('scale', 'design.speeds_m_s', '[inf]'),
                            ('scale', 'design.speeds_m_s', '[90.0, 120.0]'),
                            ('scale', 'design.weibull_shapes', '[3.0, 3.0000001]'),
                            ('scale', 'design.weibull_shapes', '[nan]'),
                            ('base', 'design.two_part_speed_m_s', 'inf'),
                            ('base', 'design.two_part_speed_m_s', '"fast"')]:
        out.append(Case(None, 'design', 'design', f'design: {where}: {key} = {lit}', where=where, key=key,
                        op='set', value=lit))
    out.append(Case(None, 'design', 'design', 'design: impact.toml: unknown key design.realisations = 3',
                    where='base', key='design.realisations', op='unknown', value='3'))
    for kind in ('empty', 'garbage', 'absent'):
        out.append(Case(None, 'design', 'design', f'design: impact.toml: {kind}', where='base', key=None, op=kind,
                        value=None))
    return out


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


def control_cases():
    out = []
    for stage, shape in CHAIN:
        out.append(Case(None, 'control', stage, f'{stage} ({shape}): no mutation (bit-identical)', shape=shape))
    return out


# Files left in the output folder by an earlier run (issue 12 items 1 and 12): a stale temporary of
# the same target must be removed and the run must give the good result; a checkpoint that is no
# checkpoint of this run must be discarded (the run from step 0 gives the good result) or refused
# naming it.
STALE = {'tmp': 'x.h5.tmp.999999', 'ckpt_tmp': 'x.h5.ckpt.tmp.999999', 'ckpt_empty': 'x.h5.ckpt',
         'ckpt_garbage': 'x.h5.ckpt', 'ckpt_foreign': 'x.h5.ckpt', 'ckpt_truncated': 'x.h5.ckpt',
         'ckpt_dir': 'x.h5.ckpt'}


def stale_cases():
    out = []
    for stage, shape in CHAIN:
        if stage != 'survey':
            out.append(Case(None, 'stale', stage, f'{stage} ({shape}): a stale temporary out/x.h5.tmp.999999',
                            shape=shape, what='tmp'))
    for what, desc in [('ckpt_tmp', 'a stale checkpoint temporary'), ('ckpt_empty', 'an empty checkpoint'),
                       ('ckpt_garbage', 'a checkpoint of garbage'),
                       ('ckpt_foreign', 'a checkpoint that is an impact artifact'),
                       ('ckpt_truncated', 'a checkpoint that is half a specimen'),
                       ('ckpt_dir', 'a directory where the checkpoint goes')]:
        out.append(Case(None, 'stale', 'impact', f'impact: {desc} (out/{STALE[what]})', what=what))
    return out


def all_cases(src):
    rng = random.Random(SEED)
    cases = control_cases() + param_cases(src, rng) + cli_cases() + design_cases() + h5_cases(rng) + stale_cases() + \
        variant_cases(src)
    for i, c in enumerate(cases):
        tag = {'control': 'none', 'param': getattr(c, 'kind', ''), 'cli': 'cli', 'design': 'design',
               'h5': c.mut[0] if c.group == 'h5' else '', 'stale': 'stale', 'variant': 'variant'}[c.group]
        if c.group == 'param':
            target = (('scale:' if c.file == 'scale' else c.file + '.') + (f'{c.section}.{c.key}' if c.key else '')
                      ).rstrip('.')
        elif c.group == 'h5':
            target = c.opt.lstrip('-') + ':' + c.good + (':' + str(c.mut[1]) if len(c.mut) > 1 else '')
        elif c.group == 'cli':
            target = c.opt.lstrip('-') + '=' + c.value
        elif c.group == 'design':
            target = f'{c.where}:{c.key or c.op}'
        elif c.group == 'variant':
            target = f'{c.kind}:{c.vkey or ""}'.rstrip(':')
        elif c.group == 'stale':
            target = f'{c.shape}:{c.what}' if c.stage in ('pack', 'bond') else c.what
        else:
            target = c.shape
        c.id = f'{i:03d}-{c.stage}-{tag}-{target}'.replace(' ', '')
    return cases


# ---------------------------------------------------------------------------------------------
# Running

class Runner:
    def __init__(self, stages, src, work, timeout_cap):
        self.stages, self.src, self.work = stages, src, work
        self.base = os.path.join(work, 'base')
        self.timeout_cap = timeout_cap
        self.base_time = {}
        self.P = load_params(src)

    def run(self, argv, cwd, timeout):
        """(rc or None on timeout, stdout, stderr, seconds); retries an executable being relinked."""
        for attempt in range(4):
            t0 = time.monotonic()
            try:
                p = subprocess.Popen(argv, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     start_new_session=True)
            except OSError as e:
                if e.errno in (errno.ETXTBSY, errno.ENOENT, errno.EACCES) and attempt < 3 and argv[0].startswith(self.stages):
                    print(f'  (cannot start {argv[0]}: {e}; the build may be relinking it: waiting 30 s)', flush=True)
                    time.sleep(30)
                    continue
                raise
            try:
                out, err = p.communicate(timeout=timeout)
                return p.returncode, out.decode(errors='replace'), err.decode(errors='replace'), \
                    time.monotonic() - t0
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                out, err = p.communicate()
                return None, out.decode(errors='replace'), err.decode(errors='replace'), time.monotonic() - t0

    def write_params(self, folder, scale_text=None):
        os.makedirs(os.path.join(folder, 'params', 'scale'), exist_ok=True)
        for stem, (text, _) in self.P.items():
            path = os.path.join(folder, SCALE if stem == 'scale' else f'params/{stem}.toml')
            with open(path, 'w') as f:
                f.write(text)
        # params/tradeoff.toml, unmutated: no stage here reads it, but the scale's [tradeoff] section
        # is skipped only beside the base file it belongs to (as in params/)
        shutil.copyfile(os.path.join(self.src, 'params', 'tradeoff.toml'), os.path.join(folder, 'params', 'tradeoff.toml'))

    def make_base(self):
        os.makedirs(self.base)
        self.write_params(self.base)
        for stage, shape in CHAIN:
            out = good_output(stage, shape)
            argv = stage_argv(self.stages, stage, shape)
            argv[-1] = out
            rc, _, err, dt = self.run(argv, self.base, 300)
            if rc != 0:
                sys.exit(f'FAIL: fuzz: the good {out} could not be made ({stage}, exit {rc}):\n{err[-2000:]}')
            self.base_time[stage] = max(self.base_time.get(stage, 0), dt)
            print(f'  good {out}: {dt:.2f} s', flush=True)
        self.base_params, self.base_hash = {}, {}
        for name in ARTIFACTS:
            with h5py.File(os.path.join(self.base, name), 'r') as f:
                self.base_params[name] = flatten(tomllib.loads(f['provenance'].attrs['params_toml']))
                self.base_hash[name] = f['provenance'].attrs['content_hash']

    def timeout(self, stage):
        return min(self.timeout_cap, max(10.0, 10 * self.base_time.get(stage, 1.0)))

    def case_folder(self, case):
        d = os.path.join(self.work, 'cases', folder_name(case.id))
        os.makedirs(os.path.join(d, 'out'))
        os.makedirs(os.path.join(d, 'params', 'scale'))
        for name in ARTIFACTS:
            os.symlink(os.path.join(self.base, name), os.path.join(d, name))
        return d

    # -- the case's files and command line; returns (argv, expectations) --
    def prepare(self, case, d):
        if case.group == 'control':
            self.write_params(d)
            return stage_argv(self.stages, case.stage, case.shape), {}
        if case.group == 'cli':
            self.write_params(d)
            argv = stage_argv(self.stages, 'impact', extra=[])
            i = argv.index(case.opt) if case.opt in argv else None
            if i is not None:
                argv[i + 1] = case.value
            else:
                argv[-2:-2] = [case.opt, case.value]
            return argv, {'needles': [[case.opt]], 'labels': ['option']}
        if case.group == 'param':
            return self.prepare_param(case, d)
        if case.group == 'variant':
            self.write_params(d)
            os.makedirs(os.path.join(d, 'params', 'variants'), exist_ok=True)
            with open(os.path.join(d, VARIANT), 'wb') as f:
                f.write(case.text.encode() if case.text is not None else
                        bytes(random.Random(SEED + 1).randrange(256) for _ in range(512)))
            needles = [[VARIANT]]
            if case.vkey:
                needles.append([case.vkey, case.vkey.split('.', 1)[1], case.vkey.split('.')[-1]])
            return stage_argv(self.stages, case.stage, extra=['--variant', VARIANT]), {'needles': needles}
        if case.group == 'design':
            return self.prepare_design(case, d)
        if case.group == 'stale':
            self.write_params(d)
            path = os.path.join(d, 'out', STALE[case.what])
            if case.what in ('tmp', 'ckpt_tmp'):
                shutil.copyfile(os.path.join(self.base, good_output(case.stage, case.shape)), path)
                with open(path, 'r+b') as f:
                    f.truncate(os.path.getsize(path) // 3)  # a write cut short
            elif case.what == 'ckpt_empty':
                open(path, 'w').close()
            elif case.what == 'ckpt_garbage':
                with open(path, 'wb') as f:
                    f.write(bytes(random.Random(SEED).randrange(256) for _ in range(4096)))
            elif case.what == 'ckpt_foreign':
                shutil.copyfile(os.path.join(self.base, 'impact.h5'), path)
            elif case.what == 'ckpt_truncated':
                shutil.copyfile(os.path.join(self.base, 'sphere.h5'), path)
                with open(path, 'r+b') as f:
                    f.truncate(os.path.getsize(path) // 2)
            elif case.what == 'ckpt_dir':
                os.makedirs(path)
            return stage_argv(self.stages, case.stage, case.shape), \
                {'needles': [['x.h5.ckpt']], 'labels': ['checkpoint'], 'planted': STALE[case.what]}
        return self.prepare_h5(case, d)

    def prepare_param(self, case, d):
        self.write_params(d)
        rel = SCALE if case.file == 'scale' else f'params/{case.file}.toml'
        path = os.path.join(d, rel)
        text = self.P[case.file][0]
        rng = random.Random(SEED + hash_id(case.id))
        if case.op == 'empty':
            new = b''
        elif case.op == 'garbage':
            new = bytes(rng.randrange(256) for _ in range(512))
        elif case.op == 'duplicate_section':
            first = next(sec for _, sec, _ in toml_lines(text))
            new = (text + f'\n[{first}]\n').encode()
        elif case.op == 'unknown_section':
            new = (text + f'\n[{case.section}]\n{case.key} = {case.value}\n').encode()
        else:
            new = edit_toml(text, case.section, case.key, case.op, case.value).encode()
        with open(path, 'wb') as f:
            f.write(new)
        needles = [[rel]]
        if case.file == 'scale' and case.op == 'missing':
            needles = [[rel, f'params/{case.section}.toml']]  # the value now comes from the base file
        if case.op in ('set', 'missing', 'duplicate'):
            dotted = case.key if case.file == 'scale' else f'{case.section}.{case.key}'
            needles.append([dotted, case.key.split('.')[-1]])
        elif case.op == 'unknown':
            needles.append([unknown_name(case.key).split('.')[-1]])
        elif case.op == 'unknown_section':
            needles.append([case.section])
        return stage_argv(self.stages, case.stage, case.shape), {'needles': needles}

    def prepare_design(self, case, d):
        self.write_params(d)
        base = os.path.join(d, 'params/impact.toml')
        scale = os.path.join(d, SCALE)
        if case.where == 'scale':
            rel, path, section, key = SCALE, scale, 'impact', case.key
        else:
            rel, path, section, key = 'params/impact.toml', base, 'design', (case.key or '.').split('.', 1)[1]
        if case.op == 'empty':
            open(path, 'w').close()
        elif case.op == 'garbage':
            with open(path, 'wb') as f:
                f.write(bytes(random.Random(SEED).randrange(256) for _ in range(512)))
        elif case.op == 'absent':
            os.remove(path)
        elif case.op == 'unknown':
            with open(path) as f:
                text = f.read()
            with open(path, 'w') as f:
                f.write(edit_toml(text, 'design', 'realizations', 'set', '36').replace(
                    'realizations = 36', f'realizations = 36\n{key} = {case.value}'))
        else:
            with open(path) as f:
                text = f.read()
            with open(path, 'w') as f:
                f.write(edit_toml(text, section, key, 'set', case.value))
        os.symlink(os.path.join(self.src, 'pipeline'), os.path.join(d, 'pipeline'))
        argv = design_command(self.src, self.stages)
        needles = [[rel]]
        if case.key:
            needles.append([case.key.split('.')[-1]])
        return argv, {'needles': needles}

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
                open(path, 'w').close()
            elif m[0] == 'repack':
                repack(src, path)
            else:
                shutil.copyfile(src, path)
            if m[0] == 'truncate':
                size = os.path.getsize(path)
                with open(path, 'r+b') as f:
                    f.truncate({'half': size // 2, 'minus1': size - 1, 'small': 512}[m[1]])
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

    # -- the verdict --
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

    def judge_design(self, case, d, rc, err, expect):
        left = sorted(os.listdir(os.path.join(d, 'out')))
        if rc in (1, 2) and left:
            return False, f'refused (rc {rc}) but left {left}', 'refusal leaves an output file'
        if rc in (1, 2):
            if 'Traceback' in err:
                return False, f'refused (rc {rc}) with a Python traceback', 'design: traceback'
            missing = [g for g in expect['needles'] if not any(n in err for n in g)]
            if missing:
                names = ' and '.join('/'.join(repr(n) for n in g) for g in missing)
                return False, f'refused (rc {rc}) without naming {names}', refusal_category(expect, missing, err)
            return True, f'refused (rc {rc})', None
        if rc != 0:
            return False, f'exit status {rc}' + (' (traceback)' if 'Traceback' in err else ''), \
                'unexpected exit status'
        # accepted: the design as make sees it must hold exactly the values given
        target = os.path.join(d, 'out', 'design.mk')
        with open(target if os.path.exists(target) else os.path.join(d, 'stdout.txt')) as f:
            mk = dict(line.split(' := ', 1) for line in f.read().splitlines() if ' := ' in line)
        if not mk:
            return False, 'accepted, but wrote no design (no SPEEDS := ... line)', 'accepted: design'
        given = self.design_values(d)
        problems = []
        if given is None:
            return False, 'accepted a design file tomllib cannot read', 'accepted: invalid design file'
        speeds = mk.get('SPEEDS', '').split()
        if len(set(speeds)) != len(speeds):
            problems.append(f'design: duplicate speed targets {speeds}')
        try:
            vals = [float(s) for s in speeds]
        except ValueError:
            vals = []
        if not (isinstance(given.get('speeds_m_s'), list) and len(vals) == len(given['speeds_m_s']) and
                all(not isinstance(g, bool) and isinstance(g, (int, float)) and math.isfinite(g) and float(g) == v
                    for g, v in zip(given['speeds_m_s'], vals))):
            problems.append(f'design: speeds {given.get("speeds_m_s")!r} became {speeds}')
        n = given.get('realizations')
        if isinstance(n, bool) or not isinstance(n, int) or n < 1 or mk.get('REALIZATIONS', '').strip() != str(n):
            problems.append(f'design: realizations {n!r} became {mk.get("REALIZATIONS")!r}')
        shapes = mk.get('SHAPES', '').split()
        try:
            svals = [float(s) for s in shapes]
        except ValueError:
            svals = []
        gs = given.get('weibull_shapes')
        if len(set(shapes)) != len(shapes) or not (isinstance(gs, list) and len(svals) == len(gs) and all(
                not isinstance(g, bool) and isinstance(g, (int, float)) and math.isfinite(g) and float(g) == v
                for g, v in zip(gs, svals))):
            problems.append(f'design: shapes {gs!r} became {shapes}')
        tp = given.get('two_part_speed_m_s')
        if isinstance(tp, float) and not math.isfinite(tp) or isinstance(tp, (str, bool)):
            problems.append(f'design: two_part_speed_m_s = {tp!r} accepted')
        if case.op == 'unknown':
            problems.append('design: an unknown key accepted')
        if problems:
            return False, 'accepted: ' + '; '.join(problems), 'accepted: design'
        return True, 'accepted, checked', None

    def design_values(self, d):
        try:
            with open(os.path.join(d, 'params/impact.toml'), 'rb') as f:
                design = dict(tomllib.load(f)['design'])
            with open(os.path.join(d, SCALE), 'rb') as f:
                design.update(tomllib.load(f).get('impact', {}).get('design', {}))
            return design
        except (OSError, tomllib.TOMLDecodeError, KeyError, UnicodeDecodeError):
            return None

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

    def expected_params(self, case, base_params):
        """The parameters the stage should record after the mutation, and a reason why no
        acceptance is legitimate (or None)."""
        exp = dict(base_params)
        if case.group in ('control', 'stale'):
            return exp, None
        if case.group == 'variant':
            if case.kind in ('garbage', 'duplicate', 'unknown'):
                return exp, f'a broken variant file accepted: {case.desc}'
            if case.vkey and case.vkey in exp:
                if case.kind in ('wrong_type', 'bad_name'):
                    return exp, f'a broken variant file accepted: {case.desc}'
                exp[case.vkey] = parse_literal(case.value)
            return exp, None
        if case.group == 'cli':
            key = {'--speed': 'cli.speed_m_s', '--weibull-shape': 'cli.weibull_shape',
                   '--realization': 'cli.realization'}[case.opt]
            try:
                exp[key] = int(case.value) if key == 'cli.realization' else float(case.value)
            except ValueError:
                return exp, 'accepted a malformed command-line value'
            return exp, None
        if case.op in ('empty', 'garbage', 'duplicate', 'duplicate_section'):
            return exp, f'invalid TOML accepted: {case.desc}'
        if case.file == 'scale':
            scoped = f'{case.section}.{case.key}'
        else:
            scoped = f'{case.file}.{case.section}.{case.key}'
        read = in_scope(case.stage, case.shape, scoped) and (scoped in base_params or case.op == 'unknown'
                                                              or case.op == 'unknown_section')
        if case.op == 'unknown_section':
            # A file one stage reads whole (fit: all of analysis.toml) has that stage refuse an
            # unknown section; the others (label) must then change nothing. Elsewhere no stage
            # would catch it: accepting it fails.
            whole = WHOLE_FILE_READERS.get(case.file)
            if whole and whole != case.stage:
                return exp, None
            return exp, f'unknown section [{case.section}] accepted'
        if case.op == 'unknown':
            if read:
                return exp, f'unknown key accepted: {case.section}.{unknown_name(case.key)}'
            return exp, None  # a section the stage does not read: must change nothing
        if not read:
            return exp, None
        overridden = (case.file != 'scale' and scoped in self.P['scale'][1]) or \
            (case.stage == 'survey' and scoped in SURVEY_CLI_KEYS)
        if overridden:
            return exp, None  # the scale's value wins: nothing may change
        if case.op == 'missing':
            if case.file == 'scale':
                exp[scoped] = self.P[case.section][1][case.key]
            # a base file's key removed: only a default equal to the documented value is legitimate
            return exp, None
        if getattr(case, 'kind', '') in ('wrong_type', 'bad_name'):
            return exp, f'a {"wrong type" if case.kind == "wrong_type" else "name that is no choice"} accepted: ' \
                        f'{scoped} = {case.value}'
        exp[scoped] = parse_literal(case.value)
        return exp, None

    def run_case(self, case):
        d = self.case_folder(case)
        argv, expect = self.prepare(case, d)
        timeout = self.timeout(case.stage) if case.stage in self.base_time else 20.0
        rc, out, err, dt = self.run(argv, d, timeout)
        with open(os.path.join(d, 'stdout.txt'), 'w') as f:
            f.write(out)
        with open(os.path.join(d, 'stderr.txt'), 'w') as f:
            f.write(err)
        with open(os.path.join(d, 'command.txt'), 'w') as f:
            f.write(' '.join(argv) + '\n')
        ok, outcome, cat = self.judge(case, d, rc, err, expect)
        return ok, outcome, cat, dt, first_line(err), argv


def design_command(src, stages):
    """The design reader's command line as the Makefile runs it (pipeline/impact.mk, the recipe of
    $(DATA)/design.mk), at this scale and without a variant, run from a case folder, writing
    out/design.mk (or its stdout, for a recipe that redirects it)."""
    default = ['/usr/bin/python3', 'pipeline/design.py', 'params/impact.toml', SCALE]
    try:
        with open(os.path.join(src, 'pipeline', 'impact.mk')) as f:
            text = f.read()
    except OSError:
        return default
    m = re.search(r'^\$\(DATA\)/design\.mk:.*\n\t[+@-]*(.*)$', text, re.M)
    if not m:
        return default
    cmd = re.sub(r'\$\(if \$\(VARIANT_FILE\),[^()]*(\$\(VARIANT_FILE\))?[^()]*\)', '', m.group(1))
    cmd = re.sub(r'\s*>\s*\$@\.tmp\s*&&\s*mv \$@\.tmp \$@\s*$', '', cmd)  # to stdout
    for var, value in (('$(SCALE_FILE)', SCALE), ('$(VARIANT_FILE)', ''), ('$(OVERLAY_FLAGS)', ''), ('$(BIN)', stages),
                       ('$(BUILD)', os.path.dirname(stages)), ('$@', 'out/design.mk')):
        cmd = cmd.replace(var, value)
    return default if '$' in cmd or '>' in cmd else shlex.split(cmd)


def refusal_category(expect, missing, err):
    """'refusal names no file', '... no key', '... no file and no key', '... no option', ..."""
    needles = expect['needles']
    labels = expect.get('labels', ['file', 'key'])
    gone = [labels[i] for i, g in enumerate(needles) if g in missing]
    other = ' (it blames another parameter file)' if labels[0] == 'file' and 'file' in gone and \
        ('params/' in err or '.toml' in err) else ''
    return 'refusal names no ' + ' and no '.join(gone) + other


def folder_name(cid):
    return cid.replace('/', '_').replace(':', '_').replace('@', '_')


def hash_id(s):
    return sum((i + 1) * ord(ch) for i, ch in enumerate(s))


def first_line(err):
    lines = [x for x in err.splitlines() if x.strip() and '%' not in x]
    for x in lines:
        if 'error' in x.lower() or 'refus' in x.lower():
            return x.strip()
    return lines[0].strip() if lines else ''


def target_name(t):
    return t.split('@')[-1] if '@' in t else t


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
    h = artifact_checks.content_hash(path)
    with h5py.File(path, 'r+') as f:
        f['provenance'].attrs['content_hash'] = h


def differing_items(a, b):
    """Datasets and attributes of a and b that differ, but the provenance's created_utc,
    content_hash and inputs (an input changed in place has another hash)."""
    with h5py.File(a, 'r') as fa, h5py.File(b, 'r') as fb:
        ia, ib = artifact_checks.all_items(fa), artifact_checks.all_items(fb)
    skip = {'A provenance@created_utc', 'A provenance@content_hash', 'A provenance@inputs'}
    return sorted(k for k in set(ia) | set(ib) if k not in skip and (k not in ia or k not in ib or
                                                                      not equal_item(ia[k], ib[k])))


def equal_item(x, y):
    return x == y if not isinstance(x, tuple) else (isinstance(y, tuple) and x == y)


def plausibility(f, base, good):
    """Physically impossible or non-finite results (list of 'implausible result: ...')."""
    bad = []
    for name in artifact_checks.datasets(f):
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


# ---------------------------------------------------------------------------------------------

def exe_stamp(stages):
    out = []
    for s in list(STAGE_FILES) + ['verify']:
        try:
            st = os.stat(os.path.join(stages, 'fragsim-' + s))
            out.append((s, st.st_ino, st.st_mtime_ns))
        except OSError:
            out.append((s, None, None))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('stages', help='the stage executables\' folder')
    ap.add_argument('src', help='the source folder')
    ap.add_argument('--list', action='store_true', help='print the cases only')
    ap.add_argument('--only', default=None, help='run the cases whose id holds this substring')
    ap.add_argument('--keep', action='store_true', help='keep the scratch folder')
    ap.add_argument('--timeout', type=float, default=30.0, help='most seconds per case (default 30; '
                    'each stage gets max(10, 10 x its good run), at most this)')
    a = ap.parse_args()
    stages, src = os.path.abspath(a.stages), os.path.abspath(a.src)
    cases = all_cases(src)
    if a.only:
        cases = [c for c in cases if a.only in c.id]
    if a.list:
        for c in cases:
            print(f'{c.id}  {c.desc}')
        print(f'{len(cases)} cases')
        return 0
    for attempt in range(3):  # (a build relinking them: wait, twice)
        absent = [s for s in list(STAGE_FILES) + ['verify'] if not os.access(os.path.join(stages, 'fragsim-' + s),
                                                                           os.X_OK)]
        if not absent:
            break
        if attempt == 2:
            print(f'FAIL: fuzz: no executable {stages}/fragsim-{absent[0]}')
            return 1
        print(f'  (no executable {stages}/fragsim-{absent[0]} yet: waiting 30 s)', flush=True)
        time.sleep(30)
    stamp = exe_stamp(stages)
    t0 = time.monotonic()
    work = tempfile.mkdtemp(prefix='fragsim-fuzz.')
    print(f'== fuzz (stages {stages}, source {src}, scratch {work}): {len(cases)} cases', flush=True)
    results = []
    try:
        r = Runner(stages, src, work, a.timeout)
        r.make_base()
        print(f'  (good artifacts in {time.monotonic() - t0:.1f} s)', flush=True)
        for c in cases:
            try:
                ok, outcome, cat, dt, line, argv = r.run_case(c)
            except Exception as e:  # noqa: BLE001  (the suite's own error: a failure, with its cause)
                ok, outcome, cat, dt, line = False, f'suite error {type(e).__name__}: {e}', 'suite error', 0.0, ''
            results.append((c, ok, cat, outcome))
            print(f'{"PASS" if ok else "FAIL"} {c.id}  {outcome} [{dt:.2f} s]' + (f'  | {line[:200]}' if line else ''),
                  flush=True)
            if ok and not a.keep:
                shutil.rmtree(os.path.join(work, 'cases', folder_name(c.id)), ignore_errors=True)
    finally:
        if a.keep:
            print(f'(kept {work})')
        else:
            shutil.rmtree(work, ignore_errors=True)
    n = len(results)
    fails = [(c, cat) for c, ok, cat, _ in results if not ok]
    refused = sum(1 for _, ok, _, o in results if ok and o.startswith('refused'))
    accepted = sum(1 for _, ok, _, o in results if ok and o.startswith('accepted'))
    print(f'== summary: {n} cases in {time.monotonic() - t0:.1f} s: {n - len(fails)} pass ({refused} refused '
          f'naming the file and the key or dataset, {accepted} accepted and checked legitimate), '
          f'{len(fails)} fail')
    cats = {}
    for c, cat in fails:
        cats.setdefault(cat, []).append(c.id)
    for cat, ids in sorted(cats.items(), key=lambda kv: -len(kv[1])):
        print(f'   {len(ids):3d} {cat}: {", ".join(ids[:6])}{" ..." if len(ids) > 6 else ""}')
    if fails:
        if exe_stamp(stages) != stamp:
            print(f'SKIP: fuzz: {len(fails)} case(s) failed, but the stage executables were rebuilt while the '
                  'suite ran: inconclusive, run it again')
            return SKIP_RC
        print(f"(reproduce one: {sys.argv[0]} {stages} {src} --only ID --keep; then cd SCRATCH/cases/ID (/, : and @ as _) && sh command.txt)")
        print(f"FAIL: fuzz: {len(fails)} of {n} cases")
        return 1
    print(f'PASS: fuzz ({n} cases)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
