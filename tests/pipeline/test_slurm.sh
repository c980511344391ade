#!/usr/bin/env bash
# Pipeline test: the DAG under a real Slurm scheduler. It installs Debian's
# Slurm through the project's dependency script (pipeline/install-deps.sh --slurm), starts a
# single-node Slurm of its own (munged, slurmctld, slurmd on localhost as root, everything in its
# scratch folder, on free ports), and then:
#   1. runs the tiny DAG (specimens, calibration, the impact, its fragments, the fit) with
#      `make -j4 RUN="srun -n1 -c1 ..."` in one work tree, every stage a Slurm job, and the same
#      DAG locally (RUN empty) in another; every artifact's content hash (stored and recomputed)
#      and every parameter stamp must be equal;
#   2. cancels the impact mid-run with scancel (the impact started by make under srun, cancelled
#      once its checkpoint exists: Slurm sends SIGTERM, the stage writes a checkpoint and exits
#      non-zero), reruns the DAG through the cluster runbook's batch script
#      (sbatch --wait pipeline/slurm/fragsim.sbatch: make -jN RUN="srun -N1 -n1 -c1 --exclusive"
#      in an allocation), and checks that the impact resumed from its checkpoint (its log and its
#      cost record say so) and that every artifact ends identical to the local, uninterrupted run's.
# It stops the make under way and the daemons it started on any exit (a trap; a watchdog after a
# SIGKILL). It skips (exit 77, saying why) only when it is not root (slurmctld and slurmd run as
# root) or pipeline/install-deps.sh --slurm cannot install the packages (no package registry).
# The work trees use DATA_ROOT=data (relative), so that the input paths the artifacts record
# (part of their content hashes) are the same in both. BUILD is a scratch folder whose stages/
# links to the executables under test and whose `cmake --build` is a no-op: the make here never
# builds in the real build folder, so no lock on it is needed.
# Usage: test_slurm.sh STAGE_BIN_DIR SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" slurm "$@"

skip() {
  echo "SKIP: $TEST_NAME: $* ($(elapsed) s)"
  exit "$SKIP_RC"
}
die() {
  echo "  FAIL: $*"
  echo "FAIL: $TEST_NAME: $* ($(elapsed) s)"
  exit 1
}

# ---------------------------------------------------------------------------------------------
echo "-- pipeline/install-deps.sh --slurm (installs the optional Slurm group when missing)"
t0=$SECONDS
if [ "$(id -u)" -ne 0 ]; then
  skip "not root: this test runs slurmctld and slurmd as root (SlurmUser=root)"
fi
rc=0
"$SRC/pipeline/install-deps.sh" --slurm > "$TMP/install.log" 2>&1 || rc=$?
if [ $rc -ne 0 ]; then
  sed 's/^/     /' "$TMP/install.log" | tail -n 15
  skip "Slurm cannot be installed here: pipeline/install-deps.sh --slurm exited $rc (its last lines above)"
fi
for exe in munged mungekey munge slurmctld slurmd srun sinfo squeue scancel scontrol; do
  command -v "$exe" > /dev/null || skip "pipeline/install-deps.sh --slurm succeeded but there is no '$exe'"
done
echo "     installed: $(slurmctld -V) ($((SECONDS - t0)) s)"

# ---------------------------------------------------------------------------------------------
# The scratch build folder (see the header).
FAKE=$TMP/build
mkdir -p "$FAKE/stages" "$TMP/noop"
for exe in "$STAGES"/fragsim-*; do ln -s "$exe" "$FAKE/stages/"; done
printf 'cmake_minimum_required(VERSION 3.16)\nproject(fragsim_slurm_test_noop NONE)\n' > "$TMP/noop/CMakeLists.txt"
cmake -S "$TMP/noop" -B "$FAKE" > "$TMP/noop.log" 2>&1 || die "could not configure the no-op build folder ($(tail -1 "$TMP/noop.log"))"

