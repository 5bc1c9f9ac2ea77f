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
#  - with Output:file_per_process each of 4 processes writes its particles as a piece of a
#    multi-file snapshot: together the particles of the one-file snapshot, bit for bit;
#    protogal-profile reads the set as the one file, and yt opens it;
#  - yt opens the snapshot with the gas fields.
# (Comoving runs and periodic boxes on several processes: mpi_cosmo.sh.)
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
mpi 4 "$bin/protogal-sim" "${evrard[@]}" -P Output:directory=pieces4 -P Output:file_per_process=true
"$bin/protogal-profile" -q np4/snap_0002.hdf5 -o np4/profile.csv
"$bin/protogal-profile" -q pieces4/snap_0002.0.hdf5 -o pieces4/profile.csv
mpi_stopped 4 30 resume44 "${evrard[@]}" && mpi 4 "$bin/protogal-sim" "${evrard[@]}" -P Output:directory=resume44 --restart
mpi_stopped 4 30 resume42 "${evrard[@]}" && mpi 2 "$bin/protogal-sim" "${evrard[@]}" -P Output:directory=resume42 --restart
"$py" - "$here" <<'PY'
import sys
import numpy as np
sys.path.insert(0, sys.argv[1])
from checks import check, finish
from sim_outputs import by_id, table, worst_relative

woken1 = table("blast1", "timing.csv")["woken"][0]
for d in ("blast2", "blast4"):
    worst = max(worst_relative(by_id(f"blast1/{n}"), by_id(f"{d}/{n}")) for n in ("snap_0001.hdf5", "snap_0002.hdf5"))
    woken = table(d, "timing.csv")["woken"][0]
    check(f"{d}: the blast's gas state (x, v, rho, h, u) at t = 0.05 and 0.1 within 1e-12 of one process "
          f"({worst:.1e}), {woken:.0f} particles woken by the limiter as on one process", worst <= 1e-12 and
          woken == woken1 and woken > 100)

# The halo's counts: nothing on one process; on several, what its exchanges sent is part of bytes_sent
# and at least a record of 112 bytes (GhostRecord) for each ghost received.
t1 = table("blast1", "timing.csv")
ok = t1["sph_bytes_sent"][0] == 0 and t1["ghosts_received"][0] == 0
for d in ("blast2", "blast4", "np4"):  # the blast without gravity: the halo sends everything
    t = table(d, "timing.csv")
    sph, ghosts, total = t["sph_bytes_sent"][0], t["ghosts_received"][0], t["bytes_sent"][0]
    print(f"     ({d}: {ghosts:.0f} ghosts received, the halo sent {sph:.3g} of {total:.3g} bytes)")
    ok = ok and ghosts > 0 and 112 * ghosts <= sph and (sph == total if d.startswith("blast") else sph < total)
check("the SPH halo's bytes and ghosts in timing.csv: none on one process, on 2 and 4 part of bytes_sent", ok)

pairs1 = sorted(zip(table("merge1", "merges.csv")["survivor_id"], table("merge1", "merges.csv")["absorbed_id"]))
for d in ("merge2", "merge4"):
    m = table(d, "merges.csv")
    worst = worst_relative(by_id("merge1/snap_0002.hdf5"), by_id(f"{d}/snap_0002.hdf5"))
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
    a, b = by_id(f"np4/{n}"), by_id(f"resume44/{n}")
    same &= all(np.array_equal(a[k], b[k]) for k in a)
check("4 processes stopped and resumed on 4: the bits of the uninterrupted run", same)
top_steps = round(0.8 / 0.02)  # max_step 0.02
rebalances = table("recut4", "timing.csv")["rebalances"][0]
check(f"Processes:imbalance=0 cuts the domains at the start and every synchronisation point but the last "
      f"({rebalances:.0f} times in {top_steps} top steps)", rebalances == top_steps)
import glob
import h5py
pieces = sorted(glob.glob("pieces4/snap_0002.*.hdf5"))
headers = [dict(h5py.File(f, "r")["Header"].attrs) for f in pieces]
whole = by_id("np4/snap_0002.hdf5")
with h5py.File("np4/snap_0002.hdf5", "r") as f:
    ids = np.sort(f["PartType0/ParticleIDs"][()])
joined = {}
with_ids = np.concatenate([h5py.File(f, "r")["PartType0/ParticleIDs"][()] for f in pieces])
for k in whole:
    joined[k] = np.concatenate([h5py.File(f, "r")[f"PartType0/{k}"][()] for f in pieces])[np.argsort(with_ids)]
check(f"file_per_process on 4 processes: {len(pieces)} pieces, each with NumFilesPerSnapshot 4 and NumPart_Total "
      f"2000, together the particles of the one-file snapshot bit for bit",
      len(pieces) == 4 and all(int(h["NumFilesPerSnapshot"]) == 4 and int(h["NumPart_Total"][0]) == 2000
                               for h in headers) and np.array_equal(np.sort(with_ids), ids)
      and all(np.array_equal(joined[k], whole[k]) for k in whole))
pa, pb = table("np4", "profile.csv"), table("pieces4", "profile.csv")
check("protogal-profile reads the multi-file set as the one file (every column within 1e-12)",
      all(np.allclose(pa[k], pb[k], rtol=1e-12, atol=0) for k in pa))

import yt
yt.set_log_level(50)
ad = yt.load("pieces4/snap_0002.0.hdf5").all_data()
check("yt opens the multi-file set: all 2000 gas particles", int(ad["PartType0", "density"].size) == 2000)
ds = yt.load("np4/snap_0002.hdf5")
ad = ds.all_data()
rho = ad["PartType0", "density"]
check(f"yt opens the snapshot 4 processes wrote: 2000 gas particles with densities (max {float(rho.max()):.3g})",
      int(rho.size) == 2000 and float(rho.min()) > 0)
finish()
PY
