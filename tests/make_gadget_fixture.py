"""Writes a GADGET-2-style periodic snapshot (as GADGET-2/3 would: HighWord counts, Flag_*,
cosmology in the Header, MassTable masses for dark matter) holding Plummer clumps of dark
matter in a uniform background, for the FoF client test.

Usage: make_gadget_fixture.py OUT.hdf5
"""
import sys

import h5py
import numpy as np

rng = np.random.default_rng(3)
box = 10000.0  # kpc/h
centres = np.array([[2000, 2000, 2000], [7000, 5000, 3000], [9900, 9900, 100], [5000, 8000, 8000]])
sizes = [800, 500, 400, 300]
parts = []
for c, n in zip(centres, sizes):
    q = rng.uniform(size=n)
    r = np.minimum(100.0 / np.sqrt(q ** (-2 / 3) - 1), 300.0)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    parts.append(c + r[:, None] * d)
parts.append(rng.uniform(0, box, size=(20000, 3)))
pos = np.mod(np.concatenate(parts), box)
n = len(pos)
with h5py.File(sys.argv[1], "w") as f:
    h = f.create_group("Header")
    h.attrs["NumPart_ThisFile"] = np.array([0, n, 0, 0, 0, 0], dtype=np.uint32)
    h.attrs["NumPart_Total"] = np.array([0, n, 0, 0, 0, 0], dtype=np.uint32)
    h.attrs["NumPart_Total_HighWord"] = np.zeros(6, dtype=np.uint32)
    # The mean matter density of the cosmology below fills the box: 1e10 Msun/h per (kpc/h)^3.
    h.attrs["MassTable"] = np.array([0, 0.3 * 2.77536627e-8 * box**3 / n, 0, 0, 0, 0])
    h.attrs["Time"] = 0.5
    h.attrs["Redshift"] = 1.0
    h.attrs["BoxSize"] = box
    h.attrs["NumFilesPerSnapshot"] = np.int32(1)
    h.attrs["Omega0"] = 0.3
    h.attrs["OmegaLambda"] = 0.7
    h.attrs["HubbleParam"] = 0.7
    for flag in ("Flag_Sfr", "Flag_Cooling", "Flag_Feedback", "Flag_StellarAge", "Flag_Metals"):
        h.attrs[flag] = np.int32(0)
    g = f.create_group("PartType1")
    g["Coordinates"] = pos.astype(np.float32)
    g["Velocities"] = np.zeros((n, 3), dtype=np.float32)
    g["ParticleIDs"] = np.arange(1, n + 1, dtype=np.uint32)
