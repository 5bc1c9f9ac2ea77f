#!/usr/bin/env bash
# Linear growth in a periodic ΛCDM box through TreePM (issue 16): a fixed-amplitude pair
# (Angulo & Pontzen 2016: the same phases, and those turned by pi) of 32^3 dark-matter
# particles in 1000 Mpc/h, linear at every scale, from z = 49 to z = 0. The pair's mean P(k)
# at the fundamental mode (k = 0.063 k_Nyquist of the particles) must grow as D(a)^2 to 1%,
# at z = 9 and z = 0. A single realisation scatters by about 1% (seeds 3, 4, 5 gave 0.984,
# 0.991, 1.007 at z = 0: mode coupling of odd order, which the pair cancels).
# With N = 64 (`box_growth.sh BIN_DIR 64`, 2 minutes, not in ctest) the fundamental lies at
# 0.031 k_Nyquist, below the 0.05 the issue names: measured 0.9985 of D^2 at z = 9 and 0.9960
# at z = 0.
# Usage: box_growth.sh BIN_DIR [N]
source "$(dirname "$0")/script_setup.sh" "$1"
n=${2:-32}
soft=$(awk "BEGIN {print 1000 * 32 / $n}")
cd "$work"
printf '9\n' > outputs.txt
export OMP_NUM_THREADS=2
for half in plain inverted; do
  inv=false; [ $half = inverted ] && inv=true
  "$bin/protogal-ics" cdm-box -q -o $half.hdf5 -P Box:N=$n -P Box:size=1000 -P Box:seed=3 -P Box:fixed_amplitude=true \
    -P Box:inverted=$inv
  printf 'InitialConditions: {file: %s.hdf5}\nGravity: {softening_type1: %s, pm_mesh: %d}\nTimeIntegration: {time_end: 1.0, max_step: 0.05}\nOutput: {directory: %s, output_list: outputs.txt}\n' $half $soft $((2 * n)) $half > $half.yml
  "$bin/protogal-sim" -q $half.yml
  for s in 0 1 2; do "$bin/protogal-power" -q $half/snap_000$s.hdf5 -o $half/power_$s.csv -P Power:mesh=$((4 * n)) -P Power:shot_noise=false; done
done
"$py" - "$here" <<'PY'
import os, sys
import h5py, numpy as np
sys.path.insert(0, sys.argv[1])
from checks import check, finish
with h5py.File("plain/snap_0000.hdf5", "r") as f:
    om, ol = f["Header"].attrs["Omega0"], f["Header"].attrs["OmegaLambda"]
sys.path.insert(0, os.path.join(sys.argv[1], "..", "pipelines", "common"))
from growth import growth as D
import protocsv
mean = lambda s: protocsv.column(f"plain/power_{s}.csv", "P")[0] + protocsv.column(f"inverted/power_{s}.csv", "P")[0]
for s in (1, 2):
    with h5py.File(f"plain/snap_000{s}.hdf5", "r") as f:
        a = f["Header"].attrs["Time"]
    growth = mean(s) / mean(0) / (D(a, om, ol) / D(1 / 50, om, ol)) ** 2
    check(f"z = {1 / a - 1:.0f}: the pair's fundamental mode grew {growth:.4f} of D^2 (1%)", abs(growth - 1) < 0.01)
finish()
PY
