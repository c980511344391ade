# Shared by the pipeline tests (sourced, not run). Usage in a test:
#   source "$(dirname "$0")/lib.sh" NAME "$@"      # $1: stage binary dir, $2: source dir
# Gives: STAGES, SRC, BUILD, TMP (fresh, removed on exit unless KEEP_TMP=1), PY, CHECKS,
# check DESC CMD..., expect DESC COND..., run_pack, run_bond, finish.
set -eEuo pipefail
# Idle OpenMP threads sleep, as under the Makefile: tests sharing the cores do not starve each other.
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}"

TEST_NAME=$1
if [ $# -lt 3 ]; then
  echo "usage: $0 STAGE_BIN_DIR SOURCE_DIR" >&2
  exit 2
fi
STAGES=$(cd "$2" && pwd)
SRC=$(cd "$3" && pwd)
# shellcheck disable=SC2034  # BUILD, PY, CHECKS, ...: for the tests that source this
BUILD=$(dirname "$STAGES")  # the Makefile's BIN is $(BUILD)/stages
PY=/usr/bin/python3         # Debian's, with h5py and numpy
CHECKS="$SRC/tests/pipeline/artifact_checks.py"
TINY="$SRC/params/scale/tiny.toml"
PACK_PARAMS=(--params "$SRC/params/particles.toml" --params "$SRC/params/packing.toml")
BOND_PARAMS=(--params "$SRC/params/particles.toml" --params "$SRC/params/beams.toml"
             --params "$SRC/params/bonding.toml")
FAILS=0
T0=$(date +%s%N)

for exe in fragsim-pack fragsim-bond; do
  if [ ! -x "$STAGES/$exe" ]; then
    echo "FAIL: $TEST_NAME: no executable $STAGES/$exe"
    exit 1
  fi
done

# The executables under test, as found now: if they change while a test runs (a concurrent build
# in the same build folder), its failures prove nothing -- finish() then reports it inconclusive.
exe_stamp() { stat -L -c '%n %i %.9Y' "$STAGES/fragsim-pack" "$STAGES/fragsim-bond" 2> /dev/null || true; }
EXE_STAMP=$(exe_stamp)
SKIP_RC=77  # ctest SKIP_RETURN_CODE (tests/pipeline/CMakeLists.txt)

TMP=$(mktemp -d "${TMPDIR:-/tmp}/fragsim-$TEST_NAME.XXXXXX")
cleanup() {
  local rc=$?
  # Stop what this test started and has not reaped: its own background jobs (jobs -p lists only
  # this shell's children, never a reused pid) and a make it started as a process group leader.
  local pid
  for pid in $(jobs -p); do kill -KILL "$pid" 2> /dev/null || true; done
  if [ -n "${MAKE_PGID:-}" ]; then kill -KILL -- "-$MAKE_PGID" 2> /dev/null || true; fi
  if [ "${KEEP_TMP:-0}" = 1 ]; then echo "(kept $TMP)"; else rm -rf "$TMP"; fi
  exit $rc
}
trap cleanup EXIT
trap 'echo "FAIL: $TEST_NAME: unexpected error (exit $?) at line $LINENO: $BASH_COMMAND"' ERR

echo "== $TEST_NAME (stages $STAGES, source $SRC, scratch $TMP)"

# check DESC CMD...: runs CMD, records a failure when it fails (does not stop the test).
check() {
  local desc=$1
  shift
  if "$@"; then
    echo "  ok: $desc"
  else
    echo "  FAIL: $desc"
    FAILS=$((FAILS + 1))
  fi
}
# expect DESC: like check, for a test expression: expect "x is 3" [ "$x" = 3 ]
expect() { check "$@"; }

# py ARGS...: runs artifact_checks.py; its ok/FAIL lines are printed; counts as one check.
py_check() {
  if "$PY" "$CHECKS" "$@"; then :; else
    echo "  FAIL: artifact_checks.py $1 ${2:-} (see above)"
    FAILS=$((FAILS + 1))
  fi
}

# py_quiet DESC ARGS...: runs artifact_checks.py ARGS quietly; one "ok: DESC (n checks)" line,
# or its whole output and a FAIL line.
PYQ_N=0
py_quiet() {
  local desc=$1
  shift
  PYQ_N=$((PYQ_N + 1))
  if "$PY" "$CHECKS" "$@" > "$TMP/pyq.$PYQ_N.log" 2>&1; then
    echo "  ok: $desc ($(grep -c 'ok:' "$TMP/pyq.$PYQ_N.log") checks)"
  else
    sed 's/^/  /' "$TMP/pyq.$PYQ_N.log" | grep -v '  ok:'
    echo "  FAIL: $desc"
    FAILS=$((FAILS + 1))
  fi
}

# run_pack SHAPE OUT [extra args]: the Makefile's pack command; scale $STAGE_SCALE (default
# tiny), $STAGE_THREADS threads (default 1): STAGE_THREADS=2 run_pack sphere out.h5
run_pack() {
  local shape=$1 out=$2
  shift 2
  timeout 300 "$STAGES/fragsim-pack" "${PACK_PARAMS[@]}" --scale "${STAGE_SCALE:-$TINY}" \
    --threads "${STAGE_THREADS:-1}" --specimen "$shape" -o "$out" "$@"
}
# run_bond SHAPE IN OUT [extra args]
run_bond() {
  local shape=$1 in=$2 out=$3
  shift 3
  timeout 300 "$STAGES/fragsim-bond" "${BOND_PARAMS[@]}" --scale "${STAGE_SCALE:-$TINY}" \
    --threads "${STAGE_THREADS:-1}" --specimen "$shape" --in "$in" -o "$out" "$@"
}

# scale_overlay FILE STEM.KEY=VALUE...: writes a scale (or variant) overlay FILE, each key under the
# section of its parameter file: scale_overlay "$TMP/s.toml" impact.scene.dt_s=1.0e-6
scale_overlay() {
  local file=$1 setting section last=""
  shift
  : > "$file"
  for setting in "$@"; do
    section=${setting%%.*}
    if [ "$section" != "$last" ]; then echo "[$section]" >> "$file"; last=$section; fi
    setting=${setting#*.}
    echo "${setting/=/ = }" >> "$file"
  done
}
# interruptible_impact_scale FILE: a scale whose tiny impact runs long enough to be interrupted,
# with a checkpoint every 200 steps.
interruptible_impact_scale() {
  scale_overlay "$1" impact.scene.max_time_s=60.0e-6 impact.scene.quiet_time_s=20.0e-6 \
    impact.recording.checkpoint_interval_steps=200 impact.recording.snapshot_interval_steps=500
}

# critical_step CMD...: the critical time step (s) an impact stage command reports for its own
# integrator and specimen; run it with impact.scene.max_wall_time_s tiny so that it stops after
# the probe. Empty when the stage printed none.
critical_step() {
  { "$@" 2>&1 || true; } |
    sed -n -e 's/.*(critical \([0-9.e+-]*\) s).*/\1/p' -e 's/.*exceeds the critical step \([0-9.e+-]*\) s.*/\1/p' | head -1
}

# quiet CMD...: runs CMD with its stderr in a log; prints the log's last lines if CMD fails.
QUIET_N=0
quiet() {
  QUIET_N=$((QUIET_N + 1))
  local log="$TMP/quiet.$QUIET_N.log" rc=0
  "$@" 2> "$log" || rc=$?
  if [ $rc -ne 0 ]; then
    echo "     (exit $rc; stderr:)"
    grep -v '%' "$log" | tail -5 | sed 's/^/       /'
  fi
  return $rc
}

# elapsed: seconds since the test started.
elapsed() {
  local ms=$((($(date +%s%N) - T0) / 1000000))
  printf '%d.%01d' $((ms / 1000)) $((ms % 1000 / 100))
}

# listing DIR: the names under DIR, one line.
listing() {
  if [ -d "$1" ]; then (cd "$1" && find . -mindepth 1 -printf '%P\n' | sort | tr '\n' ' '); else echo "(no folder $1)"; fi
}

finish() {
  trap - ERR
  if [ "$FAILS" -eq 0 ]; then
    echo "PASS: $TEST_NAME ($(elapsed) s)"
    exit 0
  fi
  if [ "$(exe_stamp)" != "$EXE_STAMP" ]; then
    echo "SKIP: $TEST_NAME: $FAILS check(s) failed, but the stage executables in $STAGES were" \
      "rebuilt while the test ran (a concurrent build): inconclusive, run it again ($(elapsed) s)"
    exit $SKIP_RC
  fi
  echo "FAIL: $TEST_NAME: $FAILS check(s) failed ($(elapsed) s)"
  exit 1
}

# ---- refusal cases (test_bad_input.sh, test_bad_artifacts.sh, test_void_params.sh) ---------------------------------
N=0
# refused DESC RC NEEDLES STAGE ARGS...: runs $STAGES/fragsim-STAGE ARGS... -o $TMP/out<N>/x.h5 and
# checks: exit status RC; stderr contains every '|'-separated needle (fixed strings); the
# output folder holds no file afterwards (no target, sidecar or temporary).
refused() {
  local desc=$1 want_rc=$2 needles=$3 stage=$4
  shift 4
  N=$((N + 1))
  local out="$TMP/out$N" rc=0
  timeout 120 "$STAGES/fragsim-$stage" "$@" -o "$out/x.h5" > "$TMP/stdout$N" 2> "$TMP/stderr$N" || rc=$?
  echo "-- $N. $desc"
  grep -v '%' "$TMP/stderr$N" | head -3 | sed 's/^/     stderr: /'
  expect "exit status $rc (want $want_rc)" [ "$rc" = "$want_rc" ]
  local needle missing=""
  IFS='|' read -r -a list <<< "$needles"
  for needle in "${list[@]}"; do
    grep -qF -- "$needle" "$TMP/stderr$N" || missing="$missing '$needle'"
  done
  expect "stderr names${missing:+ (MISSING:$missing)} ${needles//|/ and }" [ -z "$missing" ]
  expect "no output file ($(if [ -d "$out" ]; then listing "$out"; else echo 'no output folder'; fi))" \
    bash -c '[ ! -d "$1" ] || [ -z "$(ls -A "$1")" ]' _ "$out"
}

# A private copy of the parameter files, edited per case and restored from the source after.
P=$TMP/params
fresh_params() { rm -rf "$P" && cp -r "$SRC/params" "$P"; }
# set_value FILE SECTION KEY VALUE: sets KEY under [SECTION] of FILE (the line must exist).
set_value() {
  "$PY" "$SRC/tests/pipeline/checks/set_value.py" "$@"
}
# refused_with_value FILE SECTION KEY VALUE DESC RC NEEDLES STAGE ARGS...: `refused` on fresh
# parameters with one value set (set_value FILE SECTION KEY VALUE).
refused_with_value() {
  fresh_params
  set_value "$1" "$2" "$3" "$4"
  shift 4
  refused "$@"
}
# edit FILE SED_EXPR: changes FILE's text in place (a parameter value), with a new mtime.
# An expression that changes nothing fails the test at once: a check after it would test nothing.
edit() {
  sleep 0.01
  local before
  before=$(cat "$1")
  sed -i -e "$2" "$1"
  if [ "$before" = "$(cat "$1")" ]; then
    echo "FAIL: $TEST_NAME: edit $1 '$2' changed nothing (its pattern matched no line): the check after it would test nothing"
    exit 1
  fi
}
# refused_with_edit FILE SED_EXPR DESC RC NEEDLES STAGE ARGS...: `refused` on fresh parameters with
# FILE edited (edit FILE SED_EXPR).
refused_with_edit() {
  fresh_params
  edit "$1" "$2"
  shift 2
  refused "$@"
}
# refused_cases HOW CASES STAGE ARGS...: HOW (refused_with_edit or refused_with_value) on each case
# of the array named CASES, with exit status 1 and STAGE ARGS...: a case is FILE SED_EXPR DESC
# NEEDLES for refused_with_edit, FILE SECTION KEY VALUE DESC NEEDLES for refused_with_value.
refused_cases() {
  local how=$1 width k
  local -n cases=$2
  shift 2
  case $how in
    refused_with_edit) width=4 ;;
    refused_with_value) width=6 ;;
    *) echo "FAIL: $TEST_NAME: refused_cases: unknown HOW '$how'"; exit 1 ;;
  esac
  if (( ${#cases[@]} % width != 0 )); then
    echo "FAIL: $TEST_NAME: refused_cases: ${#cases[@]} words in the cases, not cases of $width"
    exit 1
  fi
  for ((k = 0; k < ${#cases[@]}; k += width)); do
    "$how" "${cases[@]:k:width-1}" 1 "${cases[k + width - 1]}" "$@"
  done
}
scale_value() { sed -i "s|^$1 = .*|$1 = $2|" "$P/scale/tiny.toml"; }  # a key the tiny scale sets
cal_args() { echo --params "$P/particles.toml" --params "$P/beams.toml" --params "$P/calibrate.toml" \
  --scale "$P/scale/tiny.toml" --threads 1 --in "$TMP/bar.h5"; }
# good_tiny_artifacts: fresh parameters, and good tiny specimens $TMP/sphere.h5 and $TMP/bar.h5
# (agglomerates $TMP/agg_<shape>.h5) and their calibration $TMP/cal.h5, for the later stages' cases.
good_tiny_artifacts() {
  # shellcheck disable=SC2046  # $(pack_args ...) splits into words on purpose
  fresh_params
  for shape in sphere bar; do
    check "a good tiny $shape" quiet "$STAGES/fragsim-pack" $(pack_args $shape) -o "$TMP/agg_$shape.h5"
    check "its specimen" quiet "$STAGES/fragsim-bond" $(bond_args $shape "$TMP/agg_$shape.h5") -o "$TMP/$shape.h5"
  done
  check "a good tiny calibration" quiet "$STAGES/fragsim-calibrate" $(cal_args) -o "$TMP/cal.h5"
}
pack_args() { echo --params "$P/particles.toml" --params "$P/packing.toml" --scale "$P/scale/tiny.toml" \
  --threads 1 --specimen "$1"; }
bond_args() { echo --params "$P/particles.toml" --params "$P/beams.toml" --params "$P/bonding.toml" \
  --scale "$P/scale/tiny.toml" --threads 1 --specimen "$1" --in "$2"; }
# (the paths under $TMP have no spaces, so the unquoted word splitting of these is safe)
