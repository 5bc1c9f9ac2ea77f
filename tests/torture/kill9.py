"""Kill -9 at any instant (issue 17, docs/reliability.md#kill--9).

A run is killed KILLS times and resumed with --restart after each (from the start when no
checkpoint exists yet). The kills cycle through three kinds:
  step        a random instant of the run,
  snapshot    the moment a snapshot's temporary file appears (inside its write),
  checkpoint  the moment a checkpoint's temporary file appears.
A kill counts as inside a write when the temporary is still there after it. After every kill
each snapshot, checkpoint and CSV under its final name must open and be complete, and a
checkpoint must exist whenever one had been completed before. Once, the newest checkpoint
is also truncated by hand, and the run must go on from the previous one (restart.hdf5.bak);
where no kill left two checkpoints (its kills can all fall before a second one), one more
run is killed once it has written one.
At the end the last snapshot and the energy, merge and time-step CSVs must equal an
uninterrupted run's bit for bit.

Usage: kill9.py BIN_DIR WORK_DIR CASE KILLS SEED   (CASE: evrard or galaxy)
"""
import glob
import os
import random
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import outputs_complete  # noqa: E402

bin_dir, work, case, kills, seed = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5])
rng = random.Random(seed)
os.chdir(work)
env = dict(os.environ, OMP_NUM_THREADS="2")
sim = os.path.join(bin_dir, "protogal-sim")


def tool(*args):
    subprocess.run([os.path.join(bin_dir, args[0]), *args[1:]], check=True, env=env)


if case == "evrard":
    tool("protogal-ics", "evrard", "-q", "-o", "ics.hdf5", "-P", "Evrard:N=2000")
    with open("run.yml", "w") as f:
        f.write("InitialConditions: {file: ics.hdf5}\nUnits: {GravityConstantInternal: 1}\n"
                "Gravity: {theta: 0.5, softening_type0: 0.04}\nTimeIntegration: {time_end: 2.0, max_step: 0.02}\n"
                "Output: {delta_time: 0.1}\nRestart: {wall_interval_s: 0.3}\n")
    params = ["run.yml"]
elif case == "galaxy":
    # A comoving CDM proto-galaxy with gas, SD93 cooling and merging (pipelines/galaxy/sim.yml),
    # 500 + 500 particles from z = 30 to z = 4 with five outputs: about 5 s on 2 cores.
    tool("protogal-ics", "cdm-sphere", "-q", "-o", "ics.hdf5", "-P", "CDM:N_gas=500", "-P", "CDM:N_dm=500",
         "-P", "CDM:grid=32")
    with open("outputs.txt", "w") as f:
        f.write("20\n10\n6\n4\n")
    here = os.path.dirname(os.path.abspath(__file__))
    params = [os.path.join(here, "..", "..", "pipelines", "galaxy", "sim.yml"), "-P", "InitialConditions:file=ics.hdf5",
              "-P", "Output:output_list=outputs.txt", "-P", "TimeIntegration:time_end=0.2",
              "-P", "Merging:enabled=true", "-P", "Restart:wall_interval_s=0.3"]
else:
    sys.exit(f"kill9.py: unknown case '{case}' (expected evrard or galaxy)")


def run_args(directory):
    return [sim, "-q", *params, "-P", f"Output:directory={directory}"]


t0 = time.time()
if subprocess.run(run_args("ref"), env=env).returncode != 0:
    sys.exit("FAIL the uninterrupted run")
run_seconds = time.time() - t0
checkpoint = os.path.join("killed", "restart", "restart.hdf5")


def temporaries(kind, pid):
    """The temporaries the run `pid` is writing (an earlier kill's are left until a run clears them)."""
    where = os.path.join("killed", "restart") if kind == "checkpoint" else "killed"
    pattern = f"restart.hdf5.tmp.{pid}" if kind == "checkpoint" else f"snap_*.hdf5.tmp.{pid}"
    return glob.glob(os.path.join(where, pattern))