# mkwork DIR: a work tree with the project's Makefile, pipeline/, params/ and paper/.
mkwork() {
  mkdir -p "$1"
  cp -p "$SRC/Makefile" "$1/"
  cp -rp "$SRC/pipeline" "$SRC/params" "$SRC/paper" "$1/"
}
WS=$TMP/slurm-run  # the DAG under Slurm
WL=$TMP/local-run  # the same DAG, local
mkwork "$WS"
mkwork "$WL"
# bg CMD...: runs CMD in a process group of its own (setsid: this shell has no job control, so
# the child is no group leader and setsid execs CMD in place: $! is the group's id) and waits for
# it. `wait` returns at once on a signal to this shell, whose trap then stops the group and the
# daemons (a foreground command would defer the trap until it ended).
bg() {
  setsid "$@" &
  note_make_group $!
  local rc=0
  wait "$MAKE_PGID" || rc=$?
  note_make_group ""
  return $rc
}
# mk DIR [make args...]: make in DIR at the tiny scale, artifacts under DIR/data/tiny.
mk() {
  local dir=$1
  shift
  bg timeout 600 make -C "$dir" --no-print-directory BUILD="$FAKE" SCALE=tiny DATA_ROOT=data JOBS=1 THREADS=1 "$@"
}
# The DAG this test runs: every stage command that takes $(RUN) but the Table 1 survey's (12
# tensile tests: minutes here, and nothing a scheduler sees differently from the calibration).
TARGETS=(fit)
IMPACT=data/tiny/impact/v120/r0.h5  # the tiny design's one impact (params/scale/tiny.toml)

# stage_count LOG: the stage commands a make ran (lines of its log that run a stage executable).
stage_count() { grep -cE "^(srun .*)?$FAKE/stages/fragsim-(pack|bond|calibrate|survey|impact|label|fit) " "$1" || true; }
# stage_names LOG: those commands' stages, sorted, comma-separated ("bond,bond,calibrate,...").
stage_names() {
  sed -nE "s#^(srun .*)?$FAKE/stages/fragsim-([a-z]+) .*#\2#p" "$1" | sort | tr '\n' ',' | sed 's/,$//'
}

# manifest DIR: "path stored-hash recomputed-hash" for every artifact (*.h5) under DIR/data, and
# "path sha256" for every parameter stamp, sorted. The content hash is the project's
# (artifact_checks.py content_hash: every dataset and attribute but the creation time).
manifest() {
  (cd "$1" && "$PY" "$SRC/tests/pipeline/checks/manifest.py" "$CHECKS")
}
# same_manifest A B: A's and B's manifests are equal, and every stored hash equals its recomputed
# one; prints the lines that differ.
same_manifest() {
  local a=$1 b=$2
  if ! diff "$a" "$b" > "$TMP/manifest.diff"; then
    sed 's/^/       /' "$TMP/manifest.diff" | head -20
    return 1
  fi
  awk 'NF == 3 && $2 != $3 { print "       stored != recomputed: " $0; bad = 1 } END { exit bad }' "$a"
}

# ---------------------------------------------------------------------------------------------
echo "-- a single-node Slurm in $TMP/slurm (munged, slurmctld, slurmd as root, on localhost)"
SL=$TMP/slurm
mkdir -p "$SL/state" "$SL/spool" "$SL/log" "$SL/munge-key" "$SL/munge-run"
chmod 700 "$SL/munge-key"
chmod 755 "$SL" "$SL/munge-run"
MUNGE_SOCKET=$SL/munge-run/munge.socket
# Nothing of a Slurm around this test (a CI job inside an allocation) may leak into its commands.
for v in $(compgen -e | grep -E '^(SLURM|SBATCH|SALLOC|SRUN)_' || true); do unset "$v"; done
export SLURM_CONF=$SL/slurm.conf

