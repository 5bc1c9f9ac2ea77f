#!/usr/bin/env bash
# Whole-run benchmark for issue 7's speed goal: runs A (no merging) and B (merging) of the
# galaxy pipeline (pipelines/galaxy/sim.yml, SD93 0.1-solar cooling)
# from z = 30 to z = 0, one after the other in this invocation. Prints wall and CPU time,
# steps, particle updates and where the time went (from timing.csv), and the ratio A/B.
# Goal: A under 10 minutes on 2 cores, B at least 4x cheaper (the paper: 64 h / 13 h = 4.9).
# Usage: bench/galaxy_runs.sh [N_GAS N_DM] (default 4000 4000, the paper's)
source "$(dirname "$0")/lib.sh"
ng=${1:-4000}
nd=${2:-4000}
"$bin/protogal-ics" cdm-sphere -q -o ics.hdf5 -P CDM:N_gas="$ng" -P CDM:N_dm="$nd"
printf "%-4s %8s %8s %7s %12s %6s | %6s %6s %6s %6s %6s %6s %6s %6s\n" run wall_s cpu_s steps updates N_gas \
  tree gravity sph_rho sph_f integr kick+c merge io
for run in A B; do
  extra=()
  [ "$run" = B ] && extra=(-P Merging:enabled=true)
  "$bin/protogal-sim" -q "$root/pipelines/galaxy/sim.yml" -P InitialConditions:file=ics.hdf5 \
    -P Output:directory="$run" -P Output:output_list= "${cooling[@]}" "${extra[@]}"
  t=$run/timing.csv
  wall=$(col $t wall_s); cpu=$(col $t cpu_s)
  updates=$(col "$run/timesteps.csv" active | awk '{s += $1} END {print s}')
  pct() { echo "scale=1; 100 * $(col $t "$1") / $wall" | bc; }
  printf "%-4s %8.1f %8.1f %7d %12d %6d | %5s%% %5s%% %5s%% %5s%% %5s%% %5s%% %5s%% %5s%%\n" "$run" "$wall" "$cpu" \
    "$(col $t steps)" "$updates" "$(col "$run/energy.csv" N_gas | tail -1)" "$(pct tree_s)" "$(pct gravity_walk_s)" \
    "$(pct sph_density_s)" "$(pct sph_force_s)" "$(pct integrate_s)" "$(pct kicks_cooling_s)" "$(pct merging_s)" \
    "$(pct io_s)"
  eval "wall_$run=$wall; cpu_$run=$cpu"
done
echo "A / B: wall $(echo "scale=2; $wall_A / $wall_B" | bc), CPU $(echo "scale=2; $cpu_A / $cpu_B" | bc) (the paper: 4.9);" \
  "goal: A under 600 s wall on 2 cores, B at least 4x cheaper"
