"""Figures 4-6 of the paper (Sect. 4.2) for one run directory.
Usage: plot_evrard.py fig4 RUN_DIR - PNG | fig5 RUN_DIR "SNAPSHOTS" PNG | fig6 RUN_DIR - PNG"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import protocsv

which, run, arg, dest = sys.argv[1:5]


def profile(path):
    _, cols, rows = protocsv.read(path)
    a = np.array(rows, dtype=float)
    return {c: a[:, i] for i, c in enumerate(cols)}


if which == "fig4":
    p = profile(os.path.join(run, "profile_t0.8.csv"))
    ref = profile(os.path.join(run, "reference_profile_t0.8.csv"))
    dev = protocsv.column(os.path.join(run, "reference_t0.8.csv"), "mean_abs_log10_rho_ratio")[0]
    fig, axes = plt.subplots(1, 5, figsize=(17, 3.6))
    panels = [("rho", r"$\rho$", True), ("P", "$P$", True), ("u", "$u$", True), ("v_r", "$v_r$", False),
              ("mach", "Mach", False)]
    for ax, (key, label, logy) in zip(axes, panels):
        ax.plot(ref["r"], ref[key], "-", color="tab:red", lw=1, label="1-D PPM (SM93)")
        ax.plot(p["r"], p[key], "o", ms=3, color="k", label="protogal SPH")
        ax.set_xscale("log")
        if logy:
            ax.set_yscale("log")
        ax.set_xlim(0.01, 1.5)
        ax.set_xlabel("r [R]")
        ax.set_ylabel(label)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"Fig. 4: Evrard collapse at t = 0.8 ({os.path.basename(run)}); "
                 f"mean |log10(ρ/ρ_ref)| (0.05 < r < 0.8) = {dev:.3f}")
    fig.tight_layout()
elif which == "fig5":
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    for k in arg.split():
        path = os.path.join(run, f"profile_snap{k}.csv")
        p = profile(path)
        t = protocsv.header_value(path, "time")
        for ax, key in zip(axes, ["rho", "v_r", "u"]):
            ax.plot(p["r"], p[key], "-o", ms=2, label=f"t = {t:g}")
    for ax, key in zip(axes, [r"$\rho$", "$v_r$", "$u$"]):
        ax.set_xscale("log")
        ax.set_xlabel("r [R]")
        ax.set_ylabel(key)
    axes[0].set_yscale("log")
    axes[2].set_yscale("log")
    axes[0].legend(fontsize=7)
    fig.suptitle(f"Fig. 5: radial profiles through the collapse and bounce ({os.path.basename(run)})")
    fig.tight_layout()
elif which == "fig6":
    path = os.path.join(run, "run", "energy.csv")
    t = np.array(protocsv.column(path, "time"))
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for key, label in [("E_th", "thermal"), ("E_kin", "kinetic"), ("E_pot", "potential"), ("E_tot", "total")]:
        ax.plot(t, protocsv.column(path, key), label=label)
    ax.axhline(-0.6167, color="grey", lw=0.5, ls=":")
    ax.set_xlabel("t [(R^3/GM)^1/2]")
    ax.set_ylabel("energy [GM^2/R]")
    ax.legend(fontsize=8)
    ax.set_title(f"Fig. 6: energies of the Evrard collapse ({os.path.basename(run)})")
else:
    raise SystemExit(__doc__)
protocsv.save_figure(fig, dest)
