#!/usr/bin/env bash
# A periodic dark-matter box through the simulator (TreePM): 16^3 particles in 200 Mpc/h from
# z = 49 to z = 0. Checks: a run stopped and resumed from its checkpoint ends bit-identical
# to an uninterrupted one (the held long-range force is in the checkpoint); the total
# momentum stays at rounding level of sum m |v|; E_tot + E_LI (Layzer-Irvine) is conserved to
# 1% of |E_pot|; every position stays inside the box; protogal-fof and protogal-power take the
# snapshots and yt opens them as periodic and cosmological (boxes with gas: box_gas.sh).
# A clustered box (16^3 in 12.5 Mpc/h, six levels of time steps at z = 0) keeps E_tot + E_LI
# to 2% of |E_pot|: the held mesh force is corrected for particles on short steps (7.5%
# without the correction).
# Usage: box_run.sh BIN_DIR
source "$(dirname "$0")/script_setup.sh" "$1"
cd "$work"
"$bin/protogal-ics" cdm-box -q -o box.hdf5 -P Box:N=16 -P Box:size=200
printf '3\n1\n' > outputs.txt
printf 'InitialConditions: {file: box.hdf5}\nGravity: {softening_type1: 400.0, pm_mesh: 32}\nTimeIntegration: {time_end: 1.0, max_step: 0.05}\nOutput: {output_list: outputs.txt}\n' > run.yml
export OMP_NUM_THREADS=2
"$bin/protogal-sim" -q run.yml -P Output:directory=ref
stop_and_resume run.yml cut 40
"$bin/protogal-ics" cdm-box -q -o clustered.hdf5 -P Box:N=16 -P Box:size=12.5
"$bin/protogal-sim" -q run.yml -P InitialConditions:file=clustered.hdf5 -P Output:directory=clustered \
  -P Gravity:softening_type1=31.25
"$bin/protogal-fof" -q ref/snap_0003.hdf5 -o fof > /dev/null
"$bin/protogal-power" -q ref/snap_0003.hdf5 -o power.csv -P Power:mesh=64
"$py" - "$here" <<'PY'
import os, sys
import h5py, numpy as np
sys.path.insert(0, sys.argv[1])
sys.path.insert(0, os.path.join(sys.argv[1], "..", "pipelines", "common"))
from checks import check, finish
import protocsv
a, b = h5py.File("ref/snap_0003.hdf5", "r"), h5py.File("cut/snap_0003.hdf5", "r")
check("resumed run bit-identical to the uninterrupted one",
      all(np.array_equal(a["PartType1"][k][()], b["PartType1"][k][()]) for k in a["PartType1"]))
box = a["Header"].attrs["BoxSize"]
x, v, m = a["PartType1/Coordinates"][()], a["PartType1/Velocities"][()], a["PartType1/Masses"][()]
check("every position inside [0, BoxSize)", bool(np.all((x >= 0) & (x < box))))
p = np.abs((m[:, None] * v).sum(axis=0)).max() / (m * np.linalg.norm(v, axis=1)).sum()
check(f"total momentum {p:.2e} of sum m |v| (< 1e-3)", p < 1e-3)
col = lambda name: np.array(protocsv.column("ref/energy.csv", name))
e = col("E_tot") + col("E_LI")
drift = np.abs(e - e[0]).max() / np.abs(col("E_pot")).max()
check(f"Layzer-Irvine: E_tot + E_LI within {drift:.2e} of |E_pot| (< 1e-2)", drift < 1e-2)
check("FoF catalogue written", os.path.exists("fof/fof_tab_0003.hdf5"))
ccol = lambda name: np.array(protocsv.column("clustered/energy.csv", name))
e = ccol("E_tot") + ccol("E_LI")
drift = np.abs(e - e[0]).max() / np.abs(ccol("E_pot")).max()
check(f"clustered box ({int(ccol('levels').max())} step levels): E_tot + E_LI within {drift:.2e} of |E_pot| (< 2e-2)",
      drift < 2e-2 and ccol("levels").max() >= 4)
import yt
yt.set_log_level(40)
ds = yt.load("ref/snap_0003.hdf5")
check("yt opens the z = 0 box as a periodic, cosmological dataset",
      bool(ds.cosmological_simulation) and all(ds.periodicity) and abs(ds.current_redshift) < 1e-9
      and np.allclose(ds.domain_right_edge.to("code_length").d, box)
      and len(ds.all_data()["all", "particle_mass"]) == len(m))
check("power spectrum of the z = 0 box", len(protocsv.column("power.csv", "P")) > 5)
finish()
PY
