"""Client test: yt (Debian's python3-yt 4.1.4) opens a protogal-fof catalogue as a GADGET FoF dataset.

Usage: client_yt_fof.py FOF_TAB. Compares yt's group count, masses and positions with the
file read through h5py.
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
    n = int(f["Header"].attrs["Ngroups_Total"])
    mass = f["Group/GroupMass"][:]
    pos = f["Group/GroupPos"][:]
    length = f["Group/GroupLen"][:]


ds = yt.load(path)
check("yt takes it for a GADGET FoF catalogue", type(ds).__name__ == "GadgetFOFDataset")
ad = ds.all_data()
m = ad["Group", "particle_mass"].to("code_mass").d
check("group count", n > 0 and len(m) == n)
order = np.argsort(-m, kind="stable")
check("group masses", np.allclose(np.sort(m)[::-1], np.sort(mass)[::-1], rtol=1e-10))
x = ad["Group", "particle_position_x"].to("code_length").d
check("group positions", np.allclose(np.sort(x), np.sort(pos[:, 0]), rtol=1e-10, atol=1e-10))
check("sorted by decreasing length", np.all(np.diff(length.astype(np.int64)) <= 0))
if len(sys.argv) > 2:
    # The fixture's planted clumps (800, 500, 400, 300 particles; Plummer a = 100 kpc/h cut at
    # 3a, whose sparse outskirts stay unlinked at b = 0.2): the four largest groups sit on
    # their centres (minimum image in the 10 Mpc/h box; one clump straddles a corner).
    planted = np.array([[2000, 2000, 2000], [7000, 5000, 3000], [9900, 9900, 100], [5000, 8000, 8000]])
    d = pos[:4] - planted
    d -= 10000.0 * np.round(d / 10000.0)
    check("the four largest groups sit on the planted clumps", n >= 4 and np.all(np.linalg.norm(d, axis=1) < 50))
    check("... and hold most of their particles",
          all(0.7 * s <= int(length[k]) <= s for k, s in enumerate([800, 500, 400, 300])))
finish()
