"""The control and stale-file families of the fuzz suite: each stage of the good chain unmutated,
and files an earlier run left in the output folder (a stale temporary; for the impact, checkpoints
that are no checkpoint of this run)."""
import os
import shutil

from fuzz.common import CHAIN, SEED, Case, garbage_bytes, good_output, stage_argv, truncate_file, write_file


def control_cases():
    out = []
    for stage, shape in CHAIN:
        out.append(Case(None, 'control', stage, f'{stage} ({shape}): no mutation (bit-identical)', shape=shape))
    return out


# Files left in the output folder by an earlier run: a stale temporary of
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


class StaleFamily:
    """The control and stale-file cases' files (a part of the Runner)."""

    def prepare_control(self, case, d):
        self.write_params(d)
        return stage_argv(self.stages, case.stage, case.shape), {}

    def prepare_stale(self, case, d):
        self.write_params(d)
        path = os.path.join(d, 'out', STALE[case.what])
        if case.what in ('tmp', 'ckpt_tmp'):
            shutil.copyfile(os.path.join(self.base, good_output(case.stage, case.shape)), path)
            truncate_file(path, os.path.getsize(path) // 3)  # a write cut short
        elif case.what == 'ckpt_empty':
            write_file(path, b'')
        elif case.what == 'ckpt_garbage':
            write_file(path, garbage_bytes(SEED, 4096))
        elif case.what == 'ckpt_foreign':
            shutil.copyfile(os.path.join(self.base, 'impact.h5'), path)
        elif case.what == 'ckpt_truncated':
            shutil.copyfile(os.path.join(self.base, 'sphere.h5'), path)
            truncate_file(path, os.path.getsize(path) // 2)
        elif case.what == 'ckpt_dir':
            os.makedirs(path)
        return stage_argv(self.stages, case.stage, case.shape), \
            {'needles': [['x.h5.ckpt']], 'labels': ['checkpoint'], 'planted': STALE[case.what]}
