#!/usr/bin/env bash
# The collectives and the domain decomposition (test_processes.cpp) on 1 and 3 processes.
# Usage: mpi_unit.sh TEST_BINARY
set -eu
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
"$1"
mpirun --oversubscribe -np 3 "$1"
