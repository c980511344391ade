#!/usr/bin/env bash
# The impact stage at the tiny scale: determinism; resume after SIGKILL ends
# bit-identical to an uninterrupted run; SIGTERM leaves a checkpoint and exits non-zero; a
# checkpoint from other parameters is refused; bad v_i and an unstable dt are refused.
# Usage: test_impact.sh STAGE_BIN_DIR SOURCE_DIR
# shellcheck disable=SC2046  # $(impact_args ...) splits into words on purpose (see pack_args in lib.sh)
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" impact "$@"
for exe in fragsim-calibrate fragsim-impact; do
  [ -x "$STAGES/$exe" ] || { echo "FAIL: $TEST_NAME: no executable $STAGES/$exe"; exit 1; }
done

cd "$TMP" || exit 1
echo "== the tiny sphere, bar and calibration in $TMP"
good_tiny_artifacts  # $P: a copy of params/; sphere.h5, bar.h5 and cal.h5 here

interruptible_impact_scale scale.toml
# impact_args [SCALE [SPEED]]: the test's impact of the tiny sphere (scale.toml, 120 m/s)
impact_args() {
  echo --params "$P/particles.toml" --params "$P/impact.toml" --scale "${1:-scale.toml}" \
    --specimen sphere.h5 --calibration cal.h5 --speed "${2:-120}" --realization 0 --threads 1
}
read -r -a IMPACT <<< "$STAGES/fragsim-impact $(impact_args)"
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
check "the cost record counts the neighbour-list builds (at least the first)" \
  grep -qE "^neighbor_builds = [1-9][0-9]*$" straight.h5.cost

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

echo "== Gear PC6: its history travels in the checkpoint (state/integrator/), resumed bit for bit"
# Half of Gear's own critical step, as the stage computes it for this specimen.
gear_critical=$(critical_step "${IMPACT[@]}" -o gear_probe.h5 --set 'impact.scene.integrator="gear_pc6"' \
  --set impact.scene.max_wall_time_s=1e-9)
check "the stage reports Gear's critical step ($gear_critical s)" test -n "$gear_critical"
gear_dt=$("$PY" -c "print(repr(0.5 * $gear_critical))")
GEAR=(--set 'impact.scene.integrator="gear_pc6"' --set "impact.scene.dt_s=$gear_dt")
impact gear_straight.h5 "${GEAR[@]}" 2>/dev/null
check "a Gear run finishes" test -e gear_straight.h5
rm -f gear_term.h5 gear_term.h5.ckpt
"${IMPACT[@]}" -o gear_term.h5 "${GEAR[@]}" 2>/dev/null &
pid=$!
for _ in $(seq 1 400); do [ -e gear_term.h5.ckpt ] && break; sleep 0.02; done
kill -TERM "$pid"
wait "$pid" 2>/dev/null || true
check "the Gear run left a checkpoint with its history" "$PY" -c "import h5py, sys
f = h5py.File('gear_term.h5.ckpt', 'r')
names = f['state'].attrs['integrator_arrays'].split(',')
widths = list(f['state/integrator_widths'][()])
expected = [f'{q}_{k}' for k in range(6) for q in ('translation', 'rotation')]
shapes_ok = all(f['state/integrator/' + n].shape[1:] == (w,) for n, w in zip(names, widths))
sys.exit(0 if names == expected and widths == [3, 4] * 6 and shapes_ok else 1)"
impact gear_term.h5 "${GEAR[@]}" 2>gear_resume.log
check "the Gear rerun resumes from the checkpoint" grep -q "resumed from" gear_resume.log
check "resumed Gear run: bit-identical to the uninterrupted one" same_artifacts gear_straight.h5 gear_term.h5

echo "== a checkpoint from other parameters is refused"
rm -f other.h5 other.h5.ckpt
"${IMPACT[@]}" -o other.h5 2>/dev/null & pid=$!
for _ in $(seq 1 200); do [ -e other.h5.ckpt ] && break; sleep 0.02; done
kill -KILL "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true
check "the interrupted run left a checkpoint" test -e other.h5.ckpt
rc=0
"$STAGES/fragsim-impact" $(impact_args scale.toml 130) -o other.h5 2>other.log || rc=$?
check "a checkpoint of v = 120 is refused for v = 130 (exit 1, got $rc)" test "$rc" -eq 1
check "the message says why" grep -q "other parameters, inputs or code" other.log
check "no target" test ! -e other.h5

echo "== bad input"
for v in -10 0 nan; do
  refused "v_i = $v" 1 "--speed|v_i > 0" impact $(impact_args scale.toml "$v")
done
scale_overlay unstable.toml impact.scene.dt_s=1.0e-6
refused "an unstable dt, named with the critical step" 1 "exceeds the critical step" impact $(impact_args unstable.toml)

echo "== the quiet time in Hertz contact times (a variant file)"
scale_overlay quiet.toml impact.scene.quiet_contact_times=0.5
rc=0; impact quiet.h5 --variant quiet.toml 2>quiet.log || rc=$?
check "a run with quiet_contact_times = 0.5 ends (exit $rc)" test "$rc" -eq 0
check "its quiet time is 0.5 Hertz contact times, and the stop rule used it" "$PY" "$SRC/tests/pipeline/checks/quiet_time.py" quiet.h5

finish
