"""Writes a GADGET-2-style periodic snapshot (as GADGET-2/3 would: HighWord counts, Flag_*,
cosmology in the Header, MassTable masses for dark matter) holding Plummer clumps of dark
matter in a uniform background, one of them across a corner of the box; for the FoF tests.

Usage: make_gadget_fixture.py OUT [--pieces K] [--gas] [--isolated] [--scale S]
  --pieces K   a multi-file set OUT.0.hdf5 ... OUT.(K-1).hdf5 of uneven pieces
  --gas        gas too (Masses of their own, InternalEnergy, random velocities), in the
               clumps and in the background
  --isolated   no box and no cosmology: the clumps alone, centred on the origin
  --scale S    S times as many particles (bench/fof_processes.sh)
"""
import argparse

import h5py
import numpy as np

ap = argparse.ArgumentParser()
ap.add_argument("out")
ap.add_argument("--pieces", type=int, default=1)
ap.add_argument("--gas", action="store_true")
ap.add_argument("--isolated", action="store_true")
ap.add_argument("--scale", type=float, default=1.0)
args = ap.parse_args()

rng = np.random.default_rng(3)
box = 10000.0  # kpc/h
centres = np.array([[2000, 2000, 2000], [7000, 5000, 3000], [9900, 9900, 100], [5000, 8000, 8000]])
sizes = [800, 500, 400, 300]


def clumps(scale):
    parts = []
    for c, n in zip(centres, sizes):
        n = int(n * scale * args.scale)
        q = rng.uniform(size=n)
        r = np.minimum(100.0 / np.sqrt(q ** (-2 / 3) - 1), 300.0)
        d = rng.normal(size=(n, 3))
        d /= np.linalg.norm(d, axis=1)[:, None]
        parts.append(c + r[:, None] * d)
    return parts


def positions(scale, background):
    parts = clumps(scale)
    if not args.isolated:
        parts.append(rng.uniform(0, box, size=(int(background * args.scale), 3)))
        return np.mod(np.concatenate(parts), box)
    return np.concatenate(parts) - 0.5 * box


dm = positions(1.0, 20000)
gas = positions(0.25, 5000) if args.gas else np.zeros((0, 3))
n_dm, n_gas = len(dm), len(gas)
dm_mass = 0.3 * 2.77536627e-8 * box**3 / (20000 * args.scale) if args.isolated else 0.3 * 2.77536627e-8 * box**3 / n_dm
gas_mass = 0.1 * dm_mass * (1 + 0.5 * rng.uniform(size=n_gas))
vel_dm = rng.normal(scale=50.0, size=(n_dm, 3))
vel_gas = rng.normal(scale=50.0, size=(n_gas, 3))
ids_gas = np.arange(1, n_gas + 1, dtype=np.uint32)
ids_dm = np.arange(n_gas + 1, n_gas + n_dm + 1, dtype=np.uint32)
u_gas = rng.uniform(100, 200, size=n_gas)


def cuts(n, k):
    """Uneven cut points of n rows into k pieces."""
    w = np.arange(1, k + 1, dtype=float)
    return np.concatenate([[0], np.round(np.cumsum(w) / w.sum() * n).astype(int)])


cg, cd = cuts(n_gas, args.pieces), cuts(n_dm, args.pieces)
for k in range(args.pieces):
    name = args.out if args.pieces == 1 else f"{args.out}.{k}.hdf5"
    g0, g1, d0, d1 = cg[k], cg[k + 1], cd[k], cd[k + 1]
    with h5py.File(name, "w") as f:
        h = f.create_group("Header")
        h.attrs["NumPart_ThisFile"] = np.array([g1 - g0, d1 - d0, 0, 0, 0, 0], dtype=np.uint32)
        h.attrs["NumPart_Total"] = np.array([n_gas, n_dm, 0, 0, 0, 0], dtype=np.uint32)
        h.attrs["NumPart_Total_HighWord"] = np.zeros(6, dtype=np.uint32)
        # The mean matter density of the cosmology below fills the box: 1e10 Msun/h per (kpc/h)^3.
        h.attrs["MassTable"] = np.array([0, dm_mass, 0, 0, 0, 0])
        h.attrs["Time"] = 0.5
        h.attrs["Redshift"] = 1.0
        h.attrs["BoxSize"] = 0.0 if args.isolated else box
        h.attrs["NumFilesPerSnapshot"] = np.int32(args.pieces)
        if not args.isolated:
            h.attrs["Omega0"] = 0.3
            h.attrs["OmegaLambda"] = 0.7
            h.attrs["HubbleParam"] = 0.7
        for flag in ("Flag_Sfr", "Flag_Cooling", "Flag_Feedback", "Flag_StellarAge", "Flag_Metals"):
            h.attrs[flag] = np.int32(0)
        if n_gas:
            g = f.create_group("PartType0")
            g["Coordinates"] = gas[g0:g1].astype(np.float32)
            g["Velocities"] = vel_gas[g0:g1].astype(np.float32)
            g["ParticleIDs"] = ids_gas[g0:g1]
            g["Masses"] = gas_mass[g0:g1].astype(np.float32)
            g["InternalEnergy"] = u_gas[g0:g1].astype(np.float32)
        g = f.create_group("PartType1")
        g["Coordinates"] = dm[d0:d1].astype(np.float32)
        g["Velocities"] = vel_dm[d0:d1].astype(np.float32) if (args.gas or args.isolated) else \
            np.zeros((d1 - d0, 3), dtype=np.float32)
        g["ParticleIDs"] = ids_dm[d0:d1]
