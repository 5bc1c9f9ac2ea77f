#!/usr/bin/env bash
# Every executable answers --help and --help-params with no other argument: exit 0 and the
# text a user looks for (its usage line; its parameter sections).
# Usage: cli_help.sh BIN_DIR
source "$(dirname "$0")/script_setup.sh" "$1"
fail=0
# check TOOL EXPECTED... : --help-params prints every EXPECTED line start.
check() {
  local tool=$1; shift
  local help params
  if ! help=$("$bin/$tool" --help 2>&1) || ! grep -q "^Usage: .*$tool" <<<"$help"; then
    echo "FAIL $tool --help: $(head -2 <<<"$help")"; fail=1; return
  fi
  if ! params=$("$bin/$tool" --help-params 2>&1); then
    echo "FAIL $tool --help-params: exit status non-zero: $(head -2 <<<"$params")"; fail=1; return
  fi
  for want in "$@"; do
    if ! grep -q "^$want" <<<"$params"; then echo "FAIL $tool --help-params lacks '$want'"; fail=1; return; fi
  done
  echo "ok   $tool: --help and --help-params ($(wc -l <<<"$params") lines)"
}
check protogal-ics "# protogal-ics king" "King:" "Evrard:" "Rotating:" "CDM:" "Box:"
check protogal-sim "Gravity:" "Hydro:" "Cooling:" "TimeIntegration:" "Output:"
check protogal-energy "protogal-energy takes no parameters"
check protogal-profile "Profile:"
check protogal-sampling "Sampling:"
check protogal-rotcurve "Rotcurve:"
check protogal-hotgas "Hotgas:"
check protogal-fof "FoF:"
check protogal-map "Map:"
check protogal-power "Power:"
check protogal-massfunction "MassFunction:"
# One model's parameters alone.
one=$("$bin/protogal-ics" evrard --help-params)
if grep -q "^Evrard:" <<<"$one" && ! grep -q "^King:" <<<"$one"; then echo "ok   protogal-ics evrard --help-params: Evrard only"
else echo "FAIL protogal-ics evrard --help-params"; fail=1; fi
exit $fail
