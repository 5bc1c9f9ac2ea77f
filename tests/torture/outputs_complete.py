"""Are a run's outputs complete? Every snapshot and checkpoint under its final name opens
and every dataset in it reads; every CSV ends with a whole line. Shared by kill9.py and
full_disk.sh.

Usage: outputs_complete.py RUN_DIR [--no-temporaries]   (exit status 1 and the problems)
"""
import glob
import os
import sys

import h5py


def problems(run, temporaries_allowed=True):
    bad = []
    files = sorted(glob.glob(os.path.join(run, "snap_*.hdf5"))) + glob.glob(os.path.join(run, "restart", "restart.hdf5*"))
    for f in files:
        if ".tmp." in f or f.endswith(".damaged"):
            continue
        try:
            with h5py.File(f, "r") as h:
                h.visititems(lambda name, obj: obj[()] if isinstance(obj, h5py.Dataset) else None)
        except Exception as e:
            bad.append(f"{f}: {e}")
    for f in glob.glob(os.path.join(run, "*.csv")):
        text = open(f).read()
        if text and not text.endswith("\n"):
            bad.append(f"{f}: a partial last line")
    if not temporaries_allowed:
        bad += [f"{f}: a temporary left behind" for f in glob.glob(os.path.join(run, "**", "*.tmp.*"), recursive=True)]
    return bad


if __name__ == "__main__":
    found = problems(sys.argv[1], "--no-temporaries" not in sys.argv[2:])
    if found:
        sys.exit("FAIL " + "; ".join(found))
    print(f"ok   {sys.argv[1]}: every snapshot, checkpoint and CSV under its final name is complete")
