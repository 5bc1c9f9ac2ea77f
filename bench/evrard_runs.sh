#!/usr/bin/env bash
# Whole-run benchmark: the Evrard collapse to t = 3 with pipelines/evrard/sim.yml, for each
# N given (default 4000 10000; add 100000 for the high-resolution run, about 20 minutes).
# Prints wall time, steps, particle updates per second and the largest energy deviation.
# Usage: bench/evrard_runs.sh [N...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$root/build/bin
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
[ $# -gt 0 ] || set -- 4000 10000
printf "%8s %9s %7s %12s %11s %10s\n" N wall_s steps updates/s max_dE/E levels
for n in "$@"; do
  "$bin/protogal-ics" evrard -q -o "ics_$n.hdf5" -P Evrard:N="$n"
  "$bin/protogal-sim" -q "$root/pipelines/evrard/sim.yml" -P InitialConditions:file="ics_$n.hdf5" \
    -P Output:directory="run_$n" -P Output:delta_time=0
  "$bin/protogal-energy" -q conservation "run_$n/energy.csv" -o "cons_$n.csv"
  updates=$(awk -F, '/^#/ {next} !c {for (i = 1; i <= NF; i++) if ($i == "active") c = i; next} {s += $c} END {print s}' \
    "run_$n/timesteps.csv")
  awk -F, -v n="$n" -v up="$updates" 'FNR == 1 && NR != 1 {f++} /^#/ || /^[a-z]/ {next}
      f == 0 {wall = $1; steps = $10} f == 1 {de = $1; lev = $5}
      END {printf "%8d %9.2f %7d %12.3g %11.2e %10d\n", n, wall, steps, up / wall, de, lev}' \
    "run_$n/timing.csv" "cons_$n.csv"
done
