"""Figures and tables of the box pipeline.

  plot_box.py power OUT FIG.png GROWTH.csv
      P(k) of every output against the linear theory D(a)^2 / D(a_ICs)^2 P_ICs(k), and the
      growth of the largest modes (the first bins) against D^2.
  plot_box.py massfunction OUT FIG.png TABLE.csv
      the cumulative FoF mass function n(>M) at z = 0, groups of at least 20 particles.
"""
import glob
import os
import sys

import h5py
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import growth  # noqa: E402
import protocsv  # noqa: E402


def header(snapshot):
    with h5py.File(snapshot, "r") as f:
        return dict(f["Header"].attrs)


def power(out, fig_path, table_path):
    snaps = sorted(glob.glob(os.path.join(out, "run", "snap_*.hdf5")))
    h0 = header(snaps[0])
    om, ol = h0["Omega0"], h0["OmegaLambda"]
    d0 = growth.growth(h0["Time"], om, ol)
    k0 = np.array(protocsv.column(os.path.join(out, "power_0000.csv"), "k"))
    p0 = np.array(protocsv.column(os.path.join(out, "power_0000.csv"), "P"))
    n_side = int(round(h0["NumPart_Total"][1] ** (1 / 3)))
    k_nyquist = np.pi * n_side / (h0["BoxSize"] / 1e3)  # the particles', h/Mpc
    fig, ax = plt.subplots(figsize=(6, 4.5))
    rows = []
    for s in snaps:
        n = os.path.basename(s)[5:9]
        h = header(s)
        k = np.array(protocsv.column(os.path.join(out, f"power_{n}.csv"), "k"))
        p = np.array(protocsv.column(os.path.join(out, f"power_{n}.csv"), "P"))
        scale = (growth.growth(h["Time"], om, ol) / d0) ** 2
        # Up to the particles' Nyquist frequency: beyond it the lattice's images dominate the
        # early outputs, and shot noise the late ones.
        shown = (k < k_nyquist) & (p > 0)
        line, = ax.loglog(k[shown], p[shown], label=f"z = {h['Redshift']:.2f}")
        lin = k0 < 0.5 * k_nyquist
        ax.loglog(k0[lin], scale * p0[lin], ls=":", color=line.get_color(), lw=1)
        rows.append([h["Redshift"], h["Time"], scale] + [p[i] / (scale * p0[i]) for i in range(3)])
    ax.axhline((h0["BoxSize"] / 1e3) ** 3 / n_side**3, color="0.6", lw=0.8, ls="--")
    ax.text(k0[0], 1.15 * (h0["BoxSize"] / 1e3) ** 3 / n_side**3, "Poisson level V/N", fontsize=7, color="0.4")
    ax.set_xlabel("k [h/Mpc]")
    ax.set_ylabel("P(k) [(Mpc/h)$^3$]")
    ax.set_title(f"{n_side}$^3$ dark matter in {h0['BoxSize'] / 1e3:g} Mpc/h (dotted: linear theory, "
                 f"D$^2$ P$_{{ICs}}$, to half the particles' Nyquist frequency)", fontsize=8)
    ax.legend(fontsize=8)
    protocsv.save_figure(fig, fig_path)
    protocsv.write(table_path,
                   ["growth of the three largest-scale bins of P(k) against linear theory, "
                    "P(k, z) / (D(z)^2 / D(z_ICs)^2 P_ICs(k)); D from Omega0 and OmegaLambda of the ICs",
                    f"k of the bins: {k0[0]:.5g}, {k0[1]:.5g}, {k0[2]:.5g} h/Mpc"],
                   ["z", "a", "D2_ratio", "bin1", "bin2", "bin3"], rows)


def massfunction(out, fig_path, table_path):
    cat = sorted(glob.glob(os.path.join(out, "fof", "fof_tab_*.hdf5")))[-1]
    with h5py.File(cat, "r") as f:
        h = dict(f["Header"].attrs)
        lengths = f["Group/GroupLen"][()] if "Group" in f and "GroupLen" in f["Group"] else np.array([])
        masses = f["Group/GroupMass"][()] if len(lengths) else np.array([])
    snap = sorted(glob.glob(os.path.join(out, "run", "snap_*.hdf5")))[-1]
    box = header(snap)["BoxSize"] / 1e3  # Mpc/h
    keep = lengths >= 20
    m = np.sort(masses[keep] * 1e10)[::-1]  # Msun/h
    n = np.arange(1, len(m) + 1) / box**3
    protocsv.write(table_path,
                   [f"cumulative FoF (b = 0.2) mass function of {cat}, groups of >= 20 particles",
                    "M in Msun/h, n(>M) in (h/Mpc)^3"],
                   ["M", "n_greater"], [[a, b] for a, b in zip(m, n)])
    fig, ax = plt.subplots(figsize=(6, 4.5))
    if len(m):
        ax.loglog(m, n, drawstyle="steps-post")
    ax.set_xlabel("M [M$_\\odot$/h]")
    ax.set_ylabel("n(>M) [(h/Mpc)$^3$]")
    ax.set_title(f"FoF b = 0.2 at z = {header(snap)['Redshift']:.2f}: {len(m)} groups of >= 20 particles", fontsize=9)
    protocsv.save_figure(fig, fig_path)


if __name__ == "__main__":
    {"power": power, "massfunction": massfunction}[sys.argv[1]](*sys.argv[2:])
