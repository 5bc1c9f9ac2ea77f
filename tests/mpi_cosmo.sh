#!/usr/bin/env bash
# Periodic boxes on several processes (issue 15, item 8):
#  - a periodic box of gas and dark matter (TreePM; 2 x 16^3 in 50 Mpc/h, z = 49 to 15):
#    without gravity 2 and 4 processes give one process's gas state to rounding; with it,
#    and restarted 4 -> 2, the velocities and densities differ from one process's by less
#    (rms) than one process's differ between theta = 0.5 and 0.45; resumed on as many
#    processes, the bits of the uninterrupted run (the held mesh force moves with the
#    particles); yt opens the box as periodic, with its gas;
#  - the box with all its gas let merge: on 2 processes the same pairs as on one, also those
#    across the box's faces.
# (The comoving CDM sphere with cooling and merging on several processes: mpi_galaxy.sh.)
# Usage: mpi_cosmo.sh BIN_DIR
source "$(dirname "$0")/script_setup.sh" "$1"
cd "$work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
mpi() { mpirun --oversubscribe -np "$@"; }
"$bin/protogal-ics" cdm-box -q -o box.hdf5 -P Box:N=16 -P Box:size=50 -P Box:gas=true
printf '30\n15\n' > box_outputs.txt
printf 'InitialConditions: {file: box.hdf5}\nGravity: {softening_type0: 120.0, softening_type1: 120.0, pm_mesh: 32}\nTimeIntegration: {time_end: 0.0625, max_step: 0.025}\nOutput: {output_list: box_outputs.txt}\n' > box.yml
"$bin/protogal-sim" -q box.yml -P Output:directory=box1
"$bin/protogal-sim" -q box.yml -P Output:directory=box_theta -P Gravity:theta=0.45
"$bin/protogal-sim" -q box.yml -P Output:directory=nograv1 -P Gravity:enabled=false
for np in 2 4; do
  mpi $np "$bin/protogal-sim" -q box.yml -P Output:directory=box$np
  mpi $np "$bin/protogal-sim" -q box.yml -P Output:directory=nograv$np -P Gravity:enabled=false
done
mpi_stopped 4 20 box44 -q box.yml && mpi 4 "$bin/protogal-sim" -q box.yml -P Output:directory=box44 --restart
mpi_stopped 4 20 box42 -q box.yml && mpi 2 "$bin/protogal-sim" -q box.yml -P Output:directory=box42 --restart
merge_all=(-P Merging:enabled=true -P Merging:h_over_softening=100 -P Merging:T_max=1e30)
"$bin/protogal-sim" -q box.yml "${merge_all[@]}" -P Output:directory=boxmerge1
mpi 2 "$bin/protogal-sim" -q box.yml "${merge_all[@]}" -P Output:directory=boxmerge2
"$py" - "$here" <<'PY'
import sys
import numpy as np
sys.path.insert(0, sys.argv[1])
from checks import check, finish
from sim_outputs import by_id, table, worst_relative

def field(d, kind, name):
    return by_id(f"{d}/snap_0002.hdf5", kind, (name,))[name]

def rms_difference(a, b):  # of velocities (gas and dark matter) and gas densities, relative
    out = []
    for kind, name in (("PartType0", "Velocities"), ("PartType1", "Velocities"), ("PartType0", "Density")):
        x, y = field(a, kind, name), field(b, kind, name)
        out.append(np.sqrt(np.sum((x - y) ** 2) / np.sum(x ** 2)))
    return np.array(out)

for d in ("nograv2", "nograv4"):
    # Positions wrap through the faces: compared through the velocities that moved them.
    worst = worst_relative(by_id("nograv1/snap_0002.hdf5"), by_id(f"{d}/snap_0002.hdf5"), skip=("Coordinates",))
    check(f"{d}: the periodic box without gravity, the gas state at z = 15 within 1e-12 of one process "
          f"({worst:.1e})", worst <= 1e-12)
theta = rms_difference("box1", "box_theta")
print(f"     (periodic box, one process, theta 0.5 -> 0.45: rms differences of v_gas, v_dm, rho_gas "
      f"{theta[0]:.1e}, {theta[1]:.1e}, {theta[2]:.1e})")
for d in ("box2", "box4", "box42"):
    r = rms_difference("box1", d)
    check(f"{d}: TreePM with SPH, the rms differences from one process ({r[0]:.1e}, {r[1]:.1e}, {r[2]:.1e}) below "
          f"those of theta 0.5 -> 0.45", bool(np.all(r < theta)))
same = all(np.array_equal(field("box4", k, f), field("box44", k, f))
           for k in ("PartType0", "PartType1") for f in ("Coordinates", "Velocities"))
check("the box on 4 processes stopped and resumed on 4: the bits of the uninterrupted run", same)

def pairs(d):
    m = table(d, "merges.csv")
    return sorted(zip(m["survivor_id"], m["absorbed_id"]))

p1, p2 = pairs("boxmerge1"), pairs("boxmerge2")
check(f"the box with all its gas let merge: on 2 processes the same {len(p2)} pairs as on one ({len(p1)})",
      len(p1) > 1000 and p1 == p2)
rounds1, rounds2 = (table(d, "timing.csv")["merge_rounds"][-1] for d in ("boxmerge1", "boxmerge2"))
check(f"timing.csv counts merging's rounds between the processes: {rounds2:.0f} on 2, {rounds1:.0f} on one",
      rounds1 == 0 and rounds2 >= 1)

import yt
yt.set_log_level(50)
ds = yt.load("box4/snap_0002.hdf5")
check(f"yt opens the box 4 processes wrote as periodic, with {int(ds.all_data()['PartType0', 'density'].size)} "
      f"gas densities", bool(all(ds.periodicity)) and int(ds.all_data()["PartType0", "density"].size) == 4096)
finish()
PY
