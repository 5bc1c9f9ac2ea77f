#!/usr/bin/env bash
# The comoving CDM sphere on several processes (issue 15, item 8):
#  - a comoving CDM sphere (4000 gas + 4000 dark matter, z = 30 to 4) with cooling and
#    merging, on 1, 2 and 4 processes and restarted 4 -> 2: the galaxy (the largest FoF group
#    of gas, as pipelines/galaxy finds it) within 1% of one process's mass, or within the
#    spread that the tree's own error gives one process where that is larger. The cooling
#    collapse amplifies the tree's error, so the galaxy's mass is chaotic at the level of 1%
#    on one process too: theta 0.65 and 0.75 move it by +0.3% and +0.6% from theta 0.7 at
#    this N, by -2.2% and -0.7% at 8000 + 8000, and at 1000 + 1000 it has two outcomes, about
#    0 and -11%, as a clump joins the group or not (docs/scaling.md, "How sure the galaxy
#    test is"). One process's mass is therefore the mean of its runs at theta 0.65, 0.7 and
#    0.75, and the spread the largest distance of one of them from that mean. The merges
#    within 10% in number and E_tot + E_rad + E_LI kept as well as one process keeps it (its
#    drift within 10% of one process's at theta 0.7);
#  - a sphere of 1000 + 1000 without gravity, resumed on 1, 2 and 4 processes from one
#    process's checkpoint after 355 steps (collapsed, its gas merging) for 65 steps: SPH,
#    cooling, merging and the time-step limiter give one process's state to rounding, and
#    the same merges.
# (Periodic boxes on several processes: mpi_cosmo.sh.)
# Usage: mpi_galaxy.sh BIN_DIR
source "$(dirname "$0")/script_setup.sh" "$1"
cd "$work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
mpi() { mpirun --oversubscribe -np "$@"; }
"$bin/protogal-ics" cdm-sphere -q -o cdm.hdf5 -P CDM:N_gas=1000 -P CDM:N_dm=1000 -P CDM:grid=32
"$bin/protogal-ics" cdm-sphere -q -o galaxy.hdf5 -P CDM:N_gas=4000 -P CDM:N_dm=4000 -P CDM:grid=32
printf '20\n10\n' > outputs.txt
cdm=(-q "$here/../pipelines/galaxy/sim.yml" -P InitialConditions:file=cdm.hdf5 -P TimeIntegration:time_end=0.2
     -P Merging:enabled=true -P Output:output_list=outputs.txt)
galaxy=("${cdm[@]}" -P InitialConditions:file=galaxy.hdf5)
for np in 1 2 4; do mpi $np "$bin/protogal-sim" "${galaxy[@]}" -P Output:directory=cdm$np; done
for theta in 0.65 0.75; do "$bin/protogal-sim" "${galaxy[@]}" -P Gravity:theta=$theta -P Output:directory=cdm1_$theta; done
mpi_stopped 4 1000 cdm42 "${galaxy[@]}"
mpi 2 "$bin/protogal-sim" "${galaxy[@]}" -P Output:directory=cdm42 --restart
mpi_stopped 1 355 nograv_cdm "${cdm[@]}"
for np in 1 2 4; do
  cp -r nograv_cdm nograv_cdm$np
  mpi_stopped $np 420 nograv_cdm$np "${cdm[@]}" -P Gravity:enabled=false --restart
done
for d in cdm1 cdm1_0.65 cdm1_0.75 cdm2 cdm4 cdm42; do
  "$bin/protogal-fof" -q $d/snap_0003.hdf5 -o $d/fof -P FoF:primary_types=0 -P FoF:overdensity=1000 -P FoF:b=0.1 \
    -P FoF:min_length=16
done
"$py" - "$here" <<'PY'
import sys
import numpy as np
sys.path.insert(0, sys.argv[1])
from checks import check, finish
from sim_outputs import checkpoint_by_id, table, worst_relative

def galaxy(d):
    return table(f"{d}/fof", "largest.csv")["mass"][-1]

def conservation_drift(d):
    e = table(d, "energy.csv")
    c = e["E_tot"] + e["E_rad"] + e["E_LI"]
    return np.max(np.abs(c - c[0])) / np.max(np.abs(e["E_pot"]))

one_process = np.array([galaxy(d) for d in ("cdm1", "cdm1_0.65", "cdm1_0.75")])
m1, n1, drift1 = one_process.mean(), len(table("cdm1", "merges.csv")["time"]), conservation_drift("cdm1")
tree_spread = np.max(np.abs(one_process / m1 - 1))
allowed = max(0.01, tree_spread)
print(f"     (CDM sphere on one process: galaxy {m1:.4g} x 1e10 Msun/h, the mean of theta 0.7, 0.65 and 0.75, which "
      f"lie within {tree_spread:.2%} of it; {n1} merges, E_tot + E_rad + E_LI drifts by {drift1:.2e} of max |E_pot|)")
for d in ("cdm2", "cdm4", "cdm42"):
    m, n, drift = galaxy(d), len(table(d, "merges.csv")["time"]), conservation_drift(d)
    check(f"{d}: the galaxy's mass at z = 4 within {allowed:.2%} of one process ({m / m1 - 1:+.2%}), merges within "
          f"10% ({n}), E_tot + E_rad + E_LI drifting within 10% of one process's drift ({drift / drift1 - 1:+.1%})",
          abs(m / m1 - 1) <= allowed and abs(n / n1 - 1) <= 0.1 and abs(drift / drift1 - 1) <= 0.1)

def merges_after(d, t):
    m = table(d, "merges.csv")
    return sorted((s, a) for s, a, when in zip(m["survivor_id"], m["absorbed_id"], m["time"]) if when > t)

resumed_at = table("nograv_cdm", "timesteps.csv")["time"][-1]
merges1 = merges_after("nograv_cdm1", resumed_at)
for np_ in (2, 4):
    d = f"nograv_cdm{np_}"
    a, b = checkpoint_by_id("nograv_cdm1"), checkpoint_by_id(d)
    worst = worst_relative({k: v for k, v in a.items() if k != "time_bin"}, {k: v for k, v in b.items() if k != "time_bin"})
    same_bins = len(a["time_bin"]) == len(b["time_bin"]) and bool(np.all(a["time_bin"] == b["time_bin"]))
    merges = merges_after(d, resumed_at)
    check(f"{d}: the collapsed sphere without gravity, 65 steps resumed from one process's checkpoint: the state "
          f"within 1e-12 of one process ({worst:.1e}), the same time bins and the same {len(merges)} merges",
          worst <= 1e-12 and same_bins and len(merges1) > 0 and merges == merges1)

finish()
PY
