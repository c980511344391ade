#!/usr/bin/env bash
# Installs the Debian 12 packages fragsim needs, only those that are missing.
# Usage: pipeline/install-deps.sh [--check]   (--check: list what is missing, exit 1 if any)
set -euo pipefail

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

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
if [ "${1:-}" = "--check" ]; then
  echo "missing packages: ${missing[*]}"
  exit 1
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
