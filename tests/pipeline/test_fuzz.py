#!/usr/bin/python3
"""The fuzz suite: generated bad input for every stage at the tiny scale.

Usage: test_fuzz.py STAGE_BIN_DIR SOURCE_DIR [--family NAME] [--list] [--only SUBSTRING] [--keep] [--timeout S]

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
Runs under /usr/bin/python3 (Debian's h5py and numpy). The cases are generated in fuzz/ (one module
per input family: params, hdf5, design for the command line and the design reader, stale for the
control and stale-file cases; the verdict in verdict.py); --family runs one of the shares of
fuzz/runner.py FAMILIES (params_specimen, params_runs, hdf5, cli), each a ctest of its own.
"""
import argparse
import os
import shutil
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fuzz.common import SKIP_RC, STAGE_FILES, folder_name  # noqa: E402
from fuzz.runner import FAMILIES, Runner, all_cases, family_cases  # noqa: E402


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
    ap.add_argument('--family', choices=sorted(FAMILIES), default=None, help='run this share of the cases only')
    ap.add_argument('--list', action='store_true', help='print the cases only')
    ap.add_argument('--only', default=None, help='run the cases whose id holds this substring')
    ap.add_argument('--keep', action='store_true', help='keep the scratch folder')
    ap.add_argument('--timeout', type=float, default=30.0, help='most seconds per case (default 30; '
                    'each stage gets max(10, 10 x its good run), at most this)')
    a = ap.parse_args()
    stages, src = os.path.abspath(a.stages), os.path.abspath(a.src)
    cases = family_cases(all_cases(src), a.family)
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
    print(f'== fuzz{" " + a.family if a.family else ""} (stages {stages}, source {src}, scratch {work}): '
          f'{len(cases)} cases', flush=True)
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
