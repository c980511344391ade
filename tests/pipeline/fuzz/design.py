"""The command-line family of the fuzz suite: the impact stage's command-line values, and the design
reader (fragsim-params --design, as the Makefile runs it) on mutated [design] keys."""
import math
import os
import re
import shlex
import tomllib

from fuzz.common import INT64_MAX, SCALE, SEED, Case, edit_toml, garbage_bytes, stage_argv, write_file
from fuzz.verdict import refusal_category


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


class CommandLineFamily:
    """The command-line and design cases' files, and the verdict on the design reader (a part of the
    Runner)."""

    def prepare_cli(self, case, d):
        self.write_params(d)
        argv = stage_argv(self.stages, 'impact', extra=[])
        i = argv.index(case.opt) if case.opt in argv else None
        if i is not None:
            argv[i + 1] = case.value
        else:
            argv[-2:-2] = [case.opt, case.value]
        return argv, {'needles': [[case.opt]], 'labels': ['option']}

    def prepare_design(self, case, d):
        self.write_params(d)
        base = os.path.join(d, 'params/impact.toml')
        scale = os.path.join(d, SCALE)
        if case.where == 'scale':
            rel, path, section, key = SCALE, scale, 'impact', case.key
        else:
            rel, path, section, key = 'params/impact.toml', base, 'design', (case.key or '.').split('.', 1)[1]
        if case.op == 'empty':
            write_file(path, b'')
        elif case.op == 'garbage':
            write_file(path, garbage_bytes(SEED, 512))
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
