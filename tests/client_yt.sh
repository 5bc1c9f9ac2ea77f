#!/usr/bin/env bash
# Makes a small King run and opens its last snapshot with yt. Usage: client_yt.sh BIN_DIR
source "$(dirname "$0")/script_setup.sh" "$1"
cd "$work"
"$bin/protogal-ics" king -q -o ics.hdf5 -P King:N=1000
printf 'InitialConditions:\n  file: ics.hdf5\nUnits:\n  GravityConstantInternal: 1\nGravity:\n  softening_type1: 0.02\nTimeIntegration:\n  time_end: 0.2\n  max_step: 0.05\nOutput:\n  directory: out\n' > sim.yml
"$bin/protogal-sim" -q sim.yml
"$py" "$here/client_yt.py" out/snap_0001.hdf5
