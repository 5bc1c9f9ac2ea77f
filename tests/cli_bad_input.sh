#!/usr/bin/env bash
# Bad input reaches the user as one clear line and a non-zero exit, and leaves no file at
# the output name. Usage: cli_bad_input.sh BIN_DIR
set -u
bin=$(cd "$1" && pwd)
# Debian's interpreter: h5py comes from python3-h5py, not from a pyenv or venv on PATH.
py=/usr/bin/python3
[ -x "$py" ] || py=python3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
pass=0
fail=0

# expect_failure NAME OUTPUT_FILE EXPECTED_SUBSTRING -- COMMAND...
expect_failure() {
  local name=$1 out=$2 want=$3
  shift 4
  local msg rc
  msg=$("$@" 2>&1 >/dev/null)
  rc=$?
  if [ $rc -eq 0 ]; then
    echo "FAIL $name: exit status 0"; fail=$((fail + 1)); return
  fi
  if ! grep -qF -- "$want" <<<"$msg"; then
    echo "FAIL $name: message lacks '$want': $msg"; fail=$((fail + 1)); return
  fi
  if [ "$(wc -l <<<"$msg")" -gt 2 ]; then
    echo "FAIL $name: more than a one-line reason: $msg"; fail=$((fail + 1)); return
  fi
  if [ -n "$out" ] && ls "$out"* >/dev/null 2>&1; then
    echo "FAIL $name: left $(ls "$out"*)"; fail=$((fail + 1)); return
  fi
  echo "ok   $name: $msg"; pass=$((pass + 1))
}

"$bin/protogal-ics" king -q -o good.hdf5 -P King:N=200 || { echo "FAIL: cannot make good ICs"; exit 1; }

expect_failure "missing parameter file" ics.hdf5 "cannot read parameter file 'nope.yml'" -- \
  "$bin/protogal-ics" king nope.yml -o ics.hdf5
printf 'King:\n  Wnull: 5\n' > unknown.yml
expect_failure "unknown key" ics.hdf5 "unknown.yml:2: King:Wnull: unknown parameter" -- \
  "$bin/protogal-ics" king unknown.yml -o ics.hdf5
printf 'King:\n  N: lots\n' > type.yml
expect_failure "wrong type" ics.hdf5 "King:N: expected an integer, got 'lots'" -- \
  "$bin/protogal-ics" king type.yml -o ics.hdf5
expect_failure "negative particle number" ics.hdf5 "King:N: value -10 out of range" -- \
  "$bin/protogal-ics" king -o ics.hdf5 -P King:N=-10
expect_failure "W0 out of range" ics.hdf5 "King:W0: value 40 out of range" -- \
  "$bin/protogal-ics" king -o ics.hdf5 -P King:W0=40
expect_failure "unknown model" ics.hdf5 "unknown model 'plumber' (known models: king" -- \
  "$bin/protogal-ics" plumber -o ics.hdf5
expect_failure "bad override syntax" ics.hdf5 "must have the form Section:key=value" -- \
  "$bin/protogal-ics" king -o ics.hdf5 -P King.N=5

sim_yml() {  # sim_yml ICS OUTDIR
  printf 'InitialConditions:\n  file: %s\nUnits:\n  GravityConstantInternal: 1\nGravity:\n  softening_type1: 0.02\nTimeIntegration:\n  time_end: 0.1\n  max_step: 0.05\nOutput:\n  directory: %s\n' "$1" "$2"
}
# A TreePM mesh so coarse that the tree's short-range cut-off passes half the box, where the
# nearest image ends: refused, naming the keys and the smallest mesh that works.
"$bin/protogal-ics" cdm-box -q -o coarse_box.hdf5 -P Box:N=8 -P Box:size=50
printf 'InitialConditions: {file: coarse_box.hdf5}\nGravity: {softening_type1: 100.0, pm_mesh: 8}\nTimeIntegration: {time_end: 0.1, max_step: 0.05}\nOutput: {directory: out_coarse}\n' > coarse.yml
expect_failure "sim: TreePM mesh too coarse for its cut-off" out_coarse/snap_0000.hdf5 "take Gravity:pm_mesh >= 14" -- \
  "$bin/protogal-sim" -q coarse.yml
