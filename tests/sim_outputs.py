"""What the tests read of protogal-sim's outputs: a CSV table by column (the '#' lines
skipped) and a particle type's fields of a snapshot in ID order (so that runs on different
numbers of processes, which store particles in different orders, compare)."""
import h5py
import numpy as np


def table(folder, name):
    rows = [line for line in open(f"{folder}/{name}") if not line.startswith("#")]
    cols = rows[0].strip().split(",")
    return {c: np.array([float(r.split(",")[k]) for r in rows[1:]]) for k, c in enumerate(cols)}


GAS_FIELDS = ("Coordinates", "Velocities", "Density", "SmoothingLength", "InternalEnergy")


def by_id(path, kind="PartType0", fields=GAS_FIELDS):
    with h5py.File(path, "r") as f:
        g = f[kind]
        order = np.argsort(g["ParticleIDs"][()])
        return {k: g[k][()][order] for k in fields}


def worst_relative(a, b, skip=()):
    """The largest |a - b| of any field relative to that field's largest |a|."""
    if any(len(a[k]) != len(b[k]) for k in a):
        return np.inf
    return max(np.max(np.abs(a[k] - b[k])) / np.max(np.abs(a[k])) for k in a if k not in skip)
