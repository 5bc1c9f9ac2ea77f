#!/usr/bin/env bash
# Makes a small King run and opens its last snapshot with yt, then a run stopped by a
# numerical fault (a step below TimeIntegration:min_step) and its crash.hdf5.
# Usage: client_yt.sh BIN_DIR
source "$(dirname "$0")/script_setup.sh" "$1"
cd "$work"
"$bin/protogal-ics" king -q -o ics.hdf5 -P King:N=1000
printf 'InitialConditions:\n  file: ics.hdf5\nUnits:\n  GravityConstantInternal: 1\nGravity:\n  softening_type1: 0.02\nTimeIntegration:\n  time_end: 0.2\n  max_step: 0.05\nOutput:\n  directory: out\n' > sim.yml
"$bin/protogal-sim" -q sim.yml
"$py" "$here/client_yt.py" out/snap_0001.hdf5
set +e
"$bin/protogal-sim" -q sim.yml -P Output:directory=crashed -P TimeIntegration:min_step=0.049 2> err.txt
rc=$?
set -e
if [ "$rc" -ne 5 ] || ! grep -q "crashed/crash.hdf5" err.txt; then echo "FAIL the faulted run: status $rc"; cat err.txt; exit 1; fi
"$py" "$here/client_yt.py" crashed/crash.hdf5
