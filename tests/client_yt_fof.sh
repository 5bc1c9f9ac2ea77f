#!/usr/bin/env bash
# FoF groups in a GADGET-2-style periodic snapshot, then yt opens the catalogue.
# Usage: client_yt_fof.sh BIN_DIR
source "$(dirname "$0")/script_setup.sh" "$1"
cd "$work"
"$py" "$here/make_gadget_fixture.py" snapshot_005.hdf5
"$bin/protogal-fof" -q snapshot_005.hdf5 -o fof -P FoF:b=0.2
"$py" "$here/client_yt_fof.py" fof/fof_tab_005.hdf5 planted
