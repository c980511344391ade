#!/usr/bin/env bash
# The fragsim DAG in one Slurm allocation: `make -jN` on the batch node, every stage command a
# job step (`srun -N1 -n1 -c$THREADS --exclusive`), N = the allocation's tasks, THREADS = its
# CPUs per task. Artifacts go to data/<scale>/ under the folder you submit from, which must be on a
# file system every node shares (the build folder too: the steps run its stage executables).
#
#   cd /shared/fragsim && make build        # once, on a node like the compute nodes
#   sbatch -n 64 -c 2 pipeline/slurm/fragsim.sbatch SCALE=paper impacts
#   sbatch -n 8 -c 2 pipeline/slurm/fragsim.sbatch SCALE=paper   # then the rest (fragments ... report)
#
# Arguments are make's (variables and targets), given after this script's defaults, so they win:
# e.g. THREADS=4, BUILD=..., DATA_ROOT=..., -k (keep going past a failed impact).
# Resume after a crash, a cancel or the time limit: submit the same command again. make reruns only
# what is missing or out of date, and an impact that was stopped (Slurm sends SIGTERM at the time
# limit and on scancel: the stage writes <target>.ckpt and exits non-zero) resumes from its
# checkpoint, bit-identical to an uninterrupted run. Tested by tests/pipeline/test_slurm.sh.
#SBATCH --job-name=fragsim
#SBATCH --ntasks=8
#SBATCH --cpus-per-task=2
# a step gets its CPUs' share of the memory, not the whole allocation's (which would serialize them)
#SBATCH --mem-per-cpu=2G
#SBATCH --time=24:00:00
#SBATCH --output=fragsim-%j.out
set -euo pipefail

# The batch script runs where it was submitted from (or in sbatch --chdir=DIR).
if [ ! -f Makefile ] || [ ! -d pipeline ]; then
  echo "fragsim.sbatch: submit from the repository's root or give sbatch --chdir=REPO (no Makefile and pipeline/ in $PWD)" >&2
  exit 2
fi
N=${SLURM_NTASKS:-1}
THREADS=${SLURM_CPUS_PER_TASK:-1}
echo "fragsim.sbatch: job ${SLURM_JOB_ID:-?} on ${SLURM_JOB_NODELIST:-?}: make -j$N, $THREADS threads a stage, in $PWD"
# JOBS: the `build` node's compile jobs (a no-op when the build is up to date).
exec make -j"$N" JOBS="$THREADS" THREADS="$THREADS" RUN="srun -N1 -n1 -c$THREADS --exclusive" "$@"
