"""Client test: yt (Debian's python3-yt) opens a protogal snapshot and sees what was written.

Usage: client_yt.py SNAPSHOT. Compares yt's particle counts, masses, positions and
velocities (matched by ParticleIDs) with the file read through h5py, and checks that a
spatial selection works with the bounding box documented for isolated runs.
"""
import os
import sys

import h5py
import numpy as np
import yt
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import check, finish  # noqa: E402

yt.set_log_level(40)
path = sys.argv[1]
with h5py.File(path, "r") as f:
    n_file = f["Header"].attrs["NumPart_ThisFile"]
    ids = f["PartType1/ParticleIDs"][:]
    order = np.argsort(ids)
    pos = f["PartType1/Coordinates"][:][order]
    vel = f["PartType1/Velocities"][:][order]
    mass = f["PartType1/Masses"][:][order]

# Isolated runs have no periodic box: give yt a bounding box that holds every particle.
half = float(np.ceil(np.abs(pos).max() * 1.01))
ds = yt.load(path, bounding_box=[[-half, half]] * 3)
ad = ds.all_data()
yt_ids = ad["PartType1", "ParticleIDs"].d.astype(np.uint64)
o = np.argsort(yt_ids)


check("particle count", len(yt_ids) == n_file[1] == len(ids))
check("IDs", np.array_equal(yt_ids[o], ids[order]))
check("positions", np.allclose(ad["PartType1", "particle_position"].d[o], pos, rtol=0, atol=1e-12))
check("velocities", np.allclose(ad["PartType1", "particle_velocity"].d[o], vel, rtol=1e-12, atol=1e-12))
check("masses", np.allclose(ad["PartType1", "particle_mass"].d[o], mass, rtol=1e-12))
r = np.linalg.norm(pos, axis=1)
sp = ds.sphere([0.0, 0.0, 0.0], (0.5, "code_length"))
check("sphere selection", len(sp["PartType1", "particle_mass"]) == int((r < 0.5).sum()))
with h5py.File(path, "r") as f:
    extra = [k for k in ("Potential", "Acceleration") if k in f["PartType1"]]
    for k in extra:  # a crash snapshot's extra fields, as yt reads them
        check(f"{k} through yt", np.allclose(ad["PartType1", k].d[o], f["PartType1"][k][:][order], rtol=1e-12, atol=0))
finish()
