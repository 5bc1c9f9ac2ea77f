#!/usr/bin/env bash
# FoF groups in a GADGET-2-style periodic snapshot, then yt opens the catalogue.
# Usage: client_yt_fof.sh BIN_DIR
set -eu
bin=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3   # Debian's python3-yt and h5py live with the system interpreter
[ -x "$py" ] || py=python3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
"$py" "$here/make_gadget_fixture.py" snapshot_005.hdf5
"$bin/protogal-fof" -q snapshot_005.hdf5 -o fof -P FoF:b=0.2
"$py" "$here/client_yt_fof.py" fof/fof_tab_005.hdf5 planted
