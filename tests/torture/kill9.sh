#!/usr/bin/env bash
# Kill -9 at random instants: an Evrard run (N = 2000 to t = 2, a checkpoint every 0.3 s of
# wall time) is killed KILLS times and resumed with --restart each time (from the start when
# no checkpoint exists yet). After every kill, every snapshot and CSV under its final name
# must open and be complete; at the end the last snapshot must equal an uninterrupted run's
# bit for bit. Usage: kill9.sh BIN_DIR [KILLS] [SEED]
source "$(dirname "$0")/../script_setup.sh" "$1"
kills=${2:-8}
RANDOM=${3:-1}
cd "$work"
"$bin/protogal-ics" evrard -q -o ics.hdf5 -P Evrard:N=2000
run_yml() {  # run_yml DIR
  printf 'InitialConditions: {file: ics.hdf5}\nUnits: {GravityConstantInternal: 1}\nGravity: {theta: 0.5, softening_type0: 0.04}\nTimeIntegration: {time_end: 2.0, max_step: 0.02}\nOutput: {directory: %s, delta_time: 0.1}\nRestart: {wall_interval_s: 0.3}\n' "$1"
}
run_yml ref > ref.yml
run_yml killed > killed.yml
OMP_NUM_THREADS=2 "$bin/protogal-sim" -q ref.yml || { echo "FAIL the uninterrupted run"; exit 1; }
survived=0
for ((k = 1; k <= kills; ++k)); do
  restart=""
  [ -f killed/restart/restart.hdf5 ] && restart=--restart
  OMP_NUM_THREADS=2 "$bin/protogal-sim" -q killed.yml $restart &
  pid=$!
  sleep "$((RANDOM % 2)).$((RANDOM % 10))"
  kill -9 "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  "$py" - killed <<'PY' || exit 1
import glob, os, sys
import h5py
bad = []
files = [(f, "PartType0/Coordinates") for f in sorted(glob.glob(os.path.join(sys.argv[1], "snap_*.hdf5")))]
files += [(f, "Particles/pos") for f in glob.glob(os.path.join(sys.argv[1], "restart", "restart.hdf5*"))]
for f, dataset in files:
    try:
        with h5py.File(f, "r") as h:
            h[dataset][()]
    except Exception as e:
        bad.append(f"{f}: {e}")
for f in glob.glob(os.path.join(sys.argv[1], "*.csv")):
    text = open(f).read()
    if text and not text.endswith("\n"):
        bad.append(f"{f}: a partial last line")
if bad:
    print("FAIL after a kill: " + "; ".join(bad))
    sys.exit(1)
PY
  survived=$((survived + 1))
done
restart=""
[ -f killed/restart/restart.hdf5 ] && restart=--restart
OMP_NUM_THREADS=2 "$bin/protogal-sim" -q killed.yml $restart || { echo "FAIL the last resumption"; exit 1; }
if "$py" -c "
import h5py, numpy as np, sys
a, b = h5py.File('ref/snap_0020.hdf5', 'r'), h5py.File('killed/snap_0020.hdf5', 'r')
sys.exit(0 if all(np.array_equal(a['PartType0'][k][()], b['PartType0'][k][()]) for k in a['PartType0']) else 1)"; then
  echo "ok   $survived of $kills kills survived: every file complete after each, the end bit-identical"
else
  echo "FAIL the end differs from the uninterrupted run"; exit 1
fi
