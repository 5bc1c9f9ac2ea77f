#!/usr/bin/env bash
# The galaxy pipeline's CI-sized chain through make (pipelines/galaxy, target tiny: 250 gas +
# 250 DM for A and B, 1000 + 250 for C, z = 30 to 10), then checks that every product
# exists, is complete and is consistent, and that make re-runs only what a change touches.
# With PROCESSES, the simulator and protogal-fof run on that many processes of one thread
# (MPIRUN, the MPI build), one run at a time, and each run's timing.csv must say so.
# Usage: pipeline_galaxy.sh BIN_DIR [PROCESSES]
source "$(dirname "$0")/script_setup.sh" "$1"
mk="make -s -f $here/../pipelines/galaxy/Makefile BIN=$bin TINY_OUT=$work/out"
if [ -n "${2:-}" ]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
  $mk MPIRUN="mpirun --oversubscribe -np $2" tiny > "$work/log.txt" < /dev/null
  for run in A B C; do
    processes=$("$py" -c 'import sys; sys.path.insert(0, sys.argv[1]); from sim_outputs import table
print(int(table(sys.argv[2], "timing.csv")["processes"][-1]))' "$here" "$work/out/$run")
    [ "$processes" = "$2" ] || { echo "FAIL run $run went on '$processes' processes, not $2"; exit 1; }
  done
  echo "ok   runs A, B and C on $2 processes (timing.csv)"
else
  $mk -j2 tiny > "$work/log.txt"
fi
"$py" "$here/check_galaxy_products.py" "$work/out"
# Nothing left to do, and a changed plot script redoes figures only, never a simulation.
if [ -n "$($mk -n tiny | grep -v '^make' | grep -E 'protogal-(sim|ics|fof|map|hotgas|rotcurve)' || true)" ]; then
  echo "FAIL up-to-date chain would run a tool again"; exit 1
fi
echo "ok   nothing to redo"
touch "$here/../pipelines/galaxy/plot_galaxy.py"
plan=$($mk -n tiny | grep -v '^make' || true)
if echo "$plan" | grep -q 'protogal-sim'; then echo "FAIL a plot-script change re-runs simulations"; exit 1; fi
if ! echo "$plan" | grep -q 'plot_galaxy.py'; then echo "FAIL a plot-script change does not redo the figures"; exit 1; fi
echo "ok   a plot-script change redoes the figures only"
