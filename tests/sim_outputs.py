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


def checkpoint_by_id(folder):
    """A checkpoint's particles in ID order: positions, velocities, masses and time bins,
    and the gas's specific internal energy, density and h (sim/checkpoint.cpp writes the
    store's gas arrays as gas0, gas1, gas2 in that order)."""
    with h5py.File(f"{folder}/restart/restart.hdf5", "r") as f:
        p = f["Particles"]
        ids, gas = p["id"][()], p["type"][()] == 0
        order, gas_order = np.argsort(ids), np.argsort(ids[gas])
        out = {k: p[k][()][order] for k in ("pos", "vel", "mass", "time_bin")}
        for name, column in (("u", "gas0"), ("rho", "gas1"), ("h", "gas2")):
            out[name] = p[column][()][gas_order]
        return out


def worst_relative(a, b, skip=()):
    """The largest |a - b| of any field relative to that field's largest |a|."""
    if any(len(a[k]) != len(b[k]) for k in a):
        return np.inf
    return max(np.max(np.abs(a[k] - b[k])) / np.max(np.abs(a[k])) for k in a if k not in skip)
