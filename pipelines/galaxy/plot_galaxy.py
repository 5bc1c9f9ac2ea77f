"""Figures of the galaxy-formation test (paper Sect. 4.4, Figs. 15-16, rotation curves, gas
particle numbers). Usage: plot_galaxy.py mass|hotgas|rotcurve|ngas OUT_DIR PNG"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import protocsv  # noqa: E402

which, out, dest = sys.argv[1:4]
RUNS = {"A": "A: no merging", "B": "B: merging", "C": "C: 10x gas, merging"}


def runs():
    return [(r, label) for r, label in RUNS.items() if os.path.isdir(os.path.join(out, r))]


fig, ax = plt.subplots(figsize=(6, 4))
if which == "mass":
    found = False
    for run, label in runs():
        path = os.path.join(out, run, "fof", "largest.csv")
        z = np.array(protocsv.column(path, "redshift"))
        m = np.array(protocsv.column(path, "gas_mass_Msun"))
        found |= bool(np.any(m > 0))
        ax.plot(1 + z, np.where(m > 0, m, np.nan), "o-", ms=3, label=label)
    ax.set_xscale("log")
    if found:
        ax.set_yscale("log")
    else:
        ax.text(0.5, 0.5, "no object above the overdensity threshold yet", transform=ax.transAxes, ha="center")
    ax.invert_xaxis()
    ax.set_xlabel("1 + z")
    ax.set_ylabel(r"gas mass of the largest object [M$_\odot$]")
    ax.set_title("Fig. 15: most massive gas object (FoF, overdensity > 1000)")
elif which == "hotgas":
    for run, label in runs():
        path = os.path.join(out, run, "hotgas.csv")
        ax.plot(1 + np.array(protocsv.column(path, "redshift")), protocsv.column(path, "hot_fraction"), "o-", ms=3,
                label=label)
    ax.set_xscale("log")
    ax.invert_xaxis()
    ax.set_xlabel("1 + z")
    ax.set_ylabel("mass fraction of gas with T > 3e4 K")
    ax.set_title("Fig. 16: hot gas (the paper: about 10% at z = 0)")
elif which == "rotcurve":
    for run, label in runs():
        path = os.path.join(out, run, "vc.csv")
        r = np.array(protocsv.column(path, "r_kpc"))
        ax.plot(r, protocsv.column(path, "vc_all_kms"), label=label + ", all")
        ax.plot(r, protocsv.column(path, "vc_gas_kms"), "--", label=label + ", gas")
    ax.set_xlabel("r [kpc]")
    ax.set_ylabel(r"$V_c = (G M(<r)/r)^{1/2}$ [km/s]")
    ax.set_xlim(0, 100)
    ax.set_title("circular velocity at the last output")
elif which == "ngas":
    for run, label in runs():
        path = os.path.join(out, run, "energy.csv")
        ax.plot(1 + np.array(protocsv.column(path, "z")), protocsv.column(path, "N_gas"), label=label)
    ax.set_xscale("log")
    ax.invert_xaxis()
    ax.set_xlabel("1 + z")
    ax.set_ylabel("number of gas particles")
    ax.set_title("gas particles against redshift (merging removes them)")
else:
    raise SystemExit(__doc__)
ax.legend(fontsize=7)
fig.tight_layout()
protocsv.save_figure(fig, dest)
