#!/usr/bin/env bash
# SPH on several processes (issue 15, item 4): each process's gas with copies of the others'
# gas near it (sim/gas_halo), the limiter across processes.
#  - a blast without gravity (the Evrard sphere, its centre 400 times hotter; the shock
#    crosses every top domain's boundary, which meet at the centre, and the limiter wakes
#    hundreds of sleeping particles): 2 and 4 processes give one process's gas state to
#    rounding (1e-12), and wake as many particles;
#  - the Evrard collapse (N = 2000, to t = 0.8): every row of energy.csv within 1e-4 of
#    |E_tot| of one process, also with the domains cut afresh at every synchronisation point;
#  - the blast with merging of all cold gas below 10 gas softenings (nearly 1000 merges at
#    t = 0.05): on 2 and 4 processes the same pairs merge, the state as one process's to 1e-12;
#  - restarts: 4 -> 4 the bits of the uninterrupted run, 4 -> 2 within 1e-4;
#  - a comoving CDM sphere (1000 gas + 1000 dark matter, z = 30 to 4) with cooling and
#    merging, on 1, 2 and 4 processes and restarted 4 -> 2: the galaxy (the largest FoF group
#    of gas, as pipelines/galaxy finds it) within 1% of one process's mass, the merges within
#    10% in number and E_tot + E_rad + E_LI kept as well as one process keeps it (its drift
#    within 10% of one process's). Energies themselves differ there as much as they do on
#    one process between theta = 0.7 and 0.65 (docs/scaling.md): the cooling collapse
#    amplifies the tree's error.
#  - yt opens the snapshot with the gas fields.
# Usage: mpi_gas.sh BIN_DIR
source "$(dirname "$0")/script_setup.sh" "$1"
cd "$work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
mpi() { mpirun --oversubscribe -np "$@"; }
"$bin/protogal-ics" evrard -q -o ics.hdf5 -P Evrard:N=2000
"$py" - <<'PY'
import shutil
import h5py, numpy as np
shutil.copy("ics.hdf5", "blast.hdf5")
with h5py.File("blast.hdf5", "r+") as f:
    r = np.linalg.norm(f["PartType0/Coordinates"][()], axis=1)
    u = f["PartType0/InternalEnergy"][()]
    u[r < 0.15] = 20.0  # 45 particles; u0 = 0.05 elsewhere
    f["PartType0/InternalEnergy"][...] = u
PY
blast=(-q "$here/../pipelines/evrard/sim.yml" -P InitialConditions:file=blast.hdf5 -P Gravity:enabled=false
       -P TimeIntegration:time_end=0.1 -P TimeIntegration:max_step=0.05 -P Output:delta_time=0.05)
evrard=(-q "$here/../pipelines/evrard/sim.yml" -P InitialConditions:file=ics.hdf5 -P TimeIntegration:time_end=0.8
        -P Output:delta_time=0.4 -P Statistics:delta_time=0.1)
"$bin/protogal-sim" "${blast[@]}" -P Output:directory=blast1
for np in 2 4; do mpi $np "$bin/protogal-sim" "${blast[@]}" -P Output:directory=blast$np; done
merge=(-P Merging:enabled=true -P Merging:h_over_softening=10 -P Merging:T_max=1e30)
"$bin/protogal-sim" "${blast[@]}" "${merge[@]}" -P Output:directory=merge1
for np in 2 4; do mpi $np "$bin/protogal-sim" "${blast[@]}" "${merge[@]}" -P Output:directory=merge$np; done
"$bin/protogal-sim" "${evrard[@]}" -P Output:directory=alone
for np in 2 4; do mpi $np "$bin/protogal-sim" "${evrard[@]}" -P Output:directory=np$np; done
mpi 4 "$bin/protogal-sim" "${evrard[@]}" -P Output:directory=recut4 -P Processes:imbalance=0
mpi_stopped 4 30 resume44 "${evrard[@]}" && mpi 4 "$bin/protogal-sim" "${evrard[@]}" -P Output:directory=resume44 --restart
mpi_stopped 4 30 resume42 "${evrard[@]}" && mpi 2 "$bin/protogal-sim" "${evrard[@]}" -P Output:directory=resume42 --restart
"$bin/protogal-ics" cdm-sphere -q -o cdm.hdf5 -P CDM:N_gas=1000 -P CDM:N_dm=1000 -P CDM:grid=32
printf '20\n10\n' > outputs.txt
cdm=(-q "$here/../pipelines/galaxy/sim.yml" -P InitialConditions:file=cdm.hdf5 -P TimeIntegration:time_end=0.2
     -P Merging:enabled=true -P Output:output_list=outputs.txt)
for np in 1 2 4; do mpi $np "$bin/protogal-sim" "${cdm[@]}" -P Output:directory=cdm$np; done
mpi_stopped 4 500 cdm42 "${cdm[@]}"
mpi 2 "$bin/protogal-sim" "${cdm[@]}" -P Output:directory=cdm42 --restart
for d in cdm1 cdm2 cdm4 cdm42; do
  "$bin/protogal-fof" -q $d/snap_0003.hdf5 -o $d/fof -P FoF:primary_types=0 -P FoF:overdensity=1000 -P FoF:b=0.1 \
    -P FoF:min_length=16
done
"$py" - "$here" <<'PY'
import os, sys
import h5py, numpy as np
sys.path.insert(0, sys.argv[1])
from checks import check, finish

