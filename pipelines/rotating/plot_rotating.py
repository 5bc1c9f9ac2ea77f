"""Figures 7-11 of the paper (Sect. 4.3). Usage: plot_rotating.py positions|ngas|hotgas|rotcurve OUT_DIR PNG"""
import glob
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import protocsv

which, out, dest = sys.argv[1:4]
RUNS = {"nomerge": "64 neighbours", "merge": "64 neighbours, merging", "ngb32": "32 neighbours"}
UNIT_MYR = 4.71


def snapshots(run):
    return sorted(glob.glob(os.path.join(out, run, "snap_*.hdf5")))


if which == "positions":
    snaps = snapshots("nomerge")
    picks = [snaps[len(snaps) // 3], snaps[2 * len(snaps) // 3], snaps[-1]]
    rows = [("nomerge", "PartType0", "x", "y"), ("nomerge", "PartType0", "x", "z"), ("merge", "PartType0", "x", "y"),
            ("merge", "PartType0", "x", "z"), ("nomerge", "PartType1", "x", "y")]
    fig, axes = plt.subplots(len(rows), len(picks), figsize=(3.2 * len(picks), 3.2 * len(rows)))
    axis = {"x": 0, "y": 1, "z": 2}
    for col, snap in enumerate(picks):
        name = os.path.basename(snap)
        for row, (run, ptype, a, b) in enumerate(rows):
            with h5py.File(os.path.join(out, run, name), "r") as f:
                x = f[ptype + "/Coordinates"][:]
                t = f["Header"].attrs["Time"]
                centre = np.median(f["PartType0/Coordinates"][:], axis=0)
            ax = axes[row, col]
            ax.plot(x[:, axis[a]] - centre[axis[a]], x[:, axis[b]] - centre[axis[b]], ",", color="k")
            ax.set_xlim(-68, 68)
            ax.set_ylim(-68, 68)
            ax.set_aspect("equal")
            ax.set_title(f"{run} {'gas' if ptype == 'PartType0' else 'DM'} {a}-{b}, t = {t:.0f} ({t * UNIT_MYR:.0f} Myr)",
                         fontsize=7)
            ax.tick_params(labelsize=6)
    fig.suptitle("Figs. 7-8: gas and dark matter in 136 kpc frames (kpc)")
    fig.tight_layout()
elif which == "ngas":
    fig, ax = plt.subplots(figsize=(6, 4))
    for run, label in RUNS.items():
        path = os.path.join(out, run, "energy.csv")
        ax.plot(np.array(protocsv.column(path, "time")) * UNIT_MYR, protocsv.column(path, "N_gas"), label=label)
    ax.set_xlabel("t [Myr]")
    ax.set_ylabel("number of gas particles")
    ax.set_title("Fig. 9: gas particles (merging halves them in the paper)")
    ax.legend(fontsize=8)
elif which == "hotgas":
    fig, ax = plt.subplots(figsize=(6, 4))
    for run, label in RUNS.items():
        path = os.path.join(out, run, "hotgas.csv")
        ax.plot(np.array(protocsv.column(path, "time")) * UNIT_MYR, protocsv.column(path, "hot_fraction"), "o-", ms=3,
                label=label)
    ax.set_xlabel("t [Myr]")
    ax.set_ylabel("mass fraction of gas with T > 3e4 K")
    ax.set_title("Fig. 10: hot gas")
    ax.legend(fontsize=8)
elif which == "rotcurve":
    fig, ax = plt.subplots(figsize=(6, 4))
    for run, label in RUNS.items():
        path = os.path.join(out, run, "vc.csv")
        r = protocsv.column(path, "r_kpc")
        line, = ax.plot(r, protocsv.column(path, "vc_all_kms"), label=f"{label}: all")
        ax.plot(r, protocsv.column(path, "vc_gas_kms"), "--", color=line.get_color(), label=f"{label}: gas")
    ax.set_xscale("log")
    ax.set_xlabel("r [kpc]")
    ax.set_ylabel("V_c [km/s]")
    ax.set_title("Fig. 11: circular velocity at the end")
    ax.legend(fontsize=7)
else:
    raise SystemExit(__doc__)
protocsv.save_figure(fig, dest)
