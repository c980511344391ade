#!/usr/bin/env bash
# Installs the Debian 12 packages fragsim needs, only those that are missing.
# Usage: pipeline/install-deps.sh [--check] [--slurm]
#   --check  list what is missing, exit 1 if any (installs nothing)
#   --slurm  the optional Slurm group instead of the base packages: a single-node Slurm
#            (slurmctld, slurmd, the client commands, munge), used by the Slurm test
#            (tests/pipeline/test_slurm.sh) and the cluster runbook (docs/cluster.md). Plain `make` never
#            asks for it.
set -euo pipefail

CHECK=0
GROUP=base
for arg in "$@"; do
  case "$arg" in
    --check) CHECK=1 ;;
    --slurm) GROUP=slurm ;;
    *) echo "install-deps: unknown option '$arg' (usage: $0 [--check] [--slurm])" >&2; exit 2 ;;
  esac
done

PACKAGES=(
  # toolchain
  g++ make cmake pkg-config git
  # engine and stages
  libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev
  libhdf5-dev hdf5-tools libsundials-dev libgsl-dev
  libboost-dev libboost-graph-dev
  libtomlplusplus-dev libcli11-dev
  libssl-dev  # SHA-256 (libcrypto) for parameter and artifact hashes
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # figures (run under /usr/bin/python3)
  python3 python3-numpy python3-h5py python3-matplotlib
  # the report (paper/): pdflatex via latexmk; booktabs, graphicx, amsmath, lmodern
  latexmk texlive-latex-base texlive-latex-recommended texlive-fonts-recommended
)
# The optional Slurm group (Debian 12's Slurm 22.05): slurm-wlm pulls slurmctld, slurmd and
# slurm-client; munge authenticates them.
SLURM_PACKAGES=(slurm-wlm slurmctld slurmd slurm-client munge)
if [ "$GROUP" = slurm ]; then PACKAGES=("${SLURM_PACKAGES[@]}"); fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
if [ "$CHECK" = 1 ]; then
  echo "missing packages: ${missing[*]}"
  exit 1
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get -o DPkg::Lock::Timeout=300 update -q
$SUDO apt-get -o DPkg::Lock::Timeout=300 install -y -q --no-install-recommends "${missing[@]}"