def start():
    restart = ["--restart"] if os.path.exists(checkpoint) else []
    return subprocess.Popen(run_args("killed") + restart, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def check_after_kill(label):
    """Every file complete, the last completed checkpoint kept; once, the newest damaged."""
    global had_checkpoint, truncated_once, damaged_by_hand, fell_back
    bad = outputs_complete.problems("killed")
    if damaged_by_hand:
        # Until a run resumes and sets it aside as .damaged, the checkpoint is the one damaged here.
        if os.path.exists(checkpoint + ".damaged"):
            damaged_by_hand, fell_back = False, True
        else:
            bad = [b for b in bad if not b.startswith(checkpoint + ":")]
    if had_checkpoint and not os.path.exists(checkpoint):
        bad.append("the completed checkpoint is gone")
    if bad:
        sys.exit(f"FAIL after {label}: " + "; ".join(bad))
    had_checkpoint = os.path.exists(checkpoint)
    if not truncated_once and os.path.exists(checkpoint + ".bak"):
        # A newest checkpoint damaged after it was written: the previous one must carry on.
        with open(checkpoint, "r+b") as f:
            f.truncate(os.path.getsize(checkpoint) // 2)
        truncated_once = damaged_by_hand = True


def start_over():
    """A fresh run; a damage not yet set aside by a resumption is to be made again."""
    global had_checkpoint, truncated_once, damaged_by_hand, fell_back
    if damaged_by_hand:
        if os.path.exists(checkpoint + ".damaged"):
            fell_back = True
        else:
            truncated_once = False
        damaged_by_hand = False
    subprocess.run(["rm", "-rf", "killed"], check=True)
    had_checkpoint = False


kinds = ["step", "snapshot", "checkpoint"]
landed = {k: 0 for k in kinds}
tried = {k: 0 for k in kinds}
had_checkpoint = False
truncated_once = False
damaged_by_hand = False
fell_back = False
survived = 0
attempt = 0
while survived < kills:
    attempt += 1
    if attempt > 3 * kills:
        sys.exit(f"FAIL the runs kept finishing before the kill ({survived} kills in {attempt - 1} starts)")
    k = survived
    kind = kinds[k % 3]
    fresh = not os.path.exists(checkpoint)
    started = time.time()
    proc = start()
    if kind == "step":
        deadline = time.time() + rng.uniform(0.0, run_seconds)
        while time.time() < deadline and proc.poll() is None:
            time.sleep(0.001)
    else:
        while proc.poll() is None and not temporaries(kind, proc.pid):
            time.sleep(0.0002)
    finished = proc.poll() is not None
    if not finished:
        proc.send_signal(signal.SIGKILL)
    rc = proc.wait()
    err = proc.stderr.read().decode()
    if finished:
        if rc != 0:
            sys.exit(f"FAIL kill {k + 1}: the run stopped with status {rc}: {err}")
        # The run ended before the kill: begin a fresh one so every kill counts. The uninterrupted
        # run may have been timed while other jobs slowed it; a whole run that took less time is
        # the better measure of when to kill.
        if fresh:
            run_seconds = min(run_seconds, time.time() - started)
        print(f"     before kill {k + 1} ({kind}) the run had finished: starting it over")
        start_over()
        continue
    tried[kind] += 1
    if kind == "step" or temporaries(kind, proc.pid):
        landed[kind] += 1
    check_after_kill(f"kill {k + 1} ({kind})")
    survived += 1

starts = 0
while not truncated_once:
    starts += 1
    if starts > 3:
        sys.exit("FAIL no run wrote a second checkpoint, so the fall-back to the previous one went untried")
    proc = start()
    while proc.poll() is None and not os.path.exists(checkpoint + ".bak"):
        time.sleep(0.001)
    if proc.poll() is None:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        check_after_kill(f"kill {survived + 1} (after a second checkpoint)")
        survived += 1
        continue
    if proc.wait() != 0:
        sys.exit(f"FAIL the run stopped with status {proc.returncode}: {proc.stderr.read().decode()}")
    start_over()  # it finished first

proc = start()
_, err = proc.communicate()
if proc.returncode != 0:
    sys.exit(f"FAIL the last resumption (status {proc.returncode}): {err.decode()}")
left = outputs_complete.problems("killed", temporaries_allowed=False)
if not (fell_back or os.path.exists(checkpoint + ".damaged")):
    left.append("the damaged checkpoint was never set aside for the previous one")
if left:
    sys.exit("FAIL after the last resumption: " + "; ".join(left))

last = sorted(glob.glob("ref/snap_*.hdf5"))[-1]
mismatch = []
with h5py.File(last, "r") as a, h5py.File(last.replace("ref/", "killed/"), "r") as b:
    for group in (g for g in a if g.startswith("PartType")):
        for name in a[group]:
            if not np.array_equal(a[group][name][()], b[group][name][()]):
                mismatch.append(f"{group}/{name}")


def physics_columns(path):
    """The CSV's cells without its wall-clock columns (which differ between any two runs)."""
    rows = [line.split(",") for line in open(path).read().splitlines() if not line.startswith("#")]
    keep = [i for i, name in enumerate(rows[0]) if not name.startswith(("wall", "cpu"))] if rows else []
    return [[row[i] for i in keep] for row in rows]


for csv in ("energy.csv", "merges.csv", "timesteps.csv"):
    if os.path.exists(f"ref/{csv}") and physics_columns(f"ref/{csv}") != physics_columns(f"killed/{csv}"):
        mismatch.append(csv)
if mismatch:
    sys.exit(f"FAIL the end differs from the uninterrupted run in {', '.join(mismatch)}")
inside = ", ".join(f"{landed[k]} of {tried[k]} {k}" for k in kinds[1:])
print(f"ok   {case}: {survived} kills survived ({tried['step']} during a step; inside a write: {inside}); "
      f"every file complete after each, the damaged newest checkpoint replaced by the previous one, "
      f"the end bit-identical to an uninterrupted run")
