"""The parameter family of the fuzz suite: mutated values, keys, sections and whole files of the
real params/*.toml and the scale file, per stage and per file it reads, and --variant files; what
each stage must then record."""
import os
import random

from fuzz.common import (INT64_MAX, SCALE, SEED, STAGE_FILES, STAGE_REPS, SURVEY_CLI_KEYS, WHOLE_FILE_READERS,
                         Case, edit_toml, garbage_bytes, hash_id, in_scope, literal, load_params, parse_literal,
                         stage_argv, toml_lines, unknown_name, write_file)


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
    # Values that would void a result (as in test_void_params.sh), as parameter mutations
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


class ParamFamily:
    """The parameter and variant cases' files and the parameters they must leave recorded (a
    part of the Runner)."""

    def prepare_param(self, case, d):
        self.write_params(d)
        rel = SCALE if case.file == 'scale' else f'params/{case.file}.toml'
        path = os.path.join(d, rel)
        text = self.P[case.file][0]
        if case.op == 'empty':
            new = b''
        elif case.op == 'garbage':
            new = garbage_bytes(SEED + hash_id(case.id), 512)
        elif case.op == 'duplicate_section':
            first = next(sec for _, sec, _ in toml_lines(text))
            new = (text + f'\n[{first}]\n').encode()
        elif case.op == 'unknown_section':
            new = (text + f'\n[{case.section}]\n{case.key} = {case.value}\n').encode()
        else:
            new = edit_toml(text, case.section, case.key, case.op, case.value).encode()
        write_file(path, new)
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

    def prepare_variant(self, case, d):
        self.write_params(d)
        os.makedirs(os.path.join(d, 'params', 'variants'), exist_ok=True)
        with open(os.path.join(d, VARIANT), 'wb') as f:
            f.write(case.text.encode() if case.text is not None else garbage_bytes(SEED + 1, 512))
        needles = [[VARIANT]]
        if case.vkey:
            needles.append([case.vkey, case.vkey.split('.', 1)[1], case.vkey.split('.')[-1]])
        return stage_argv(self.stages, case.stage, extra=['--variant', VARIANT]), {'needles': needles}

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
