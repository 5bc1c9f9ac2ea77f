"""Figures 2 and 3 of the paper (Sect. 4.1). Usage: plot_king.py fig2|fig3 OUT_DIR PNG"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import protocsv

which, out, dest = sys.argv[1:4]
LABELS = {"run1": "run 1 (N1, θ=1.0)", "run2": "run 2 (N2, θ=1.0)", "run3": "run 3 (N2, θ=0.5)",
          "run4": "run 4 (N1, θ=1.0, constant step)"}

if which == "fig2":
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, run in zip(axes, ["run1", "run2"]):
        _, cols, rows = protocsv.read(os.path.join(out, run, "particles.csv"))
        a = np.array(rows)
        ax.scatter(a[:, 0], a[:, 1], s=1, alpha=0.4, color="k", rasterized=True)
        ax.axhline(0, color="tab:red", lw=0.8)
        ax.set_xlabel(r"$E_i(0)$ [N-body units]")
        ax.set_title(f"{LABELS[run]}, N = {len(a)}")
    axes[0].set_ylabel(r"$\delta_i = (E_i(t_{end}) - E_i(0)) / E_i(0)$")
    fig.suptitle("Fig. 2: relative energy change of each particle against its initial energy")
elif which == "fig3":
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for run, label in LABELS.items():
        t = np.array(protocsv.column(os.path.join(out, run, "diffusion.csv"), "time"))
        S = np.array(protocsv.column(os.path.join(out, run, "diffusion.csv"), "S"))
        fit = protocsv.read(os.path.join(out, run, "fit.csv"))
        f = dict(zip(fit[1], fit[2][0]))
        line, = ax.loglog(t, S, "o", ms=3, label=f"{label}: slope {f['slope']:.3f}")
        ax.loglog(t, np.sqrt(f["D"] * t), "-", color=line.get_color(), lw=0.8)
    ax.set_xlabel("t [N-body units]")
    ax.set_ylabel(r"$S$ = std of $\delta_i$")
    ax.set_title(r"Fig. 3: energy diffusion, lines $S = (D t)^{1/2}$ (paper: slope 0.506)")
    ax.legend(fontsize=7)
else:
    raise SystemExit(__doc__)
protocsv.save_figure(fig, dest)