head -c 3000 good.hdf5 > truncated.hdf5
sim_yml truncated.hdf5 out_trunc > trunc.yml
expect_failure "truncated HDF5" out_trunc/snap_0000.hdf5 "truncated.hdf5" -- "$bin/protogal-sim" trunc.yml
"$py" - <<'PY'
import h5py, numpy as np
with h5py.File("noheader.hdf5", "w") as f:
    g = f.create_group("PartType1"); g["Coordinates"] = np.zeros((3, 3))
with h5py.File("good.hdf5") as src, h5py.File("mismatch.hdf5", "w") as f:
    src.copy("Header", f); g = f.create_group("PartType1")
    for k in ("Velocities", "ParticleIDs", "Masses"): g[k] = src["PartType1/" + k][:]
    g["Coordinates"] = src["PartType1/Coordinates"][:-1]
with h5py.File("good.hdf5") as src, h5py.File("dupids.hdf5", "w") as f:
    src.copy("Header", f); src.copy("PartType1", f)
    ids = f["PartType1/ParticleIDs"]; a = ids[:]; a[5] = a[6]; ids[...] = a
# Another code's layout: SWIFT-style (BoxSize 3-vector, /Units with SWIFT's names, float32,
# no NumFilesPerSnapshot) in N-body units, and a cosmological (z = 30) GADGET-2-style file.
with h5py.File("good.hdf5") as src, h5py.File("swiftlike.hdf5", "w") as f:
    h = f.create_group("Header")
    n = src["Header"].attrs["NumPart_ThisFile"]
    h.attrs["NumPart_ThisFile"] = n; h.attrs["NumPart_Total"] = n
    h.attrs["NumPart_Total_HighWord"] = np.zeros(6, "u4"); h.attrs["MassTable"] = np.zeros(6)
    h.attrs["Time"] = 0.0; h.attrs["BoxSize"] = np.array([10.0, 10.0, 10.0]); h.attrs["Flag_Entropy_ICs"] = 0
    u = f.create_group("Units")
    u.attrs["Unit length in cgs (U_L)"] = [3.085678e21]; u.attrs["Unit mass in cgs (U_M)"] = [1.989e43]
    u.attrs["Unit time in cgs (U_t)"] = [3.085678e16]
    g = f.create_group("PartType1")
    for k in ("Coordinates", "Velocities", "Masses"): g[k] = src["PartType1/" + k][:].astype("f4")
    g["ParticleIDs"] = src["PartType1/ParticleIDs"][:].astype("u4")
with h5py.File("good.hdf5") as src, h5py.File("cosmo.hdf5", "w") as f:
    src.copy("PartType1", f); src.copy("Header", f)
    f["Header"].attrs["Redshift"] = 30.0; f["Header"].attrs["Time"] = 1 / 31.0
PY
sim_yml swiftlike.hdf5 out_swift > swift.yml
if "$bin/protogal-sim" -q swift.yml && [ -f out_swift/snap_0001.hdf5 ]; then
  echo "ok   runs from SWIFT-style initial conditions"; pass=$((pass + 1))
else
  echo "FAIL runs from SWIFT-style initial conditions"; fail=$((fail + 1))
fi
# Without a Units section the run adopts the units the initial conditions declare (G = 1 here).
sim_yml good.hdf5 out_nounits | grep -v -e '^Units:' -e 'GravityConstantInternal' > nounits.yml
if "$bin/protogal-sim" -q nounits.yml && "$py" -c "import h5py, sys; sys.exit(int(h5py.File('out_nounits/snap_0001.hdf5', 'r')['Parameters'].attrs['GravityConstantInternal'] != 1.0))"; then
  echo "ok   adopts the initial conditions' units when no Units section is given"; pass=$((pass + 1))
