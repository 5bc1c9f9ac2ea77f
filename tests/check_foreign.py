"""Checks the tools' results on the foreign-snapshot fixtures against the known answers
(see make_foreign_snapshots.py). Usage: check_foreign.py WORK_DIR"""
import glob
import os
import sys

import numpy as np
from astropy.io import fits

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "pipelines", "common"))
import protocsv  # noqa: E402
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import check, finish  # noqa: E402

work = sys.argv[1]
G = 4.30091727e-6  # kpc (km/s)^2 / Msun


for v in ["gadget4.hdf5", "gadget2.hdf5", "gadget2_multi.0.hdf5", "swift.hdf5", "binary1_le", "binary2_be"]:
    o = os.path.join(work, v + ".out")
    groups = glob.glob(os.path.join(o, "fof", "groups_*.csv"))
    _, cols, rows = protocsv.read(groups[0])
    g = dict(zip(cols, rows[0])) if rows else {}
    check(f"{v}: one FoF group of 3000 particles, 1.1e11 Msun",
          # 1e-3: GADGET's unit 1.989e43 g is 1.00027e10 of the IAU solar masses we convert with
          len(rows) == 1 and g["len"] == 3000 and abs(g["mass_Msun"] / 1.1e11 - 1) < 1e-3)
    r = np.array(protocsv.column(os.path.join(o, "vc.csv"), "r_kpc"))
    vc = np.array(protocsv.column(os.path.join(o, "vc.csv"), "vc_all"))
    check(f"{v}: V_c(80 kpc) = {vc[-1]:.3f} km/s (expected 76.92)",
          abs(r[-1] - 80) < 1e-6 and abs(vc[-1] / np.sqrt(G * 1.1e11 / 80) - 1) < 1e-3)
    vc_fof = np.array(protocsv.column(os.path.join(o, "vc_fof.csv"), "vc_all"))
    check(f"{v}: the same V_c(80 kpc) about the largest FoF group", abs(vc_fof[-1] / vc[-1] - 1) < 1e-3)
    hot = protocsv.column(os.path.join(o, "hot.csv"), "hot_fraction")[0]
    z = protocsv.column(os.path.join(o, "hot.csv"), "redshift")[0]
    check(f"{v}: hot fraction 1/2 at z = 1", abs(hot - 0.5) < 1e-12 and abs(z - 1) < 1e-9)
    with fits.open(os.path.join(o, "map.fits")) as hdul:
        pix2 = abs(hdul[1].header["CDELT1"] * hdul[1].header["CDELT2"])
        gas = hdul["GAS_XY"].data.astype(np.float64).sum() * pix2
        dm = hdul["DM_XZ"].data.astype(np.float64).sum() * pix2
    check(f"{v}: map masses {gas:.4g} (gas), {dm:.4g} (dm) Msun", abs(gas / 1e10 - 1) < 0.01 and abs(dm / 1e11 - 1) < 0.01)
finish()
