#!/usr/bin/env bash
# Whole-run benchmark: King run 1 of pipelines/king (N = 4096, theta = 1.0, individual
# steps, t = 0 .. 7.5), timed end to end, with the same run at a constant step as the
# baseline measured in the same invocation. Prints wall and CPU seconds and where the
# time went (timing.csv). Usage: bench/king_run1.sh [N] (default 4096)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$root/build/bin
n=${1:-4096}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
"$bin/protogal-ics" king -q -o ics.hdf5 -P King:N="$n"
run() {  # run NAME OVERRIDES...
  local name=$1; shift
  local t0=$(date +%s.%N)
  "$bin/protogal-sim" -q "$root/pipelines/king/sim.yml" -P InitialConditions:file=ics.hdf5 \
    -P Output:directory="$name" -P Output:delta_time=7.5 "$@"
  local t1=$(date +%s.%N)
  awk -F, -v name="$name" -v total="$(echo "$t1 - $t0" | bc)" 'NR==4 {
      printf "%-22s total %.2f s (sim wall %.2f s, cpu %.2f s): tree %.0f%%, walk %.0f%%, integrate %.0f%%, io %.0f%%, %d steps\n",
             name, total, $1, $2, 100*$3/$1, 100*$4/$1, 100*$7/$1, 100*$9/$1, $10 }' "$name/timing.csv"
}
run individual_steps
dtmin=$(awk -F, '/^#/ {next} !c {for (i = 1; i <= NF; i++) if ($i == "dt_min") c = i; next} {print $c}' \
  individual_steps/energy.csv | sort -g | head -1)
run constant_step -P TimeIntegration:individual_steps=false -P TimeIntegration:max_step="$(echo "5 * $dtmin" | bc -l)"
a=$(awk -F, 'NR==4{print $1}' individual_steps/timing.csv); b=$(awk -F, 'NR==4{print $1}' constant_step/timing.csv)
echo "wall-time ratio individual / constant step (5 x smallest individual step): $(echo "scale=3; $a / $b" | bc)"