else
  echo "FAIL adopts the initial conditions' units"; fail=$((fail + 1))
fi
sim_yml cosmo.hdf5 out_cosmo > cosmo.yml
expect_failure "cosmological ICs without a cosmology named" out_cosmo/snap_0000.hdf5 "without a cosmology" -- "$bin/protogal-sim" cosmo.yml
sim_yml noheader.hdf5 out_nohdr > nohdr.yml
expect_failure "HDF5 without /Header" out_nohdr/snap_0000.hdf5 "missing group /Header" -- "$bin/protogal-sim" nohdr.yml
sim_yml mismatch.hdf5 out_mis > mis.yml
expect_failure "mismatched dataset lengths" out_mis/snap_0000.hdf5 "Coordinates has shape (199, 3), expected (200, 3)" -- "$bin/protogal-sim" mis.yml
sim_yml dupids.hdf5 out_dup > dup.yml
expect_failure "duplicate particle IDs" out_dup/snap_0000.hdf5 "duplicate particle ID 7" -- "$bin/protogal-sim" dup.yml
sim_yml good.hdf5 out_g > g.yml
expect_failure "units differ from the file" out_g/snap_0000.hdf5 "differ from the Units section" -- \
  "$bin/protogal-sim" g.yml -P Units:GravityConstantInternal=0
expect_failure "no softening" out_g/snap_0000.hdf5 "Gravity:softening_type1 must be > 0" -- \
  "$bin/protogal-sim" g.yml -P Gravity:softening_type1=0
expect_failure "unknown cooling table" out_g/snap_0000.hdf5 "Cooling:table: 'm-11' is neither a file nor a known table (looked in" -- \
  "$bin/protogal-sim" g.yml -P Cooling:model=table -P Cooling:table=m-11
expect_failure "unknown table lists the available ones" out_g/snap_0000.hdf5 "available: m+05, m-00, m-05, m-10, m-15, m-20, m-30, mzero" -- \
  "$bin/protogal-sim" g.yml -P Cooling:model=table -P Cooling:table=m-11
expect_failure "hotgas: unknown table" hot.csv "Hotgas:table: 'solar'" -- \
  "$bin/protogal-hotgas" good.hdf5 -o hot.csv -P Hotgas:table=solar
expect_failure "hotgas: no gas" hot.csv "has no gas particles" -- "$bin/protogal-hotgas" good.hdf5 -o hot.csv
# A file that cannot be written (a full disk; here a file-size limit of 64 kB): one line
# naming the file, exit status 2, no partial file under the final name, and no crash on
# the way out (HDF5's exit clean-up used to segfault on the half-closed file).
"$bin/protogal-ics" king -q -o big.hdf5 -P King:N=4000
sim_yml big.hdf5 out_full > full.yml
rc=0
msg=$( (ulimit -f 64; "$bin/protogal-sim" -q full.yml) 2>&1) || rc=$?
if [ "$rc" -eq 2 ] && grep -q "out_full/snap_0000.hdf5" <<<"$msg" && [ ! -e out_full/snap_0000.hdf5 ] &&
   [ -z "$(ls out_full | grep -v -e energy.csv -e timesteps.csv || true)" ]; then
  echo "ok   full disk: $msg"; pass=$((pass + 1))
else
  echo "FAIL full disk: status $rc, $msg, left: $(ls out_full)"; fail=$((fail + 1))
fi
# Sizes from a file are not trusted: a binary record that claims 2 GB in a 300-byte file,
# and a YAML complex key (both found by tests/fuzz/run.sh).
"$py" -c "
import struct
hdr = struct.pack('<6i', 0, 16, 0, 0, 0, 0) + bytes(232)
open('huge_record', 'wb').write(struct.pack('<i', 256) + hdr + struct.pack('<i', 256) + struct.pack('<I', 2**31))"
expect_failure "binary record longer than the file" "" "more than the" -- "$bin/protogal-fof" huge_record -o fof_huge
"$py" -c "
import struct
hdr = struct.pack('<6i', 0, 10**9, 0, 0, 0, 0) + struct.pack('<6d', 0, 0.01, 0, 0, 0, 0) + bytes(184)
rec = lambda b: struct.pack('<i', len(b)) + b + struct.pack('<i', len(b))
open('header_count', 'wb').write(rec(hdr) + rec(bytes(48)) + rec(bytes(48)) + rec(bytes(16)))"
expect_failure "binary header claims 1e9 particles" "" "block POS holds 48 bytes, expected 3000000000" -- \
  "$bin/protogal-fof" header_count -o fof_count
