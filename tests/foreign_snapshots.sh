#!/usr/bin/env bash
# Every analysis tool on one known system written as GADGET-4, GADGET-2 (single and
# multi-file), SWIFT and legacy binary (SnapFormat 1 little-endian, 2 big-endian)
# snapshots (tests/make_foreign_snapshots.py), against the known answers.
# Usage: foreign_snapshots.sh BIN_DIR
source "$(dirname "$0")/script_setup.sh" "$1"
"$py" "$here/make_foreign_snapshots.py" "$work/in"
for v in gadget4.hdf5 gadget2.hdf5 gadget2_multi.0.hdf5 swift.hdf5 binary1_le binary2_be; do
  o="$work/$v.out"
  mkdir -p "$o"
  snap="$work/in/$v"
  "$bin/protogal-fof" -q "$snap" -o "$o/fof" -P FoF:primary_types=0,1 -P FoF:b=0.2
  "$bin/protogal-rotcurve" -q "$snap" -o "$o/vc.csv" -P Rotcurve:rmin=10 -P Rotcurve:rmax=80 -P Rotcurve:bins=8
  "$bin/protogal-hotgas" -q "$snap" -o "$o/hot.csv"
  "$bin/protogal-map" -q "$snap" -o "$o/map.fits" -P Map:frame=200 -P Map:pixels=64
  # The same curve about the largest FoF group's centre, from the catalogue just written.
  tab=$(ls "$o"/fof/fof_tab_*.hdf5 | grep -v '\.0\.hdf5$' | head -1)
  "$bin/protogal-rotcurve" -q "$snap" -o "$o/vc_fof.csv" -P Rotcurve:rmin=10 -P Rotcurve:rmax=80 -P Rotcurve:bins=8 \
    -P Rotcurve:centre=fof -P Rotcurve:catalogue="$tab"
done
"$py" "$here/check_foreign.py" "$work"
