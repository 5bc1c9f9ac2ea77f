#!/usr/bin/env bash
# The galaxy pipeline's CI-sized chain through make (pipelines/galaxy, target tiny: 250 gas +
# 250 DM for A and B, 1000 + 250 for C, z = 30 to 10), then checks that every product
# exists, is complete and is consistent, and that make re-runs only what a change touches.
# Usage: pipeline_galaxy.sh BIN_DIR
source "$(dirname "$0")/script_setup.sh" "$1"
mk="make -s -f $here/../pipelines/galaxy/Makefile BIN=$bin TINY_OUT=$work/out"
$mk -j2 tiny > "$work/log.txt"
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
