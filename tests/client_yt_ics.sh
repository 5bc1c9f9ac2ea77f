#!/usr/bin/env bash
# Makes small flat-LCDM and standard-CDM spheres and opens them with yt. Usage: client_yt_ics.sh BIN_DIR
source "$(dirname "$0")/script_setup.sh" "$1"
cd "$work"
small="-P CDM:N_gas=500 -P CDM:N_dm=500 -P CDM:grid=32"
"$bin/protogal-ics" cdm-sphere -q -o lcdm.hdf5 $small -P CDM:Omega0=0.3 -P CDM:OmegaLambda=0.7 -P CDM:OmegaBaryon=0.045 \
  -P CDM:HubbleParam=0.7 -P CDM:sigma8=0.8 -P CDM:box=20 -P CDM:radius=3
"$bin/protogal-ics" cdm-sphere -q -o scdm.hdf5 $small
"$py" "$here/client_yt_ics.py" lcdm.hdf5 scdm.hdf5
