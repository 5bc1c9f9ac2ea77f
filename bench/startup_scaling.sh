#!/usr/bin/env bash
# Issue 15, item 10: the cost of a run's start-up and first step must grow as N log N. For
# each N (default 1e5 1e6; add 1e7, about 12 GB and several minutes): an Evrard sphere of N
# gas particles, run through its start (reading, the first densities and forces, the
# snapshot at t = 0), one step and the checkpoint it stops with (Restart:stop_after_steps=1).
# Prints the wall time, its cost per particle, that cost over log2 N relative to the
# smallest N (1.0: N log N exactly; the goal is at most about 1), and the peak memory per
# particle, then where the time went (timing.csv: tree, gravity walk, SPH density and
# forces, I/O and the rest) in microseconds per particle. Figures are printed, never asserted.
# Usage: bench/startup_scaling.sh [N...]
source "$(dirname "$0")/lib.sh"
[ $# -gt 0 ] || set -- 100000 1000000
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-2}
printf "%10s %9s %12s %16s %14s\n" N wall_s us/particle "cost/log2N rel." bytes/particle
first=""
phases=()
for n in "$@"; do
  "$bin/protogal-ics" evrard -q -o "ics_$n.hdf5" -P Evrard:N="$n"
  set +e
  /usr/bin/time -f "%e %M" -o "time_$n.txt" "$bin/protogal-sim" -q "$root/pipelines/evrard/sim.yml" \
    -P InitialConditions:file="ics_$n.hdf5" -P Output:directory="run_$n" -P Restart:stop_after_steps=1
  rc=$?
  set -e
  [ "$rc" -eq 3 ] || { echo "run of N = $n ended with status $rc, not 3 (stopped after its first step)"; exit 1; }
  read -r wall rss_kb < <(tail -1 "time_$n.txt")  # time says first that the status was 3
  per=$(awk -v w="$wall" -v n="$n" 'BEGIN {print w / n * 1e6}')
  norm=$(awk -v p="$per" -v n="$n" 'BEGIN {print p / (log(n) / log(2))}')
  [ -n "$first" ] || first=$norm
  printf "%10d %9.2f %12.3f %16.2f %14.0f\n" "$n" "$wall" "$per" "$(awk -v a="$norm" -v b="$first" 'BEGIN {print a / b}')" \
    "$(awk -v r="$rss_kb" -v n="$n" 'BEGIN {print r * 1024 / n}')"
  phases+=("$(awk -F, -v n="$n" '/^#/ {next} !h {for (i = 1; i <= NF; i++) c[$i] = i; h = 1; next}
      {w = $c["wall_s"]; t = $c["tree_s"]; g = $c["gravity_walk_s"]; d = $c["sph_density_s"]; f = $c["sph_force_s"];
       o = $c["io_s"]; printf "%10d %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f", n, t / n * 1e6, g / n * 1e6, d / n * 1e6,
       f / n * 1e6, o / n * 1e6, (w - t - g - d - f - o) / n * 1e6}' "run_$n/timing.csv")")
  rm -rf "run_$n" "ics_$n.hdf5"
done
echo
echo "microseconds per particle:"
printf "%10s %8s %8s %8s %8s %8s %8s\n" N tree gravity density forces io rest
printf "%s\n" "${phases[@]}"
