#!/usr/bin/env bash
# Installs the Debian packages protogal needs, only those that are missing, and says in one
# line per group what it did. apt's own output goes to a log file (shown if apt fails).
# Safe to run repeatedly; needs root (or sudo) only when something is missing.
set -euo pipefail

groups=(
  "build tools|build-essential cmake pkg-config git"
  "numerical libraries (FFTW, GSL, Eigen)|libfftw3-dev libgsl-dev libeigen3-dev"
  "file formats (HDF5, CFITSIO)|libhdf5-dev hdf5-tools libcfitsio-dev"
  "parameters and command lines (yaml-cpp, CLI11)|libyaml-cpp-dev libcli11-dev"
  "MPI (OpenMPI, and FFTW's MPI transforms)|libopenmpi-dev openmpi-bin libfftw3-mpi-dev"
  "tests and benchmarks (GoogleTest, Google Benchmark, clang for the fuzz targets)|libgtest-dev libgmock-dev libbenchmark-dev clang"
  "Python for plots and client tests (numpy, h5py, matplotlib, yt, astropy)|python3 python3-numpy python3-h5py python3-matplotlib python3-yt python3-astropy"
)

installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }

log=${TMPDIR:-/tmp}/protogal-install-deps.log
: > "$log"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
updated=0
for g in "${groups[@]}"; do
  name=${g%%|*}
  missing=()
  for p in ${g#*|}; do installed "$p" || missing+=("$p"); done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "install-deps: $name: present"
    continue
  fi
  echo "install-deps: $name: installing ${missing[*]}"
  if [ $updated -eq 0 ]; then
    $SUDO apt-get update -qq >> "$log" 2>&1 || { tail -20 "$log"; echo "install-deps: apt-get update failed (log: $log)"; exit 1; }
    updated=1
  fi
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >> "$log" 2>&1 ||
    { tail -20 "$log"; echo "install-deps: installing ${missing[*]} failed (log: $log)"; exit 1; }
done
