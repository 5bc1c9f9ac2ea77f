#!/usr/bin/env bash
# The MPI build under mpirun with gas (issue 15): one process gives the same bits as a run
# started without mpirun; fewer particles than processes, protogal-sim refuses with the
# reason, status 2 and nothing written; warnings come from rank 0 alone. (Several
# processes: mpi_sim.sh collisionless, mpi_gas.sh with SPH and periodic boxes; protogal-fof:
# mpi_fof.sh.)
# Usage: mpi_processes.sh BIN_DIR
source "$(dirname "$0")/script_setup.sh" "$1"
cd "$work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
mpi() { mpirun --oversubscribe "$@"; }
"$bin/protogal-ics" evrard -q -o ics.hdf5 -P Evrard:N=2000
run() { "$@" -q "$here/../pipelines/evrard/sim.yml" -P InitialConditions:file=ics.hdf5 -P TimeIntegration:time_end=0.3; }
run "$bin/protogal-sim" -P Output:directory=alone
run mpi -np 1 "$bin/protogal-sim" -P Output:directory=one
"$py" - <<'PY'
import sys
import h5py, numpy as np
ok = True
for n in ("snap_0001", "snap_0002"):
    a, b = h5py.File(f"alone/{n}.hdf5", "r"), h5py.File(f"one/{n}.hdf5", "r")
    differ = []
    a.visititems(lambda name, o: differ.append(name) if isinstance(o, h5py.Dataset)
                 and not np.array_equal(o[()], b[name][()]) else None)
    ok &= not differ
    print(("ok  " if not differ else "FAIL") + f" {n}: mpirun -np 1 gives the bits of a run without mpirun"
          + (f" (differ: {differ})" if differ else ""))
sys.exit(0 if ok else 1)
PY
fail=0
"$bin/protogal-ics" evrard -q -o three.hdf5 -P Evrard:N=3
set +e
mpi -np 4 "$bin/protogal-sim" -q "$here/../pipelines/evrard/sim.yml" -P InitialConditions:file=three.hdf5 \
  -P Output:directory=four > out.txt 2> err.txt
rc=$?
set -e
said=$(grep -c "protogal-sim: error: 3 particles cannot be shared by 4 processes" err.txt || true)
if [ "$rc" -eq 2 ] && [ "$said" -ge 1 ] && [ -z "$(ls -A four 2>/dev/null)" ]; then
  echo "ok   protogal-sim with 3 particles on 4 processes: status $rc, the reason named, nothing written"
else
  echo "FAIL protogal-sim with 3 particles on 4 processes: status $rc, said $said times; $(cat err.txt)"; fail=1
fi
# Only rank 0 warns, with -q as without: here of an output time that the run never reaches.
printf '0.1\n9\n' > late.txt
mpi -np 2 "$bin/protogal-sim" -q "$here/../pipelines/evrard/sim.yml" -P InitialConditions:file=ics.hdf5 \
  -P TimeIntegration:time_end=0.2 -P Output:output_list=late.txt -P Output:directory=late 2> late_err.txt
warned=$(grep -c "output time 9 in 'late.txt' is outside the run" late_err.txt || true)
if [ "$warned" -eq 1 ]; then
  echo "ok   2 processes with -q: the warning of an output time outside the run is given once"
else
  echo "FAIL 2 processes with -q: the warning of an output time outside the run given $warned times"; fail=1
fi
exit $fail
