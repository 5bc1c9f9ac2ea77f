#!/usr/bin/env bash
# protogal-sim on several processes (issue 15): a King model (N = 2000, theta = 0.5,
# individual steps) alone and on 1, 2 and 4 processes, and restarts across process counts.
#  - one process under mpirun: the bits of the run without it;
#  - the initial snapshot lists the particles in one order on 1, 2 and 4 processes: the
#    order along the domains' curve that each process's store is sorted into at the start;
#  - 2 and 4 processes: every row of energy.csv within 1e-4 of |E_tot| of one process, also
#    with the domains cut afresh by measured work at every synchronisation point;
#  - a run stopped and resumed on as many processes: the bits of the uninterrupted run, also
#    when its wall-clock limit (Restart:wall_limit_s) stopped it;
#  - the particles that change process sent in rounds of 50 (Processes:records_per_round):
#    the bits of the run that sends them at once;
#  - 4 -> 2, 2 -> 4 and 4 -> 1 processes across a checkpoint: energies within 1e-4 of one
#    process; the checkpoint of 4 holds each one's rows in rank order (written in pieces);
#  - a checkpoint of 4 damaged in one process's rows only: all 4 resume from the previous one,
#    and end with the bits of the uninterrupted run; one whose domain cut is broken is refused;
#  - checkpoints a file per process (Restart:file_per_process): restart.hdf5 names 4 pieces
#    holding each process's rows; resumed on 4, the bits of the uninterrupted run, on 2 those
#    of resuming on 2 from the one file; one piece missing, all 4 resume from the previous set;
#  - 4 processes: gravity imports some of the others' particles, never more than all of them
#    per force computation, and the time in the calls between processes is within the run's;
#  - 2 and 4 processes: the particles that drift into another domain go to its owner, and all
#    processes together do one process's gravity interactions to 5% (without that, 23% and
#    45% more);
#  - yt opens the snapshots rank 0 wrote.
# Usage: mpi_sim.sh BIN_DIR
source "$(dirname "$0")/script_setup.sh" "$1"
cd "$work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
mpi() { mpirun --oversubscribe -np "$@"; }
"$bin/protogal-ics" king -q -o ics.hdf5 -P King:N=2000
sim=(-q "$here/../pipelines/king/sim.yml" -P InitialConditions:file=ics.hdf5 -P TimeIntegration:time_end=0.5
     -P Gravity:theta=0.5 -P Output:delta_time=0.25)
"$bin/protogal-sim" "${sim[@]}" -P Output:directory=alone
for np in 1 2 4; do mpi $np "$bin/protogal-sim" "${sim[@]}" -P Output:directory=np$np; done
mpi 4 "$bin/protogal-sim" "${sim[@]}" -P Output:directory=recut4 -P Processes:imbalance=0
mpi 4 "$bin/protogal-sim" "${sim[@]}" -P Output:directory=rounds4 -P Processes:records_per_round=50
mpi_stopped 4 25 resume44 "${sim[@]}" && mpi 4 "$bin/protogal-sim" "${sim[@]}" -P Output:directory=resume44 --restart
mpi_stopped 4 25 resume42 "${sim[@]}" && mpi 2 "$bin/protogal-sim" "${sim[@]}" -P Output:directory=resume42 --restart
mpi_stopped 2 25 resume24 "${sim[@]}" && mpi 4 "$bin/protogal-sim" "${sim[@]}" -P Output:directory=resume24 --restart
mpi_stopped 4 25 resume41 "${sim[@]}" && "$bin/protogal-sim" "${sim[@]}" -P Output:directory=resume41 --restart
# Two checkpoints (steps 15 and 25), the later one given a gas particle in rank 2's rows.
mpi_stopped 4 15 damaged44 "${sim[@]}" && mpi_stopped 4 25 damaged44 "${sim[@]}" --restart
"$py" - damaged44/restart/restart.hdf5 <<'PY'
import sys
import h5py, numpy as np
with h5py.File(sys.argv[1], "r+") as f:
    rows = f["Particles"].attrs["rows_of_process"]
    ok = len(rows) == 4 and rows.sum() == 2000 and rows.min() > 0 and f["Particles/origin"].shape == (2000,)
    print(("ok  " if ok else "FAIL") + f" the checkpoint of 4 processes holds their rows in turn: {list(rows)}")
    if not ok:
        sys.exit(1)
    t = f["Particles/type"]
    t[int(rows[:2].sum())] = 0
