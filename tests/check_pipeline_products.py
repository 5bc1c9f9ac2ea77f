"""Checks the products of a pipeline's tiny run: every figure a PNG, every table complete,
and the physics each test of the paper is about, within bounds measured on these sizes.
Usage: check_pipeline_products.py king|evrard|rotating|box OUT_DIR"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "pipelines", "common"))
import protocsv  # noqa: E402
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import check, finish  # noqa: E402

which, out = sys.argv[1], sys.argv[2]


def pngs(folder, names):
    for name in names:
        path = os.path.join(folder, name)
        ok = os.path.exists(path) and open(path, "rb").read(8) == b"\x89PNG\r\n\x1a\n" and os.path.getsize(path) > 5000
        check(f"{name} is a PNG", ok)


def table(path):
    _, cols, rows = protocsv.read(path)
    return [dict(zip(cols, r)) for r in rows]


if which == "king":
    pngs(out, ["fig2_delta_vs_energy.png", "fig3_diffusion.png"])
    t = {r["run"]: r for r in table(os.path.join(out, "table1.csv"))}
    check("table1.csv has runs 1-4", sorted(t) == ["run1", "run2", "run3", "run4"])
    # Measured (256 and 1024 particles to t = 2): 1.3e-3, 4.3e-4, 2.8e-4 with individual steps.
    check("individual steps conserve energy to 5e-3", all(t[r]["dE_rel_max"] < 5e-3 for r in ["run1", "run2", "run3"]))
    check("the constant step (5x the smallest individual one) conserves energy worse (the paper: ~4x)",
          t["run4"]["dE_rel_max"] > 2 * t["run1"]["dE_rel_max"])
    check("diffusion S falls with N", t["run1"]["S"] > 1.5 * t["run2"]["S"])
    check("D does not depend on theta (runs 2, 3 within 10%)", abs(t["run2"]["D"] / t["run3"]["D"] - 1) < 0.1)
    check("log-log slope of S(t) between 0.3 and 1 (random walk 0.5; the paper 0.506)",
          all(0.3 < t[r]["slope"] < 1.0 for r in t))
elif which == "evrard":
    d = os.path.join(out, "N1000")
    pngs(d, ["fig4_profiles_t0.8.png", "fig5_profiles.png", "fig6_energies.png"])
    cons = table(os.path.join(d, "table4_conservation.csv"))[0]
    check(f"max |dE/E| {cons['dE_rel_max']:.2e} < 5e-3 (measured 2.5e-3)", cons["dE_rel_max"] < 5e-3)
    energy = os.path.join(d, "run", "energy.csv")
    t, kin = np.array(protocsv.column(energy, "time")), np.array(protocsv.column(energy, "E_kin"))
    check(f"E_kin peaks at t = {t[kin.argmax()]:.2f} (1-D reference 0.88 +- 0.1)", abs(t[kin.argmax()] - 0.88) < 0.1)
    dev = protocsv.column(os.path.join(d, "reference_t0.8.csv"), "mean_abs_log10_rho_ratio")[0]
    check(f"density at t = 0.8 within mean |log10(rho/rho_ref)| {dev:.3f} < 0.25 of the PPM solution", dev < 0.25)
    ref = os.path.join(d, "reference_profile_t0.8.csv")
    r, rho = np.array(protocsv.column(ref, "r")), np.array(protocsv.column(ref, "rho"))
    mass = np.sum(4 * np.pi * r**2 * rho * np.gradient(r))
    check(f"the shipped reference holds the sphere's mass ({mass:.3f}; 1.002 from its zones)", abs(mass - 1.0) < 0.02)
    grid = table(os.path.join(d, "table2_sampling_grid.csv"))[0]
    rand = table(os.path.join(d, "table3_sampling_random.csv"))[0]
    check("the stretched grid samples better than random placement (Tables 2-3)",
          abs(grid["unity_mean"] - 1) < 0.03 and grid["unity_sd"] < 0.5 * rand["unity_sd"])
elif which == "rotating":
    pngs(out, ["fig7_8_positions.png", "fig9_ngas.png", "fig10_hotgas.png", "fig11_rotcurve.png"])
    t = {r["run"]: r for r in table(os.path.join(out, "table_rotating.csv"))}
    check("table_rotating.csv has nomerge, merge, ngb32", sorted(t) == ["merge", "ngb32", "nomerge"])
    check("without merging the gas particles stay",
          t["nomerge"]["N_gas_end"] == t["nomerge"]["N_gas_start"] == t["ngb32"]["N_gas_end"])
    # Measured (250 + 250 to t = 170): 250 -> 140 gas particles; hot maxima 6-14%.
    check("merging removes gas particles", t["merge"]["N_gas_end"] < 0.8 * t["merge"]["N_gas_start"])
    check("cooling keeps the hot fraction below 50%, some gas is shock-heated",
          all(0 < t[r]["hot_max"] < 0.5 for r in t))
    check("gas has collapsed inside 3 kpc", all(t[r]["gas_mass_3kpc"] > 0.1 for r in t))
    for run in t:
        hot = np.array(protocsv.column(os.path.join(out, run, "hotgas.csv"), "hot_fraction"))
        check(f"{run}: hot fraction in [0, 1] at every output", np.all((hot >= 0) & (hot <= 1)))
elif which == "box":
    pngs(out, ["fig_power.png", "fig_massfunction.png"])
    g = table(os.path.join(out, "growth.csv"))
    check("growth.csv has the ICs, the four listed redshifts and z = 0",
          [round(r["z"], 2) for r in g] == [49, 15, 3, 1, 0.5, 0])
    # (D(1) / D(1/50))^2 for Omega0 = 0.3, OmegaLambda = 0.7 (scipy quadrature: 1517.04).
    check(f"linear theory's D^2 from z = 49 to 0: {g[-1]['D2_ratio']:.2f} (1517.04)", abs(g[-1]["D2_ratio"] / 1517.04 - 1) < 1e-4)
    # Measured (16^3 in 50 Mpc/h): 0.991 at z = 3, the same modes compared, so no cosmic variance.
    z3 = next(r for r in g if round(r["z"]) == 3)
    check(f"the largest mode grows linearly to z = 3: {z3['bin1']:.3f} of D^2 (10%)", abs(z3["bin1"] - 1) < 0.1)
    notes, cols, rows = protocsv.read(os.path.join(out, "massfunction.csv"))
    mf = {name: np.array([r[cols.index(name)] for r in rows]) for name in cols}
    check(f"{len(rows)} mass-function bins at z = 0, masses rising, every count positive",
          len(rows) > 0 and np.all(np.diff(mf["M_mean"]) > 0) and np.all(mf["N"] > 0))
    # sigma(M) of the ICs' spectrum: 0.8 at 8 Mpc/h, above 1 for the tiny box's 1e13 Msun/h halos.
    check("the fits are there and positive, sigma(M) falls with mass",
          np.all(mf["warren"] > 0) and np.all(mf["sheth_tormen"] > 0) and np.all(np.diff(mf["sigma"]) < 0))
    check("the table's note compares the halo count with both fits",
          any(n.startswith("all ") and "Warren" in n and "Sheth-Tormen" in n for n in notes))
    if os.path.exists(os.path.join(out, "gas.csv")):
        pngs(out, ["fig_gas.png"])
        gas = table(os.path.join(out, "gas.csv"))
        # Before structure forms the gas follows its adiabat (box_gas.sh: 1% at z = 15 with
        # steps of 0.025 in ln a; the pipeline's 0.05 runs 1.5% warmer).
        z15 = next(r for r in gas if round(r["z"]) == 15)
        check(f"gas on its adiabatic track at z = 15: {z15['ratio']:.3f} of it (within 5%)", abs(z15["ratio"] - 1) < 0.05)
        check(f"shock heating by z = 0: mean T {gas[-1]['T_mean']:.3g} K above the track's {gas[-1]['T_adiabatic']:.3g} K",
              gas[-1]["T_mean"] > 10 * gas[-1]["T_adiabatic"])
else:
    raise SystemExit(__doc__)
finish()
