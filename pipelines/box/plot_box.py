"""Figures and tables of the box pipeline.

  plot_box.py power OUT FIG.png GROWTH.csv
      P(k) of every output against the linear theory D(a)^2 / D(a_ICs)^2 P_ICs(k), and the
      growth of the largest modes (the first bins) against D^2.
  plot_box.py massfunction MASSFUNCTION.csv FIG.png
      dn/dln M of protogal-massfunction's table against Warren et al. 2006 and Sheth & Tormen 1999.
  plot_box.py gas OUT FIG.png GAS.csv
      the mean gas temperature of every output against its adiabatic track.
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
    ax.text(k0[0], 1.15 * (h0["BoxSize"] / 1e3) ** 3 / n_side**3, "Poisson level V/N$_{dm}$", fontsize=7, color="0.4")
    ax.set_xlabel("k [h/Mpc]")
    ax.set_ylabel("P(k) [(Mpc/h)$^3$]")
    matter = "dark matter and gas" if h0["NumPart_Total"][0] else "dark matter"
    ax.set_title(f"{n_side}$^3$ {matter} in {h0['BoxSize'] / 1e3:g} Mpc/h (dotted: linear theory, "
                 f"D$^2$ P$_{{ICs}}$, to half the particles' Nyquist frequency)", fontsize=8)
    ax.legend(fontsize=8)
    protocsv.save_figure(fig, fig_path)
    protocsv.write(table_path,
                   ["growth of the three largest-scale bins of P(k) against linear theory, "
                    "P(k, z) / (D(z)^2 / D(z_ICs)^2 P_ICs(k)); D from Omega0 and OmegaLambda of the ICs",
                    f"k of the bins: {k0[0]:.5g}, {k0[1]:.5g}, {k0[2]:.5g} h/Mpc"],
                   ["z", "a", "D2_ratio", "bin1", "bin2", "bin3"], rows)


def massfunction(table_path, fig_path):
    notes, cols, rows = protocsv.read(table_path)
    c = {name: np.array([r[cols.index(name)] for r in rows]) for name in cols}
    fig, (ax, rx) = plt.subplots(2, 1, figsize=(6, 6), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    if len(rows):
        ax.errorbar(c["M_mean"], c["dn_dlnM"], yerr=c["dn_dlnM_err"], fmt="o", ms=4, label="FoF b = 0.2")
        ax.loglog(c["M_mean"], c["warren"], label="Warren et al. 2006")
        ax.loglog(c["M_mean"], c["sheth_tormen"], ls="--", label="Sheth & Tormen 1999")
        rx.errorbar(c["M_mean"], c["ratio_warren"], yerr=c["dn_dlnM_err"] / c["warren"], fmt="o", ms=4)
    rx.axhline(1, color="0.5", lw=0.8)
    rx.axhspan(0.85, 1.15, color="0.9")
    rx.set_xscale("log")
    rx.set_xlabel("M [M$_\\odot$/h]")
    rx.set_ylabel("FoF / Warren")
    ax.set_ylabel("dn/dln M [(h/Mpc)$^3$]")
    ax.legend(fontsize=8)
    ax.set_title(notes[0].split(": ", 1)[-1] if notes else "", fontsize=7)
    protocsv.save_figure(fig, fig_path)


def gas(out, fig_path, table_path):
    """Mass-weighted mean gas temperature of every output against T_ICs (a_ICs / a)^2."""
    snaps = sorted(glob.glob(os.path.join(out, "run", "snap_*.hdf5")))
    rows = []
    for s in snaps:
        with h5py.File(s, "r") as f:
            u, m = f["PartType0/InternalEnergy"][()], f["PartType0/Masses"][()]
            a = f["Header"].attrs["Time"]
        rows.append([1 / a - 1, a, (m * u).sum() / m.sum()])
    u0, a0 = rows[0][2], rows[0][1]
    # Neutral primordial gas, mu = 1.22 (as the ICs); u in (km/s)^2.
    to_kelvin = 2 / 3 * 1.22 * 1.67262192e-24 * 1e10 / 1.380649e-16
    table = [[z, a, u * to_kelvin, u0 * to_kelvin * (a0 / a) ** 2, u / (u0 * (a0 / a) ** 2)] for z, a, u in rows]
    protocsv.write(table_path,
                   ["mass-weighted mean gas temperature (mu = 1.22) against the adiabatic track T_ICs (a_ICs / a)^2",
                    "T in K"], ["z", "a", "T_mean", "T_adiabatic", "ratio"], table)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    z1 = np.array([r[0] for r in table]) + 1
    ax.loglog(z1, [r[2] for r in table], "o-", label="mean T (mass-weighted)")
    ax.loglog(z1, [r[3] for r in table], ":", label="adiabatic track T$_{ICs}$ (a$_{ICs}$/a)$^2$")
    ax.invert_xaxis()
    ax.set_xlabel("1 + z")
    ax.set_ylabel("T [K]")
    ax.set_title("gas without cooling: adiabatic until shocks heat it", fontsize=9)
    ax.legend(fontsize=8)
    protocsv.save_figure(fig, fig_path)


if __name__ == "__main__":
    {"power": power, "massfunction": massfunction, "gas": gas}[sys.argv[1]](*sys.argv[2:])
