"""The fuzz suite's shared pieces: the stages and their good chain, the command line of a stage,
TOML text edits and value comparisons, the case record, the parameter files and what each stage
reads of them."""
import math
import os
import random
import tomllib

from artifact_lib import flatten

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


# ---------------------------------------------------------------------------------------------
# A case: its id, group (the input family), stage, description and the family's own fields.

class Case:
    def __init__(self, cid, group, stage, desc, **kw):
        self.id, self.group, self.stage, self.desc = cid, group, stage, desc
        self.shape = kw.pop('shape', 'sphere')
        self.__dict__.update(kw)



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
# The survey's command line replaces these keys of the files (it surveys them):
SURVEY_CLI_KEYS = {'beams.elastic.bending_variant', 'beams.thresholds.strain_term',
                   'particles.contacts.hertz_between_bonded'}
# Rounds of the value mutations per stage (one for the survey: its runs cost the most)
STAGE_REPS = {'pack': 2, 'bond': 2, 'calibrate': 2, 'survey': 1, 'impact': 2, 'label': 2, 'fit': 2}


def in_scope(stage, shape, scoped_key):
    sec = '.'.join(scoped_key.split('.')[:2])
    return sec not in OUT_OF_SCOPE[(stage, shape)]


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


def garbage_bytes(seed, n):
    """n bytes of binary garbage, the same for the same seed."""
    rng = random.Random(seed)
    return bytes(rng.randrange(256) for _ in range(n))


def write_file(path, data):
    """path holds exactly `data` (bytes) afterwards."""
    with open(path, 'wb') as f:
        f.write(data)


def truncate_file(path, size):
    """Cuts the file at path to `size` bytes."""
    with open(path, 'r+b') as f:
        f.truncate(size)
