#!/usr/bin/env bash
# cmake --install into a scratch prefix; the installed tools, run from PREFIX/bin, find
# their tables in PREFIX/share/protogal/data and run the Evrard chain through the installed
# pipeline in a scratch folder. Usage: install_tree.sh BUILD_DIR
source "$(dirname "$0")/script_setup.sh" "$1/bin"
prefix="$work/prefix"
cmake --install "$1" --prefix "$prefix" > "$work/install.log" || { cat "$work/install.log"; exit 1; }
fail=0
for tool in ics sim energy profile sampling rotcurve hotgas fof map; do
  [ -x "$prefix/bin/protogal-$tool" ] || { echo "FAIL protogal-$tool not installed"; fail=1; }
done
[ -f "$prefix/share/protogal/data/sd93/m-10.cie" ] || { echo "FAIL data/sd93 not installed"; fail=1; }
[ "$fail" = 0 ] && echo "ok   nine tools in $prefix/bin, tables in share/protogal/data"
mkdir "$work/run" && cd "$work/run"
# Nothing of the source tree on the way: only the installed Makefile and PREFIX/bin.
env -u PROTOGAL_DATA_DIR PATH="$prefix/bin:/usr/bin:/bin" \
  make -s -f "$prefix/share/protogal/pipelines/evrard/Makefile" tiny -j2 > log.txt 2>&1 ||
  { cat log.txt; echo "FAIL the installed Evrard pipeline"; exit 1; }
grep -q "^\[out-tiny/N1000/run\] start" log.txt && echo "ok   the installed pipeline ran the installed protogal-sim" ||
  { echo "FAIL no progress line from the installed run"; fail=1; }
# The reference solution was found by name in the installed share folder.
if grep -q "reference $prefix/share/protogal/data/evrard/ppm1oaf_SM93_t0.8 " out-tiny/N1000/reference_t0.8.csv; then
  echo "ok   Profile:reference found in the installed data"
else
  echo "FAIL reference not from the installed data: $(head -1 out-tiny/N1000/reference_t0.8.csv)"; fail=1
fi
# Cooling by name from the installed tables.
"$prefix/bin/protogal-ics" rotating-sphere -q -o rot.hdf5 -P Rotating:N_gas=100 -P Rotating:N_dm=100
cat > sim.yml <<'YML'
InitialConditions: {file: rot.hdf5}
Gravity: {softening_type0: 2.0, softening_type1: 5.0}
Cooling: {model: table, table: m-10}
TimeIntegration: {time_end: 1, max_step: 0.5}
Output: {directory: rot}
YML
"$prefix/bin/protogal-sim" -q sim.yml
if grep -q "^# cooling: Sutherland & Dopita (1993) CIE table m-10 ($prefix/share/protogal/data/sd93/m-10.cie)" rot/energy.csv; then
  echo "ok   Cooling:table m-10 found in the installed data"
else
  echo "FAIL cooling: $(grep '^# cooling' rot/energy.csv)"; fail=1
fi
"$py" "$here/check_pipeline_products.py" evrard out-tiny || fail=1
exit $fail