def table(d, name):
    rows = [l for l in open(f"{d}/{name}") if not l.startswith("#")]
    cols = rows[0].strip().split(",")
    return {c: np.array([float(r.split(",")[k]) for r in rows[1:]]) for k, c in enumerate(cols)}

def gas(path):
    with h5py.File(path, "r") as f:
        g = f["PartType0"]
        order = np.argsort(g["ParticleIDs"][()])
        return {k: g[k][()][order] for k in ("Coordinates", "Velocities", "Density", "SmoothingLength",
                                             "InternalEnergy")}

woken1 = table("blast1", "timing.csv")["woken"][0]
for d in ("blast2", "blast4"):
    worst = 0.0
    for n in ("snap_0001.hdf5", "snap_0002.hdf5"):
        a, b = gas(f"blast1/{n}"), gas(f"{d}/{n}")
        worst = max(worst, max(np.max(np.abs(a[k] - b[k])) / np.max(np.abs(a[k])) for k in a))
    woken = table(d, "timing.csv")["woken"][0]
    check(f"{d}: the blast's gas state (x, v, rho, h, u) at t = 0.05 and 0.1 within 1e-12 of one process "
          f"({worst:.1e}), {woken:.0f} particles woken by the limiter as on one process", worst <= 1e-12 and
          woken == woken1 and woken > 100)

pairs1 = sorted(zip(table("merge1", "merges.csv")["survivor_id"], table("merge1", "merges.csv")["absorbed_id"]))
for d in ("merge2", "merge4"):
    m = table(d, "merges.csv")
    a, b = gas("merge1/snap_0002.hdf5"), gas(f"{d}/snap_0002.hdf5")
    worst = max(np.max(np.abs(a[k] - b[k])) / np.max(np.abs(a[k])) for k in a) if len(a["Density"]) == len(
        b["Density"]) else np.inf
    check(f"{d}: the same {len(pairs1)} pairs merge as on one process, the gas state at t = 0.1 within 1e-12 "
          f"({worst:.1e})", sorted(zip(m["survivor_id"], m["absorbed_id"])) == pairs1 and len(pairs1) > 500 and
          worst <= 1e-12)

e1 = table("alone", "energy.csv")
scale = abs(e1["E_tot"][0])
print(f"     (one process alone: E_tot changes by {abs(e1['E_tot'][-1] - e1['E_tot'][0]) / scale:.1e} of |E_tot| "
      f"from t = 0 to 0.8)")
for d in ("np2", "np4", "recut4", "resume42"):
    e = table(d, "energy.csv")
    ok = len(e["time"]) == len(e1["time"]) and np.allclose(e["time"], e1["time"])
    worst = {k: np.max(np.abs(e[k] - e1[k])) / scale if ok else np.inf for k in ("E_tot", "E_kin", "E_pot", "E_th")}
    check(f"{d}: every row of energy.csv within 1e-4 of |E_tot| of one process (" +
          ", ".join(f"{k} {v:.1e}" for k, v in worst.items()) + ")", ok and max(worst.values()) <= 1e-4)

same = True
for n in ("snap_0001.hdf5", "snap_0002.hdf5"):
    a, b = gas(f"np4/{n}"), gas(f"resume44/{n}")
    same &= all(np.array_equal(a[k], b[k]) for k in a)
check("4 processes stopped and resumed on 4: the bits of the uninterrupted run", same)
top_steps = round(0.8 / 0.02)  # max_step 0.02
rebalances = table("recut4", "timing.csv")["rebalances"][0]
check(f"Processes:imbalance=0 cuts the domains at the start and every synchronisation point but the last "
      f"({rebalances:.0f} times in {top_steps} top steps)", rebalances == top_steps)
def galaxy(d):
    return table(f"{d}/fof", "largest.csv")["mass"][-1]

def conservation_drift(d):
    e = table(d, "energy.csv")
    c = e["E_tot"] + e["E_rad"] + e["E_LI"]
    return np.max(np.abs(c - c[0])) / np.max(np.abs(e["E_pot"]))

m1, n1, drift1 = galaxy("cdm1"), len(table("cdm1", "merges.csv")["time"]), conservation_drift("cdm1")
print(f"     (CDM sphere on one process: galaxy {m1:.4g} x 1e10 Msun/h, {n1} merges, E_tot + E_rad + E_LI "
      f"drifts by {drift1:.2e} of max |E_pot|)")
for d in ("cdm2", "cdm4", "cdm42"):
    m, n, drift = galaxy(d), len(table(d, "merges.csv")["time"]), conservation_drift(d)
    check(f"{d}: the galaxy's mass at z = 4 within 1% of one process ({m / m1 - 1:+.2%}), merges within 10% "
          f"({n}), E_tot + E_rad + E_LI drifting within 10% of one process's drift ({drift / drift1 - 1:+.1%})",
          abs(m / m1 - 1) <= 0.01 and abs(n / n1 - 1) <= 0.1 and abs(drift / drift1 - 1) <= 0.1)

import yt
yt.set_log_level(50)
ds = yt.load("np4/snap_0002.hdf5")
ad = ds.all_data()
rho = ad["PartType0", "density"]
check(f"yt opens the snapshot 4 processes wrote: 2000 gas particles with densities (max {float(rho.max()):.3g})",
      int(rho.size) == 2000 and float(rho.min()) > 0)
finish()
PY
