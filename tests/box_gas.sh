#!/usr/bin/env bash
# A periodic box of gas and dark matter (2 x 16^3 in 50 Mpc/h, no cooling) from z = 49 to
# z = 15, before structure forms: periodic SPH with TreePM gravity (docs/physics.md#periodic-sph).
# Checks:
# - adiabatic: every gas particle keeps its entropy u a^2 / rho_comoving^(2/3) to 1% (the
#   error is the integrator's, second order in the step: halving the step cuts it by more than
#   half); the mean temperature follows T_start (a_start / a)^2 to 3% (above it by the
#   compression of the growing density contrast);
# - without gravity, SPH alone keeps the total momentum at rounding (1e-12 of sum m |v|);
#   with TreePM it stays within the tree's error (1e-3);
# - E_tot + E_LI (Layzer-Irvine, with the thermal energy) constant to 1% of |E_pot|;
# - a run stopped and resumed from its checkpoint ends bit-identical; every position stays
#   inside the box; yt opens the snapshot as periodic and cosmological, with its gas.
# Usage: box_gas.sh BIN_DIR
source "$(dirname "$0")/script_setup.sh" "$1"
cd "$work"
"$bin/protogal-ics" cdm-box -q -o box.hdf5 -P Box:N=16 -P Box:size=50 -P Box:gas=true
printf '30\n15\n' > outputs.txt
printf 'InitialConditions: {file: box.hdf5}\nGravity: {softening_type0: 120.0, softening_type1: 120.0, pm_mesh: 32}\nTimeIntegration: {time_end: 0.0625, max_step: 0.025}\nOutput: {output_list: outputs.txt}\n' > run.yml
export OMP_NUM_THREADS=2
"$bin/protogal-sim" -q run.yml -P Output:directory=ref
"$bin/protogal-sim" -q run.yml -P Output:directory=coarse -P TimeIntegration:max_step=0.05
"$bin/protogal-sim" -q run.yml -P Output:directory=nograv -P Gravity:enabled=false
stop_and_resume run.yml cut 30
"$py" - "$here" <<'PY'
import os, sys
import h5py, numpy as np
sys.path.insert(0, sys.argv[1])
sys.path.insert(0, os.path.join(sys.argv[1], "..", "pipelines", "common"))
from checks import check, finish
import protocsv

def gas(path):
    f = h5py.File(path, "r")
    a = 1 / (1 + f["Header"].attrs["Redshift"])
    g = f["PartType0"]
    order = np.argsort(g["ParticleIDs"][()])
    return a, g["InternalEnergy"][()][order], g["Density"][()][order], g["Masses"][()][order]

def entropy_change(run):
    a0, u0, rho0, _ = gas(f"{run}/snap_0000.hdf5")
    a1, u1, rho1, _ = gas(f"{run}/snap_0002.hdf5")
    return np.abs(u1 * a1**2 / rho1**(2 / 3) / (u0 * a0**2 / rho0**(2 / 3)) - 1)

def momentum(path):
    f = h5py.File(path, "r")
    p, s = np.zeros(3), 0.0
    for t in ("PartType0", "PartType1"):
        v, m = f[t]["Velocities"][()], f[t]["Masses"][()]
        p += (m[:, None] * v).sum(axis=0)
        s += (m * np.linalg.norm(v, axis=1)).sum()
    return np.abs(p).max() / s

fine, coarse = entropy_change("ref"), entropy_change("coarse")
check(f"entropy of every gas particle kept to {fine.max():.2e} (< 1e-2) from z = 49 to 15", fine.max() < 1e-2)
check(f"entropy error second order in the step: {coarse.mean():.2e} at max_step 0.05, {fine.mean():.2e} at 0.025 "
      f"(ratio {coarse.mean() / fine.mean():.2f} > 2)", coarse.mean() > 2 * fine.mean())
a0, u0, _, m0 = gas("ref/snap_0000.hdf5")
a1, u1, _, m1 = gas("ref/snap_0002.hdf5")
track = (m1 * u1).sum() / m1.sum() / ((m0 * u0).sum() / m0.sum() * (a0 / a1)**2)
check(f"mean temperature at z = 15 is {track:.4f} of the adiabatic track T_start (a_start/a)^2 (within 3%)",
      abs(track - 1) < 0.03)
p = max(momentum(f"nograv/snap_000{i}.hdf5") for i in range(3))
check(f"SPH alone (no gravity): total momentum {p:.1e} of sum m |v| (< 1e-12)", p < 1e-12)
p = momentum("ref/snap_0002.hdf5")
check(f"with TreePM gravity: total momentum {p:.1e} of sum m |v| (< 1e-3, the tree's error)", p < 1e-3)
col = lambda name: np.array(protocsv.column("ref/energy.csv", name))
e = col("E_tot") + col("E_LI")
drift = np.abs(e - e[0]).max() / np.abs(col("E_pot")).max()
check(f"Layzer-Irvine with gas: E_tot + E_LI within {drift:.2e} of |E_pot| (< 1e-2)", drift < 1e-2)
a, b = h5py.File("ref/snap_0002.hdf5", "r"), h5py.File("cut/snap_0002.hdf5", "r")
check("resumed gas box bit-identical to the uninterrupted one",
      all(np.array_equal(a[t][k][()], b[t][k][()]) for t in ("PartType0", "PartType1") for k in a[t]))
box = a["Header"].attrs["BoxSize"]
check("every position inside [0, BoxSize)",
      all(bool(np.all((a[t]["Coordinates"][()] >= 0) & (a[t]["Coordinates"][()] < box))) for t in ("PartType0", "PartType1")))
import yt
yt.set_log_level(40)
ds = yt.load("ref/snap_0002.hdf5")
ad = ds.all_data()
check("yt opens the gas box as a periodic, cosmological dataset with its gas",
      bool(ds.cosmological_simulation) and all(ds.periodicity) and abs(ds.current_redshift - 15) < 1e-6
      and len(ad["PartType0", "Masses"]) == len(m1) and len(ad["PartType1", "Masses"]) == 16**3)
finish()
PY
