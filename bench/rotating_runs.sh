#!/usr/bin/env bash
# Whole-run benchmark: the rotating collapse (pipelines/rotating/sim.yml, SD93 0.1-solar
# cooling) without and with merging, measured in the same invocation.
# Prints wall time, steps and particle updates for each, and the ratios, which are the figure.
# Usage: bench/rotating_runs.sh [N_GAS N_DM] (default 2000 2000)
source "$(dirname "$0")/lib.sh"
ng=${1:-2000}
nd=${2:-2000}
"$bin/protogal-ics" rotating-sphere -q -o ics.hdf5 -P Rotating:N_gas="$ng" -P Rotating:N_dm="$nd"
printf "%-8s %8s %7s %12s %10s\n" run wall_s steps updates N_gas_end
for run in nomerge merge; do
  extra=()
  [ "$run" = merge ] && extra=(-P Merging:enabled=true)
  "$bin/protogal-sim" -q "$root/pipelines/rotating/sim.yml" -P InitialConditions:file=ics.hdf5 \
    -P Output:directory="$run" -P Output:delta_time=170 "${cooling[@]}" "${extra[@]}"
  wall=$(col "$run/timing.csv" wall_s)
  steps=$(col "$run/timing.csv" steps)
  updates=$(col "$run/timesteps.csv" active | awk '{s += $1} END {print s}')
  ngas=$(col "$run/energy.csv" N_gas | tail -1)
  printf "%-8s %8.2f %7d %12d %10d\n" "$run" "$wall" "$steps" "$updates" "$ngas"
  eval "wall_$run=$wall; updates_$run=$updates"
done
echo "without / with merging: wall time $(echo "scale=2; $wall_nomerge / $wall_merge" | bc), particle updates $(echo "scale=2; $updates_nomerge / $updates_merge" | bc) (the paper: CPU time about 2x)"