MUNGED_PID="" SLURMCTLD_PID="" SLURMD_PID=""
# stop_daemon NAME PID: SIGTERM, up to 15 s, then SIGKILL; reaps it (it is this shell's child).
stop_daemon() {
  local name=$1 pid=$2
  [ -n "$pid" ] || return 0
  kill -TERM "$pid" 2> /dev/null || true
  for _ in $(seq 150); do
    if ! kill -0 "$pid" 2> /dev/null || ps -o stat= -p "$pid" 2> /dev/null | grep -q '^Z'; then break; fi
    sleep 0.1
  done
  if kill -0 "$pid" 2> /dev/null && ! ps -o stat= -p "$pid" 2> /dev/null | grep -q '^Z'; then
    echo "     ($name did not stop on SIGTERM within 15 s: SIGKILL)"
    kill -KILL "$pid" 2> /dev/null || true
  fi
  wait "$pid" 2> /dev/null || true
}
# stop_slurm: cancels every job of this test's cluster, then stops slurmd, slurmctld, munged.
stop_slurm() {
  if [ -n "$SLURMCTLD_PID" ] && kill -0 "$SLURMCTLD_PID" 2> /dev/null; then
    timeout 10 scancel --user=root > /dev/null 2>&1 || true
    for _ in $(seq 100); do  # up to 10 s for the steps to end
      [ -z "$(timeout 5 squeue -h -o %i 2> /dev/null || true)" ] && break
      sleep 0.1
    done
  fi
  stop_daemon slurmd "$SLURMD_PID"
  stop_daemon slurmctld "$SLURMCTLD_PID"
  stop_daemon munged "$MUNGED_PID"
  SLURMD_PID="" SLURMCTLD_PID="" MUNGED_PID=""
}
# On any exit: the make under way and the daemons first, then lib.sh's cleanup (background jobs,
# the scratch folder). Its messages go to the test's own stdout and stderr (fds 3 and 4), also
# when the exit happens inside a command whose output goes to a log.
exec 3>&1 4>&2
slurm_cleanup() {
  local rc=$?
  trap - ERR
  set +e
  {
    if [ -n "${MAKE_PGID:-}" ]; then kill -KILL -- "-$MAKE_PGID" 2> /dev/null; fi
    stop_slurm
    kill -KILL "$WATCHDOG_PID" 2> /dev/null
    wait "$WATCHDOG_PID" 2> /dev/null
    if [ "${KEEP_TMP:-0}" != 1 ] && [ $rc -ne 0 ] && [ $rc -ne "$SKIP_RC" ] && [ -d "$SL/log" ]; then
      for f in "$SL"/log/*.log; do
        echo "     --- last lines of $(basename "$f"):"
        tail -n 8 "$f" | sed 's/^/     /'
      done
    fi
  } >&3 2>&4
  (exit $rc)
  cleanup >&3 2>&4
}
trap slurm_cleanup EXIT
trap 'echo "FAIL: $TEST_NAME: terminated by a signal ($(elapsed) s)" >&3; exit 143' TERM INT HUP
# A watchdog for a SIGKILL of this shell (no trap runs then): once the shell is gone, it kills the
# make under way (its process group, in $SL/make_pgid) and stops the daemons (their pids, in
# $SL/daemons).
TEST_PID=$$
(
  trap '' TERM INT HUP
  while kill -0 "$TEST_PID" 2> /dev/null; do sleep 2; done
  if [ -s "$SL/make_pgid" ]; then kill -KILL -- "-$(cat "$SL/make_pgid")" 2> /dev/null || true; fi
  if [ -f "$SL/daemons" ]; then
    read -r -a pids < "$SL/daemons" || true
    kill -TERM "${pids[@]}" 2> /dev/null || true
    sleep 10
    kill -KILL "${pids[@]}" 2> /dev/null || true
  fi
) < /dev/null > /dev/null 2>&1 &
WATCHDOG_PID=$!
# note_daemons: tells the watchdog the daemons' pids.
note_daemons() { echo "$SLURMD_PID $SLURMCTLD_PID $MUNGED_PID" > "$SL/daemons"; }
# note_make_group PGID: the process group of the make under way ("" once reaped), for
# slurm_cleanup, lib.sh's cleanup and the watchdog.
note_make_group() {
  MAKE_PGID=$1
  echo "$MAKE_PGID" > "$SL/make_pgid"
}

# show_logs: the daemons' last log lines (when something fails).
show_logs() {
  local f
  for f in "$SL"/log/*.log; do
    echo "     --- $(basename "$f"):"
    tail -n 12 "$f" | sed 's/^/     /'
  done
}

# Two free TCP ports on the loopback (slurmctld, slurmd): no clash with a Slurm of the machine's.
read -r CTLD_PORT SLURMD_PORT < <("$PY" -c '
import socket
ss = [socket.socket() for _ in range(2)]
for s in ss:
    s.bind(("127.0.0.1", 0))
print(*[s.getsockname()[1] for s in ss])')
# The node as it is: its CPUs and memory (slurmd -C), so that slurmd accepts its configuration.
NODE_HW=$(slurmd -C | head -1)
CPUS=$(sed -nE 's/.* CPUs=([0-9]+).*/\1/p' <<< "$NODE_HW")
MEM=$(sed -nE 's/.* RealMemory=([0-9]+).*/\1/p' <<< "$NODE_HW")
if [ -z "$CPUS" ] || [ -z "$MEM" ]; then die "slurmd -C gave no CPUs or RealMemory: '$NODE_HW'"; fi

cat > "$SLURM_CONF" << EOF
# Generated by tests/pipeline/test_slurm.sh: a single-node cluster in $SL.
ClusterName=fragsimtest
SlurmctldHost=localhost(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$MUNGE_SOCKET
StateSaveLocation=$SL/state
SlurmdSpoolDir=$SL/spool
SlurmctldPidFile=$SL/slurmctld.pid
SlurmdPidFile=$SL/slurmd.pid
SlurmctldLogFile=$SL/log/slurmctld.log
SlurmdLogFile=$SL/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# What works in a container: no cgroups
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
SlurmdParameters=config_overrides
ReturnToService=2
InactiveLimit=0
# cancelled jobs stay visible to scontrol for 5 min
MinJobAge=300
KillWait=10
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=fragsim Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
echo "     node: CPUs=$CPUS RealMemory=$MEM MB; ports $CTLD_PORT (slurmctld), $SLURMD_PORT (slurmd)"

mungekey --create --keyfile="$SL/munge-key/munge.key" > "$SL/log/mungekey.log" 2>&1 ||
  die "mungekey could not create a key: $(tail -1 "$SL/log/mungekey.log")"
chmod 600 "$SL/munge-key/munge.key"
# --force: the scratch folder is mode 700 (mktemp), which munged takes as an inaccessible socket
munged --foreground --force --socket="$MUNGE_SOCKET" --key-file="$SL/munge-key/munge.key" \
  --log-file="$SL/log/munged.log" --pid-file="$SL/munge-run/munged.pid" \
  --seed-file="$SL/munge-run/munged.seed" > "$SL/log/munged.out" 2>&1 &
MUNGED_PID=$!
note_daemons
# munge_ok: a credential round-trips through munged's socket.
munge_ok() { munge --socket="$MUNGE_SOCKET" --no-input 2> /dev/null | unmunge --socket="$MUNGE_SOCKET" > /dev/null 2>&1; }
deadline=$((SECONDS + 30))
until munge_ok; do
  if ! kill -0 "$MUNGED_PID" 2> /dev/null || [ $SECONDS -ge $deadline ]; then
    show_logs
    die "munged did not come up (it $(kill -0 "$MUNGED_PID" 2> /dev/null && echo runs || echo died); logs above)"
  fi
  sleep 0.1
done
echo "  ok: munged runs and a credential round-trips through its socket"

slurmctld -D -f "$SLURM_CONF" > "$SL/log/slurmctld.out" 2>&1 &
SLURMCTLD_PID=$!
note_daemons
deadline=$((SECONDS + 60))
until timeout 5 scontrol ping 2> /dev/null | grep -q 'is UP'; do
  if ! kill -0 "$SLURMCTLD_PID" 2> /dev/null || [ $SECONDS -ge $deadline ]; then
    show_logs
    die "slurmctld does not answer scontrol ping (it $(kill -0 "$SLURMCTLD_PID" 2> /dev/null && echo runs || echo died); logs above)"
  fi
  sleep 0.2
done
slurmd -D -f "$SLURM_CONF" -N localhost > "$SL/log/slurmd.out" 2>&1 &
SLURMD_PID=$!
note_daemons
state=""
deadline=$((SECONDS + 60))
while [ $SECONDS -lt $deadline ]; do
  state=$(timeout 5 sinfo -h -N -n localhost -o %t 2> /dev/null || true)
  [ "$state" = idle ] && break
  if ! kill -0 "$SLURMCTLD_PID" 2> /dev/null || ! kill -0 "$SLURMD_PID" 2> /dev/null; then break; fi
  sleep 0.2
done
if [ "$state" != idle ]; then
  show_logs
  die "the node is not idle in sinfo (state '${state:-none}'; slurmctld $(kill -0 "$SLURMCTLD_PID" 2> /dev/null && echo runs || echo died), slurmd $(kill -0 "$SLURMD_PID" 2> /dev/null && echo runs || echo died))"
fi
echo "  ok: sinfo shows the node idle ($(elapsed) s): $(sinfo -h -o '%P %a %D %t %c CPUs')"
check "srun runs a command on the node" bash -c '[ "$(timeout 60 srun -n1 -c1 --quiet echo hello)" = hello ]'

# ---------------------------------------------------------------------------------------------
RUN_SRUN="srun -n1 -c1 --quiet --job-name=fragsim-stage"
echo "-- make -j4 RUN=\"$RUN_SRUN\" ${TARGETS[*]} (the tiny DAG, every stage a Slurm job)"
t0=$SECONDS
rc=0
mk "$WS" -j4 RUN="$RUN_SRUN" "${TARGETS[@]}" > "$TMP/make_slurm.log" 2>&1 || rc=$?
expect "make under Slurm exits 0 (got $rc, $((SECONDS - t0)) s)" [ $rc = 0 ]
[ $rc = 0 ] || { tail -n 20 "$TMP/make_slurm.log" | sed 's/^/     /'; show_logs; }
n_stages=$(stage_count "$TMP/make_slurm.log")
n_srun=$(grep -cE "^srun .*$FAKE/stages/fragsim-" "$TMP/make_slurm.log" || true)
n_jobs=$(grep -cE '_job_complete: JobId=[0-9]+ WEXITSTATUS 0' "$SL/log/slurmctld.log" || true)
echo "     stages run: $(stage_names "$TMP/make_slurm.log")"
expect "every stage command ran under srun ($n_srun of $n_stages)" [ "$n_stages" -ge 8 -a "$n_srun" = "$n_stages" ]
# the one srun of the hello check above, and one job per stage
expect "slurmctld saw every one as a job that exited 0 ($n_jobs jobs, want $((n_stages + 1)))" \
  [ "$n_jobs" = $((n_stages + 1)) ]

echo "-- make -j2 ${TARGETS[*]} locally (RUN empty), in another work tree"
t0=$SECONDS
rc=0
mk "$WL" -j2 "${TARGETS[@]}" > "$TMP/make_local.log" 2>&1 || rc=$?
expect "the local make exits 0 (got $rc, $((SECONDS - t0)) s)" [ $rc = 0 ]
[ $rc = 0 ] || tail -n 20 "$TMP/make_local.log" | sed 's/^/     /'
expect "it ran the same stages ($(stage_names "$TMP/make_local.log"))" \
  [ "$(stage_names "$TMP/make_local.log")" = "$(stage_names "$TMP/make_slurm.log")" ]

manifest "$WS" > "$TMP/manifest_slurm.txt"
manifest "$WL" > "$TMP/manifest_local.txt"
n_art=$(awk 'NF == 3' "$TMP/manifest_local.txt" | wc -l)
expect "the local run made the impact ($IMPACT) and $n_art artifacts in all" \
  bash -c '[ -f "$1/$2" ] && [ "$3" -ge 8 ]' _ "$WL" "$IMPACT" "$n_art"
check "Slurm's and the local run's artifacts have equal content hashes (stored and recomputed), $n_art artifacts, and equal parameter stamps" \
  same_manifest "$TMP/manifest_slurm.txt" "$TMP/manifest_local.txt"

# ---------------------------------------------------------------------------------------------
echo "-- scancel the impact mid-run (make RUN=srun in the background; cancelled once its checkpoint exists)"
# Each attempt removes the impact (and its sidecars) and remakes it under srun; an attempt whose
# impact finished before scancel reached it is retried.
cancelled=0
JOB=""
for attempt in 1 2 3 4 5; do
  rm -f "$WS/$IMPACT" "$WS/$IMPACT".*
  setsid make -C "$WS" --no-print-directory BUILD="$FAKE" SCALE=tiny DATA_ROOT=data JOBS=1 THREADS=1 \
    RUN="srun -n1 -c1 --job-name=fragsim-cancel-$attempt" "$IMPACT" > "$TMP/make_cancel.log" 2>&1 &
  MPID=$!
  note_make_group "$MPID"
  for _ in $(seq 3000); do  # up to ~60 s
    [ -e "$WS/$IMPACT.ckpt" ] && break
    ps -o stat= -p "$MPID" | grep -q '^[^Z]' || break
    sleep 0.02
  done
  JOB=$(timeout 5 squeue -h -n "fragsim-cancel-$attempt" -o %i 2> /dev/null || true)
  if [ -e "$WS/$IMPACT.ckpt" ] && [ -n "$JOB" ]; then timeout 10 scancel "$JOB" || true; fi
  rc=0
  wait "$MPID" 2> /dev/null || rc=$?
  note_make_group ""
  if [ -e "$WS/$IMPACT" ] || [ -z "$JOB" ]; then
    echo "     (attempt $attempt: the impact ended before scancel reached it (make exit $rc): again)"
    continue
  fi
  cancelled=1
  break
done
expect "scancel stopped the impact (job $JOB, attempt $attempt)" [ $cancelled = 1 ]
job_state=""
for _ in $(seq 100); do  # up to 20 s: COMPLETING while the step ends
  job_state=$(timeout 5 scontrol show job "$JOB" 2> /dev/null | sed -nE 's/.*JobState=([A-Z_]+).*/\1/p' | head -1)
  [ "$job_state" = COMPLETING ] || break
  sleep 0.2
done
expect "Slurm has job $JOB as CANCELLED (got '${job_state:-none}')" [ "$job_state" = CANCELLED ]
expect "make failed (exit $rc)" [ $rc != 0 ]
expect "the cancelled impact left no target ($(listing "$WS/$(dirname "$IMPACT")" | tr -d '\n'))" [ ! -e "$WS/$IMPACT" ]
expect "it left its checkpoint $IMPACT.ckpt" [ -e "$WS/$IMPACT.ckpt" ]
check "the stage said it wrote the checkpoint on the signal" grep -q "wrote checkpoint" "$TMP/make_cancel.log"
[ $cancelled = 1 ] || tail -n 10 "$TMP/make_cancel.log" | sed 's/^/     /'

# The rerun goes through the cluster runbook's batch script (README), in an allocation of the
# node's CPUs: make -jN RUN="srun -N1 -n1 -c1 --exclusive" inside it.
echo "-- the same DAG again, through sbatch --wait pipeline/slurm/fragsim.sbatch (the README's runbook): resumes the impact"
t0=$SECONDS
rc=0
bg timeout 600 sbatch --wait --quiet --chdir="$WS" --ntasks="$CPUS" --cpus-per-task=1 --mem-per-cpu=200M \
  --output="$TMP/sbatch_resume.log" "$WS/pipeline/slurm/fragsim.sbatch" \
  --no-print-directory BUILD="$FAKE" SCALE=tiny DATA_ROOT=data "${TARGETS[@]}" > "$TMP/sbatch.log" 2>&1 || rc=$?
cat "$TMP/sbatch.log" >> "$TMP/sbatch_resume.log" 2> /dev/null || true
expect "the batch job exits 0 (got $rc, $((SECONDS - t0)) s)" [ $rc = 0 ]
[ $rc = 0 ] || tail -n 20 "$TMP/sbatch_resume.log" | sed 's/^/     /'
check "its make ran -j$CPUS with RUN=\"srun -N1 -n1 -c1 --exclusive\"" \
  grep -qE "^srun -N1 -n1 -c1 --exclusive $FAKE/stages/fragsim-impact " "$TMP/sbatch_resume.log"
ran=$(stage_names "$TMP/sbatch_resume.log")
# What must rerun: the impact and what is downstream of it (its fragments, the fit), nothing else
# (no specimen, no calibration: pipeline/specimen.mk, specimen-intermediates).
expect "it ran exactly the impact, its fragments and the fit (ran: '$ran')" [ "$ran" = fit,impact,label ]
check "the impact resumed from its checkpoint (its log: '$(grep -m1 -o 'resumed from.*' "$TMP/sbatch_resume.log" || true)')" \
  grep -q "resumed from" "$TMP/sbatch_resume.log"
resumed=$(sed -nE 's/^resumed_from_step = ([0-9]+)$/\1/p' "$WS/$IMPACT.cost" 2> /dev/null || true)
expect "its cost record says where: resumed_from_step = ${resumed:-none}" [ "${resumed:-0}" -gt 0 ]
expect "no checkpoint left after it finished" [ ! -e "$WS/$IMPACT.ckpt" ]
manifest "$WS" > "$TMP/manifest_resumed.txt"
check "after the resume every artifact equals the local, uninterrupted run's (content hashes, stamps)" \
  same_manifest "$TMP/manifest_resumed.txt" "$TMP/manifest_local.txt"

# ---------------------------------------------------------------------------------------------
echo "-- stopping the daemons"
daemon_pids="$MUNGED_PID $SLURMCTLD_PID $SLURMD_PID"
stop_slurm
left=""
for pid in $daemon_pids; do if kill -0 "$pid" 2> /dev/null; then left="$left $pid"; fi; done
expect "munged, slurmctld and slurmd stopped (pids $daemon_pids; left:${left:- none})" [ -z "$left" ]
finish
