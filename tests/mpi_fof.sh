#!/usr/bin/env bash
# protogal-fof on 1, 2 and 4 processes (issue 15, item 7): a GADGET-style multi-file set
# from "another code" (3 uneven pieces, a periodic box with a clump across a corner, gas of
# its own masses attached as secondaries) and an isolated set. The catalogues of every
# process count are identical, bit for bit, to a run without mpirun, and their groups are
# those of a brute-force friends-of-friends (check_fof_brute_force.py).
# Usage: mpi_fof.sh BIN_DIR
source "$(dirname "$0")/script_setup.sh" "$1"
cd "$work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
"$py" "$here/make_gadget_fixture.py" box_005 --pieces 3 --gas
"$py" "$here/make_gadget_fixture.py" iso_007 --pieces 2 --gas --isolated
fail=0
check() {  # NAME SNAPSHOT MIN_LENGTH ARGS...
  local name=$1 snap=$2 min=$3
  shift 3
  "$bin/protogal-fof" -q "$snap" -o "$name/alone" -P FoF:min_length=$min "$@"
  for np in 1 2 4; do
    mpirun --oversubscribe -np $np "$bin/protogal-fof" -q "$snap" -o "$name/np$np" -P FoF:min_length=$min "$@"
  done
  "$py" "$here/check_fof_brute_force.py" "$snap" "$name" $min || fail=1
}
check box box_005.1.hdf5 8 -P FoF:secondary_types=0
check iso iso_007 2 -P FoF:linking_length=60 -P FoF:secondary_types=0
# A truncated piece, read by 2 processes: status non-zero, the piece named, no catalogue.
cp box_005.0.hdf5 cut_005.0.hdf5
cp box_005.1.hdf5 cut_005.1.hdf5
head -c 30000 box_005.2.hdf5 > cut_005.2.hdf5
set +e
mpirun --oversubscribe -np 2 "$bin/protogal-fof" -q cut_005.0.hdf5 -o cut > out.txt 2> err.txt
rc=$?
set -e
if [ "$rc" -ne 0 ] && grep -q "cut_005.2.hdf5" err.txt && [ -z "$(ls cut 2>/dev/null)" ]; then
  echo "ok   a truncated piece on 2 processes: status $rc, the piece named, nothing written"
else
  echo "FAIL a truncated piece on 2 processes: status $rc; $(head -3 err.txt)"; fail=1
fi
exit $fail
