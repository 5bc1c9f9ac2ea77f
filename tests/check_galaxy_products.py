"""Checks the galaxy pipeline's products: present, complete, consistent.
Usage: check_galaxy_products.py OUT_DIR"""
import glob
import os
import re
import sys

import h5py
import numpy as np
from astropy.io import fits

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "pipelines", "common"))
import protocsv  # noqa: E402
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import check, finish  # noqa: E402

out = sys.argv[1]


for png in ["fig12_14_A.png", "fig12_14_B.png", "fig12_14_C.png", "fig15_mass.png", "fig16_hotgas.png",
            "fig_rotcurve.png", "fig_ngas.png"]:
    path = os.path.join(out, png)
    ok = os.path.exists(path) and open(path, "rb").read(8) == b"\x89PNG\r\n\x1a\n" and os.path.getsize(path) > 5000
    check(f"{png} is a PNG", ok)
_, cols, rows = protocsv.read(os.path.join(out, "table_galaxy.csv"))
check("table_galaxy.csv has runs A, B, C", [r[0] for r in rows] == ["A", "B", "C"])
for run in "ABC":
    d = os.path.join(out, run)
    snaps = sorted(glob.glob(os.path.join(d, "snap_*.hdf5")))
    with h5py.File(snaps[-1], "r") as f:
        z_end = f["Header"].attrs["Redshift"]
        gas_total = f["PartType0/Masses"][:].sum()
    with h5py.File(snaps[0], "r") as f:
        z0 = f["Header"].attrs["Redshift"]
    check(f"{run}: snapshots from z = 30 to z = 10 ({len(snaps)})", abs(z0 - 30) < 1e-6 and abs(z_end - 10) < 1e-3
          and len(snaps) == 4)
    largest = os.path.join(d, "fof", "largest.csv")
    gas = np.array(protocsv.column(largest, "gas_mass"))
    check(f"{run}: one FoF row per snapshot, group gas mass <= total gas mass",
          len(gas) == len(snaps) and np.all(gas <= gas_total * (1 + 1e-12)) and np.all(gas >= 0))
    tabs = [t for t in glob.glob(os.path.join(d, "fof", "fof_tab_*.hdf5")) if re.fullmatch(r"fof_tab_\d+\.hdf5", os.path.basename(t))]
    check(f"{run}: a catalogue per snapshot", len(tabs) == len(snaps))
    hot = np.array(protocsv.column(os.path.join(d, "hotgas.csv"), "hot_fraction"))
    check(f"{run}: hot fraction in [0, 1] at every output", len(hot) == len(snaps) and np.all((hot >= 0) & (hot <= 1)))
    vc = np.array(protocsv.column(os.path.join(d, "vc.csv"), "vc_all_kms"))
    check(f"{run}: rotation curve finite and positive", len(vc) > 10 and np.all(np.isfinite(vc)) and np.all(vc >= 0))
    # Momentum: the vacuum-boundary term is taken about the centre of mass, so |dp| stays at
    # the tree's force-error level (measured 4.7e-5 of sum m|w| for z = 30 -> 10).
    energy = os.path.join(d, "energy.csv")
    p = np.array([protocsv.column(energy, c) for c in ("p_x", "p_y", "p_z")]).T
    scale = 0.0
    for snap in snaps:
        with h5py.File(snap, "r") as f:
            a = f["Header"].attrs["Time"]
            scale = max(scale, a**1.5 * sum((f[t + "/Masses"][:] * np.linalg.norm(f[t + "/Velocities"][:], axis=1)).sum()
                                            for t in ("PartType0", "PartType1") if t in f))
    dp = np.linalg.norm(p - p[0], axis=1).max() / scale
    check(f"{run}: momentum conserved, max |dp| / sum m|w| = {dp:.1e} < 1e-4", dp < 1e-4)
    ngas = np.array(protocsv.column(energy, "N_gas"))
    check(f"{run}: gas particle number never increases", np.all(np.diff(ngas) <= 0))
    with fits.open(os.path.join(d, "map.fits")) as hdul:
        check(f"{run}: map.fits has six finite, non-negative views",
              len(hdul) == 7 and all(np.all(np.isfinite(h.data)) and np.all(h.data >= 0) for h in hdul[1:]))
with open(os.path.join(out, "cooling.txt")) as f:
    note = f.read()
    check("cooling.txt: the paper's 0.1 solar Sutherland & Dopita table ran",
          note.startswith("Sutherland & Dopita (1993) CIE table m-10 (") and "m-10.cie" in note)
finish()
