#!/usr/bin/env bash
# Projects a rotating sphere (gas and dark matter, R = 100 kpc) in 260 kpc frames and a
# King model (dark matter only, default parameters) with protogal-map and reads the FITS
# with astropy. Usage: client_astropy_map.sh BIN_DIR
source "$(dirname "$0")/script_setup.sh" "$1"
cd "$work"
"$bin/protogal-ics" rotating-sphere -q -o ics.hdf5 -P Rotating:N_gas=2000 -P Rotating:N_dm=2000
"$bin/protogal-map" -q ics.hdf5 -o map.fits -P Map:frame=260 -P Map:pixels=128 -P Map:centre=given
"$py" "$here/client_astropy_map.py" map.fits ics.hdf5
# A dark-matter-only file (every N-body run) with the default parameters: its dark matter alone.
"$bin/protogal-ics" king -q -o king.hdf5 -P King:N=2000
"$bin/protogal-map" -q king.hdf5 -o king.fits
"$py" "$here/client_astropy_map.py" king.fits king.hdf5