PY
mpi 4 "$bin/protogal-sim" "${sim[@]}" -P Output:directory=damaged44 --restart 2> damaged44.log
# Checkpoints a file per process: resumed on 4 and on 2; then, of two sets, the later one
# without rank 2's piece.
pieces=(-P Restart:file_per_process=true)
mpi_stopped 4 25 pieces44 "${sim[@]}" "${pieces[@]}" && cp -r pieces44 pieces42
mpi 4 "$bin/protogal-sim" "${sim[@]}" -P Output:directory=pieces44 --restart
mpi 2 "$bin/protogal-sim" "${sim[@]}" -P Output:directory=pieces42 --restart
mpi_stopped 4 15 lost44 "${sim[@]}" "${pieces[@]}" && mpi_stopped 4 25 lost44 "${sim[@]}" "${pieces[@]}" --restart
rm lost44/restart/pieces.2/piece.2.hdf5
mpi 4 "$bin/protogal-sim" "${sim[@]}" -P Output:directory=lost44 --restart 2> lost44.log
# A batch job's time limit: a longer run (about 3 s on 2 processes here) stopped by
# Restart:wall_limit_s, the processes deciding together, and resumed on 2.
long=(-q "$here/../pipelines/king/sim.yml" -P InitialConditions:file=ics.hdf5 -P TimeIntegration:time_end=20
      -P Gravity:theta=0.5 -P Output:delta_time=5)
mpi 2 "$bin/protogal-sim" "${long[@]}" -P Output:directory=long2
rc=0
mpi 2 "$bin/protogal-sim" "${long[@]:1}" -P Output:directory=wall2 -P Restart:wall_limit_s=0.5 > wall2.log 2>&1 ||
  rc=$?  # without -q, for the line that says why it stopped
if [ "$rc" -eq 3 ] && grep -q "Restart:wall_limit_s = 0.5 s" wall2.log && [ ! -f wall2/snap_0004.hdf5 ]; then
  echo "ok   2 processes stopped by Restart:wall_limit_s with a checkpoint (status 3): $(grep -m1 stopped wall2.log)"
else
  echo "FAIL Restart:wall_limit_s on 2 processes: status $rc, $(cat wall2.log)"; exit 1
fi
mpi 2 "$bin/protogal-sim" "${long[@]}" -P Output:directory=wall2 --restart
# A checkpoint whose domain cut has lost a key: refused, naming the file and the attributes.
mpi_stopped 4 25 badcut44 "${sim[@]}"
"$py" -c 'import h5py, sys; a = h5py.File(sys.argv[1], "r+")["Particles"].attrs; a["domain_starts"] = a["domain_starts"][:-1]' \
  badcut44/restart/restart.hdf5
rc=0
mpi 4 "$bin/protogal-sim" "${sim[@]}" -P Output:directory=badcut44 --restart 2> badcut44.log || rc=$?
if [ "$rc" -ne 0 ] && grep -q "restart.hdf5'.*domain_starts.*5 keys" badcut44.log; then
  echo "ok   a checkpoint with a broken domain cut is refused (status $rc): $(grep -m1 domain_starts badcut44.log)"
else
  echo "FAIL a checkpoint with a broken domain cut: status $rc, $(cat badcut44.log)"; exit 1
fi
"$py" - "$here" <<'PY'
import os, sys
import h5py, numpy as np
sys.path.insert(0, sys.argv[1])
from checks import check, finish
from sim_outputs import table

def energies(d):
    e = table(d, "energy.csv")
    return e["time"], e["E_tot"], e["E_kin"]

def same_bits(a, b):
    for n in sorted(os.listdir(a)):
        if not n.endswith(".hdf5"):
            continue
        fa, fb = h5py.File(f"{a}/{n}", "r"), h5py.File(f"{b}/{n}", "r")
        for k in ("Coordinates", "Velocities", "Acceleration", "Potential"):
            if not np.array_equal(fa[f"PartType1/{k}"][()], fb[f"PartType1/{k}"][()]):
                return False
    return True

t1, e1, k1 = energies("alone")
scale = abs(e1[0])
check("one process under mpirun: the bits of the run without it", same_bits("alone", "np1"))

def ids(path):
    with h5py.File(path, "r") as f:
        return f["PartType1/ParticleIDs"][()]

# The store is ordered along the domains' curve at the start, and the whole store's places
# (which the snapshots through rank 0 follow) are that order on any number of processes.
curve = ids("alone/snap_0000.hdf5")
check("the initial snapshot's particles in one order on 1, 2 and 4 processes, the curve's, not the file's",
      all(np.array_equal(ids(f"{d}/snap_0000.hdf5"), curve) for d in ("np2", "np4"))
      and not np.array_equal(curve, ids("ics.hdf5")) and np.array_equal(np.sort(curve), np.sort(ids("ics.hdf5"))))
