#!/usr/bin/env bash
# A disk that fills up during a run, then has space again (issue 17, docs/reliability.md).
# An Evrard run (N = 2000 to t = 2, 21 snapshots of 259 kB, a checkpoint every 0.2 s of wall
# time) writes to a 3 MB tmpfs: it must stop with exit status 2 and a message naming the file
# and the cause, leave no partial or temporary file, and keep a checkpoint that opens. Then
# the file system is grown to 64 MB and `--restart` must finish the run bit-identical to an
# uninterrupted one. Where mounting is not allowed, the full disk is a file-size limit set
# on the running process with prlimit (the write fails with EFBIG instead of ENOSPC).
# Usage: full_disk.sh BIN_DIR
source "$(dirname "$0")/../script_setup.sh" "$1"
cd "$work"
"$bin/protogal-ics" evrard -q -o ics.hdf5 -P Evrard:N=2000
printf 'InitialConditions: {file: ics.hdf5}\nUnits: {GravityConstantInternal: 1}\nGravity: {theta: 0.5, softening_type0: 0.04}\nTimeIntegration: {time_end: 2.0, max_step: 0.02}\nOutput: {delta_time: 0.1}\nRestart: {wall_interval_s: 0.2}\n' > run.yml
export OMP_NUM_THREADS=2
"$bin/protogal-sim" -q run.yml -P Output:directory=ref || { echo "FAIL the uninterrupted run"; exit 1; }

mkdir disk
if mount -t tmpfs -o size=3m tmpfs disk 2>/dev/null; then
  trap 'umount "$work/disk" 2>/dev/null; rm -rf "$work"' EXIT
  how="a 3 MB tmpfs"
  set +e
  "$bin/protogal-sim" -q run.yml -P Output:directory=disk/run 2> err.txt
  rc=$?
  set -e
else
  how="a file-size limit (prlimit; mounting a tmpfs is not allowed here)"
  "$bin/protogal-sim" -q run.yml -P Output:directory=disk/run 2> err.txt &
  pid=$!
  while [ ! -f disk/run/restart/restart.hdf5 ] && kill -0 "$pid" 2>/dev/null; do sleep 0.01; done
  prlimit --pid "$pid" --fsize=100000 || true
  set +e
  wait "$pid"
  rc=$?
  set -e
fi
if [ "$rc" -ne 2 ]; then echo "FAIL the run on $how ended with status $rc, not 2:"; cat err.txt; exit 1; fi
if ! grep -qE "disk/run/(snap_[0-9]+\.hdf5|restart/restart\.hdf5|[a-z]+\.csv)" err.txt; then
  echo "FAIL the message does not name the file:"; cat err.txt; exit 1
fi
echo "ok   on $how the run stopped with status 2: $(grep -m1 -iE 'error' err.txt)"
"$py" "$here/outputs_complete.py" disk/run --no-temporaries
mountpoint -q disk && mount -o remount,size=64m disk
"$bin/protogal-sim" -q run.yml -P Output:directory=disk/run --restart || { echo "FAIL the resumption"; exit 1; }
"$py" - ref disk/run <<'PY'
import sys
import h5py, numpy as np
ref, run = sys.argv[1], sys.argv[2]
with h5py.File(f"{ref}/snap_0020.hdf5", "r") as a, h5py.File(f"{run}/snap_0020.hdf5", "r") as b:
    differ = [k for k in a["PartType0"] if not np.array_equal(a["PartType0"][k][()], b["PartType0"][k][()])]
if differ:
    sys.exit("FAIL the resumed run differs from the uninterrupted one in " + ", ".join(differ))
print("ok   with space back, --restart finished the run bit-identical to an uninterrupted one")
PY