printf -- '? [a, b]\n: 1\n' > complex_key.yml
expect_failure "YAML complex key" "" "complex_key.yml:1: a section must be a plain name" -- \
  "$bin/protogal-sim" complex_key.yml
printf 'InitialConditions:\n  file: good.hdf5\n' > req.yml
expect_failure "missing required key" out_g/snap_0000.hdf5 "missing required parameter TimeIntegration:max_step" -- "$bin/protogal-sim" req.yml
expect_failure "massfunction: a snapshot, not a group catalogue" mf.csv "no Ngroups_Total: not a group catalogue" -- \
  "$bin/protogal-massfunction" good.hdf5 -o mf.csv -P MassFunction:min_particles=1
"$bin/protogal-fof" -q good.hdf5 -o fof_iso -P FoF:linking_length=0.1 -P FoF:min_length=2 > /dev/null 2>&1
expect_failure "massfunction: an isolated run's catalogue" mf.csv "Header/BoxSize is 0: a mass function needs" -- \
  "$bin/protogal-massfunction" fof_iso/fof_tab_0000.hdf5 -o mf.csv
expect_failure "energy: missing snapshot" diff.csv "no such file" -- \
  "$bin/protogal-energy" diffusion good.hdf5 absent.hdf5 -o diff.csv
printf 'time,E_tot\n0,1\n' > short.csv
expect_failure "energy: statistics without columns" cons.csv "missing column" -- \
  "$bin/protogal-energy" conservation short.csv -o cons.csv

# SIGINT: the run writes a checkpoint, exits with status 3, and --restart finishes it.
"$bin/protogal-ics" king -q -o sig.hdf5 -P King:N=1000
sim_yml sig.hdf5 out_sig > sig.yml
"$bin/protogal-sim" -q sig.yml -P TimeIntegration:time_end=30 &
pid=$!
sleep 1
kill -INT $pid
wait $pid
rc=$?
if [ $rc -eq 3 ] && [ -f out_sig/restart/restart.hdf5 ] && [ ! -f out_sig/snap_0001.hdf5 ] &&
   "$bin/protogal-sim" -q sig.yml -P TimeIntegration:time_end=30 --restart && [ -f out_sig/snap_0001.hdf5 ]; then
  echo "ok   SIGINT checkpoints (status 3) and --restart completes the run"; pass=$((pass + 1))
else
  echo "FAIL SIGINT checkpoint/restart (status $rc)"; fail=$((fail + 1))
fi

# A checkpoint whose step ticks are no step of the block hierarchy (one particle's step ends
# before it begins) is refused with the file's name, and the resumed run writes nothing.
"$bin/protogal-sim" -q sig.yml -P TimeIntegration:time_end=30 -P Output:directory=out_ck \
  -P Restart:stop_after_steps=3 > /dev/null 2>&1
"$py" - <<'EOF'
import h5py
with h5py.File("out_ck/restart/restart.hdf5", "r+") as f:
    begin = f["Particles/step_begin"]
    b = begin[()]
    b[5] = f["Particles/step_end"][5] + 1
    begin[...] = b
EOF
expect_failure "checkpoint with a step that ends before it begins" out_ck/snap_0001.hdf5 \
  "out_ck/restart/restart.hdf5': step_begin" -- \
  "$bin/protogal-sim" -q sig.yml -P TimeIntegration:time_end=30 -P Output:directory=out_ck --restart

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
