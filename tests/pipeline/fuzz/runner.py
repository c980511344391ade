"""The fuzz suite's case list and its runner: the good artifacts made once, then each case in a
folder of its own, one stage process at a time."""
import errno
import os
import random
import shutil
import signal
import subprocess
import sys
import time
import tomllib

import h5py

from fuzz.common import (ARTIFACTS, CHAIN, SCALE, SEED, flatten, first_line, folder_name, good_output,
                         load_params, stage_argv)
from fuzz.design import CommandLineFamily, cli_cases, design_cases
from fuzz.hdf5 import Hdf5Family, h5_cases
from fuzz.params import ParamFamily, param_cases, variant_cases
from fuzz.stale import StaleFamily, control_cases, stale_cases
from fuzz.verdict import Verdict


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


# The ctests that share the cases out (tests/pipeline/CMakeLists.txt), each case in exactly one:
# the parameter mutations by the stage they run, the HDF5 inputs, and the rest.
FAMILIES = {
    'params_specimen': lambda c: c.group == 'param' and c.stage in ('pack', 'bond', 'calibrate'),
    'params_runs': lambda c: c.group == 'param' and c.stage in ('survey', 'impact', 'label', 'fit'),
    'hdf5': lambda c: c.group == 'h5',
    'cli': lambda c: c.group in ('control', 'cli', 'design', 'stale', 'variant'),
}


def family_cases(cases, family):
    """The cases of one family (all of them for None); every case must be in exactly one family."""
    for c in cases:
        owners = [name for name, member in FAMILIES.items() if member(c)]
        if len(owners) != 1:
            raise AssertionError(f'case {c.id} is in {len(owners)} families ({owners}), not one')
    return cases if family is None else [c for c in cases if FAMILIES[family](c)]


class Runner(ParamFamily, CommandLineFamily, Hdf5Family, StaleFamily, Verdict):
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

    # -- the case's files and command line; returns (argv, expectations) --
    def prepare(self, case, d):
        return {'control': self.prepare_control, 'param': self.prepare_param, 'variant': self.prepare_variant,
                'cli': self.prepare_cli, 'design': self.prepare_design, 'stale': self.prepare_stale,
                'h5': self.prepare_h5}[case.group](case, d)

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
