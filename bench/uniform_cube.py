#!/usr/bin/env python3
"""Places the particles of an initial-conditions file uniformly at random in the cube [-1, 1]^3,
at rest, in place (masses, units and the rest of the file kept): a self-similar mass
distribution, so that on R processes of N / R particles each domain has the same shape and
surface at any R, and what grows with R in a run of it is what the other processes cost.
Used by bench/processes_model.sh on protogal-ics king files. Usage: uniform_cube.py ICS.hdf5 [SEED]
"""
import sys

import h5py
import numpy as np


def main():
    path = sys.argv[1]
    rng = np.random.default_rng(int(sys.argv[2]) if len(sys.argv) > 2 else 1)
    with h5py.File(path, "r+") as f:
        for name in sorted(k for k in f if k.startswith("PartType")):
            pos = f[name]["Coordinates"]
            pos[...] = rng.uniform(-1.0, 1.0, size=pos.shape)
            f[name]["Velocities"][...] = 0.0


if __name__ == "__main__":
    main()
