#!/usr/bin/env bash
# The collectives, the domain decomposition (test_processes.cpp) and tree gravity on several
# processes (test_gravity_processes.cpp): alone, and on 2, 3 and 4 processes; the PML that
# protogal leaves OpenMPI on one node, with and without the user's own choice.
# Usage: mpi_unit.sh TEST_BINARY
set -eu
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
# On one node protogal leaves OpenMPI's network PML (cm) out, unless the user chose a PML.
EXPECTED_OMPI_MCA_PML= "$1"
for np in 2 3 4; do mpirun --oversubscribe -np $np -x EXPECTED_OMPI_MCA_PML=^cm "$1"; done
mpirun --oversubscribe -np 2 --mca pml ob1 -x EXPECTED_OMPI_MCA_PML=ob1 "$1" --gtest_filter='Processes.*'
