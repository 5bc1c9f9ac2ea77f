#!/usr/bin/env bash
# A 32^3 + 32^3 periodic box from protogal-ics cdm-box: yt opens it as a cosmological,
# periodic dataset; protogal-power's P(k) agrees with a numpy estimate; a non-periodic
# snapshot is refused by name. Usage: client_yt_box.sh BIN_DIR
source "$(dirname "$0")/script_setup.sh" "$1"
cd "$work"
"$bin/protogal-ics" cdm-box -q -o box.hdf5 -P Box:N=32 -P Box:gas=true
"$bin/protogal-power" -q box.hdf5 -o power.csv -P Power:shot_noise=false -P Power:mesh=128
"$py" "$here/client_yt_box.py" box.hdf5 power.csv
"$bin/protogal-ics" evrard -q -o sphere.hdf5 -P Evrard:N=500
if "$bin/protogal-power" -q sphere.hdf5 -o bad.csv 2> err.txt || ! grep -q "sphere.hdf5': not a periodic snapshot" err.txt || [ -e bad.csv ]; then
  echo "FAIL a non-periodic snapshot: $(cat err.txt)"; exit 1
fi
echo "ok   a non-periodic snapshot is refused by name, no output"