print(f"     (one process alone: E_tot changes by {abs(e1[-1] - e1[0]) / scale:.1e} of |E_tot| from t = 0 to 0.5)")
for d in ("np2", "np4", "recut4", "resume42", "resume24", "resume41"):
    t, e, k = energies(d)
    ok = len(t) == len(t1) and np.allclose(t, t1)
    de = np.max(np.abs(e - e1)) / scale if ok else np.inf
    dk = np.max(np.abs(k - k1)) / scale if ok else np.inf
    check(f"{d}: every row of energy.csv within 1e-4 of one process (E_tot {de:.1e}, E_kin {dk:.1e} of |E_tot|)",
          ok and de <= 1e-4 and dk <= 1e-4)
check("4 processes stopped and resumed on 4: the bits of the uninterrupted run", same_bits("np4", "resume44"))
check("2 processes stopped by their wall-clock limit and resumed: the bits of the uninterrupted run",
      same_bits("long2", "wall2"))
# The first cut moves about 375 of each process's 500 particles: 8 rounds of 50.
check("4 processes sending the particles that change process in rounds of 50: the bits of sending them at once",
      same_bits("np4", "rounds4"))
check("a checkpoint damaged in rank 2's rows: kept aside, and every process resumed from the one before "
      "with the bits of the uninterrupted run",
      os.path.exists("damaged44/restart/restart.hdf5.damaged") and "previous checkpoint" in open("damaged44.log").read()
      and same_bits("np4", "damaged44"))

def pieces_hold_the_rows(d):
    with h5py.File(f"{d}/restart/restart.hdf5", "r") as f:
        g = f["Particles"]
        name, rows = g.attrs["pieces"], g.attrs["rows_of_process"]
        if isinstance(name, bytes):
            name = name.decode()
        if len(g.keys()) != 0 or len(rows) != 4 or rows.sum() != 2000:
            return False
    for k in range(4):
        with h5py.File(f"{d}/restart/{name}/piece.{k}.hdf5", "r") as p:
            if p["Particles"].attrs["piece"] != k or p["Particles/id"].shape != (rows[k],):
                return False
    return True

check("checkpoints a file per process: restart.hdf5 holds no particles and names 4 pieces, each with its "
      "process's rows", pieces_hold_the_rows("pieces44"))
check("a checkpoint of 4 a file per process resumed on 4: the bits of the uninterrupted run", same_bits("np4", "pieces44"))
check("the same resumed on 2: the bits of resuming on 2 from the checkpoint in one file", same_bits("resume42", "pieces42"))
check("a set of pieces without rank 2's: every process resumed from the set before, with the bits of the "
      "uninterrupted run", "previous checkpoint" in open("lost44.log").read() and same_bits("np4", "lost44"))

def timing(d, name):
    return table(d, "timing.csv")[name][0]

top_steps = len(t1) - 1
# At the start and at every synchronisation point but the last, where the run ends.
check(f"Processes:imbalance=0 cuts the domains at every synchronisation point ({timing('recut4', 'rebalances'):.0f} "
      f"times: the start and {top_steps - 1} of {top_steps} top steps)", timing("recut4", "rebalances") == top_steps)
imported, computations = timing("np4", "imported_particles"), timing("np4", "steps") + 1
# imported_particles sums the 4 processes: each imports at most the 3 x 500 of the others.
check(f"4 processes: gravity imported {imported / computations / 4:.0f} particles per process and force computation, "
      f"some and at most the 3 x 500 of the other processes; none alone",
      0 < imported <= 4 * 1500 * computations and timing("alone", "imported_particles") == 0)
check(f"4 processes: {timing('np4', 'communication_s'):.2f} s in the calls between processes, within the run's "
      f"{timing('np4', 'wall_s'):.2f} s; none alone",
      0 < timing("np4", "communication_s") < timing("np4", "wall_s") and timing("alone", "communication_s") == 0)
def interactions(d):
    with open(f"{d}/timing.csv") as f:
        return next(float(l.split(":")[1]) for l in f if l.startswith("# interactions"))

for d in ("np2", "np4"):
    extra = interactions(d) / interactions("alone") - 1
    check(f"{d}: {timing(d, 'crossers_sent'):.0f} particles sent to the domain they drifted into; the interactions "
          f"of all processes within 5% of one process's ({extra:+.1%})",
          timing(d, "crossers_sent") > 0 and abs(extra) <= 0.05)
import yt
yt.set_log_level(50)
ds = yt.load("np4/snap_0002.hdf5")
ad = ds.all_data()
check("yt opens the snapshot 4 processes wrote: all 2000 particles", int(ad["all", "particle_mass"].size) == 2000)
finish()
PY
