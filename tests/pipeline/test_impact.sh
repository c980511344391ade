#!/usr/bin/env bash
# The impact stage at the tiny scale (issue 4): determinism; resume after SIGKILL ends
# bit-identical to an uninterrupted run; SIGTERM leaves a checkpoint and exits non-zero; a
# checkpoint from other parameters is refused; bad v_i and an unstable dt are refused.
# Usage: test_impact.sh STAGE_BIN_DIR SOURCE_DIR
set -euo pipefail
STAGES=$(cd "$1" && pwd)
SRC=$(cd "$2" && pwd)
PY=/usr/bin/python3
TMP=$(mktemp -d "${TMPDIR:-/tmp}/fragsim-impact.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
FAILS=0
ok() { echo "  ok: $1"; }
fail() { echo "  FAIL: $1"; FAILS=$((FAILS + 1)); }
check() { local d=$1; shift; if "$@"; then ok "$d"; else fail "$d"; fi; }

P="$SRC/params"
TINY="$P/scale/tiny.toml"
cd "$TMP"
echo "== building the tiny sphere, bar and calibration in $TMP"
"$STAGES/fragsim-pack" --params "$P/particles.toml" --params "$P/packing.toml" --scale "$TINY" --specimen sphere -o agg_sphere.h5 2>/dev/null
"$STAGES/fragsim-bond" --params "$P/particles.toml" --params "$P/beams.toml" --params "$P/bonding.toml" --scale "$TINY" --specimen sphere --in agg_sphere.h5 -o sphere.h5 2>/dev/null
"$STAGES/fragsim-pack" --params "$P/particles.toml" --params "$P/packing.toml" --scale "$TINY" --specimen bar -o agg_bar.h5 2>/dev/null
"$STAGES/fragsim-bond" --params "$P/particles.toml" --params "$P/beams.toml" --params "$P/bonding.toml" --scale "$TINY" --specimen bar --in agg_bar.h5 -o bar.h5 2>/dev/null
"$STAGES/fragsim-calibrate" --params "$P/particles.toml" --params "$P/beams.toml" --params "$P/calibrate.toml" --scale "$TINY" --in bar.h5 -o calibration.h5 2>/dev/null

# A scale for this test: long enough to be interrupted, checkpoints every 200 steps.
cat > scale.toml <<'TOML'
[impact]
scene.max_time_s = 60.0e-6
scene.quiet_time_s = 20.0e-6
recording.checkpoint_interval_steps = 200
recording.snapshot_interval_steps = 500
TOML
IMPACT=("$STAGES/fragsim-impact" --params "$P/particles.toml" --params "$P/impact.toml" --scale scale.toml
        --specimen sphere.h5 --calibration calibration.h5 --speed 120 --realization 0 --threads 1)
impact() { "${IMPACT[@]}" -o "$@"; }  # impact OUT [extra args...]
# Compares every dataset and attribute of two artifacts except the creation time.
same_artifacts() {
  "$PY" "$SRC/tests/pipeline/checks/same_artifacts.py" "$1" "$2"
}

echo "== uninterrupted runs"
impact straight.h5 2>straight.log
impact again.h5 2>/dev/null
check "the run ends and breaks beams" grep -q "beams broken" straight.log
check "two runs with the same seed are bit-identical" same_artifacts straight.h5 again.h5
check "no checkpoint is left after a finished run" test ! -e straight.h5.ckpt

echo "== SIGKILL at a random moment, then resume"
# The window after the first checkpoint shrinks with every attempt that finished before the kill
# (a faster build finishes the tiny impact sooner; the last attempts kill almost at once).
window_ms=200
for attempt in 1 2 3 4 5 6 7 8; do
  rm -f killed.h5 killed.h5.ckpt
  "${IMPACT[@]}" -o killed.h5 2>/dev/null &
  pid=$!  # the stage's own pid (not a subshell's)
  # wait for the first checkpoint, then a random further delay within the window
  for _ in $(seq 1 200); do [ -e killed.h5.ckpt ] && break; sleep 0.02; done
  sleep "$(printf '0.%03d' $((RANDOM % window_ms)))"
  kill -KILL "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  if [ -e killed.h5 ]; then
    echo "    (attempt $attempt finished within ${window_ms} ms of its first checkpoint; retrying sooner)"
    window_ms=$((window_ms / 2 + 1))
    continue
  fi
  break
done
check "a killed impact leaves no target" test ! -e killed.h5
check "a killed impact leaves a checkpoint" test -e killed.h5.ckpt
impact killed.h5 2>resume.log
check "the rerun resumes from the checkpoint" grep -q "resumed from" resume.log
check "resumed artifact is bit-identical to the uninterrupted one" same_artifacts straight.h5 killed.h5
check "the resumed run's cost record says where it resumed" grep -qE "^resumed_from_step = [1-9][0-9]*$" killed.h5.cost
check "an uninterrupted run's record does not" bash -c "! grep -q resumed_from_step straight.h5.cost"
check "the cost record gives the peak memory and where the wall time went (phases >= 0, summing to at most the wall time)" \
  "$PY" -c 'import sys, tomllib
d = tomllib.load(open(sys.argv[1], "rb"))
phases = [d["phase_" + k + "_s"] for k in ("neighbors", "beams", "contacts", "integration", "recording", "checkpoints")]
sys.exit(0 if d["peak_memory_MiB"] > 0 and min(phases) >= 0 and phases[1] > 0 and sum(phases) <= d["wall_s"] else 1)' straight.h5.cost

echo "== SIGTERM writes a checkpoint and exits non-zero"
rm -f term.h5 term.h5.ckpt
"${IMPACT[@]}" -o term.h5 2>term.log &
pid=$!
for _ in $(seq 1 200); do [ -e term.h5.ckpt ] && break; sleep 0.02; done
rm -f term.h5.ckpt  # the checkpoint must come from the signal, not the periodic writer
kill -TERM "$pid"
rc=0; wait "$pid" || rc=$?
check "exit status is non-zero after SIGTERM (got $rc)" test "$rc" -ne 0
check "SIGTERM wrote a checkpoint" test -e term.h5.ckpt
check "SIGTERM left no target" test ! -e term.h5
check "the message names the checkpoint" grep -q "wrote checkpoint" term.log
impact term.h5 2>/dev/null
check "resumed after SIGTERM: bit-identical" same_artifacts straight.h5 term.h5

echo "== a checkpoint from other parameters is refused"
rm -f other.h5 other.h5.ckpt
"${IMPACT[@]}" -o other.h5 2>/dev/null & pid=$!
for _ in $(seq 1 200); do [ -e other.h5.ckpt ] && break; sleep 0.02; done
kill -KILL "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true
check "the interrupted run left a checkpoint" test -e other.h5.ckpt
rc=0
"$STAGES/fragsim-impact" --params "$P/particles.toml" --params "$P/impact.toml" --scale scale.toml \
  --specimen sphere.h5 --calibration calibration.h5 --speed 130 --realization 0 -o other.h5 2>other.log || rc=$?
check "a checkpoint of v = 120 is refused for v = 130 (exit 1, got $rc)" test "$rc" -eq 1
check "the message says why" grep -q "other parameters, inputs or code" other.log
check "no target" test ! -e other.h5

echo "== bad input"
for v in -10 0 nan; do
  rc=0; impact bad.h5 --speed "$v" 2>bad.log || rc=$?
  # the last --speed given wins (CLI11); the message must name the key
  check "v_i = $v refused (exit $rc)" test "$rc" -ne 0
  check "v_i = $v: message names --speed" grep -q -- "--speed" bad.log
  check "v_i = $v: no target" test ! -e bad.h5
done
cat > unstable.toml <<'TOML'
[impact]
scene.dt_s = 1.0e-6
TOML
rc=0
"$STAGES/fragsim-impact" --params "$P/particles.toml" --params "$P/impact.toml" --scale unstable.toml \
  --specimen sphere.h5 --calibration calibration.h5 --speed 120 --realization 0 -o bad.h5 2>bad.log || rc=$?
check "an unstable dt is refused (exit $rc)" test "$rc" -eq 1
check "the message names dt and the critical step" grep -q "exceeds the critical step" bad.log
check "no target" test ! -e bad.h5

echo "== the quiet time in Hertz contact times (a variant file)"
cat > quiet.toml <<'TOML'
[impact]
scene.quiet_contact_times = 0.5
TOML
rc=0; impact quiet.h5 --variant quiet.toml 2>quiet.log || rc=$?
check "a run with quiet_contact_times = 0.5 ends (exit $rc)" test "$rc" -eq 0
check "its quiet time is 0.5 Hertz contact times, and the stop rule used it" "$PY" "$SRC/tests/pipeline/checks/quiet_time.py" quiet.h5

if [ "$FAILS" -eq 0 ]; then echo "PASS: impact"; else echo "FAIL: impact ($FAILS checks)"; exit 1; fi
