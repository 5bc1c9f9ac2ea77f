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
# Outliers are normal input: a coordinate of -1.3e306 and particles tens of box lengths
# away in a periodic GADGET-4 file (wrapped into the box), and a far-flung particle in an
# isolated one (its huge kernel is summed over the frame only). Each map takes well under
# a second; before, the first crashed and the others ran for minutes.
"$py" "$here/make_foreign_snapshots.py" "$work" > /dev/null
"$py" - "$work" <<'PY'
import shutil, sys
import h5py
w = sys.argv[1]
for name, edits in {"far": [(3, 0, -1.3e306)], "out": [(3, 0, 21000.0), (5, 1, 27000.0)]}.items():
    shutil.copy(f"{w}/gadget4.hdf5", f"{w}/g4_{name}.hdf5")
    with h5py.File(f"{w}/g4_{name}.hdf5", "r+") as f:
        x = f["PartType1/Coordinates"][:]
        for i, d, v in edits:
            x[i, d] = v
        f["PartType1/Coordinates"][...] = x
shutil.copy(f"{w}/king.hdf5", f"{w}/king_far.hdf5")
with h5py.File(f"{w}/king_far.hdf5", "r+") as f:
    x = f["PartType1/Coordinates"][:]
    x[3, 0] = 27000.0
    f["PartType1/Coordinates"][...] = x
PY
for f in g4_far g4_out king_far; do
  if timeout 20 "$bin/protogal-map" -q "$f.hdf5" -o "$f.fits"; then echo "ok   $f: mapped"
  else echo "FAIL $f: exit status $? (crash, hang or refusal)"; exit 1; fi
done
"$py" "$here/client_astropy_map.py" king_far.fits king_far.hdf5
