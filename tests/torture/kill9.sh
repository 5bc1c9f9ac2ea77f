#!/usr/bin/env bash
# Kill -9 at any instant, during a step or inside a snapshot or checkpoint write, and resume
# (tests/torture/kill9.py says what is checked). Usage: kill9.sh BIN_DIR [KILLS] [SEED] [CASE]
# with CASE evrard (N = 2000, Newtonian) or galaxy (comoving, gas, cooling and merging).
source "$(dirname "$0")/../script_setup.sh" "$1"
"$py" "$here/kill9.py" "$bin" "$work" "${4:-evrard}" "${2:-9}" "${3:-1}"
