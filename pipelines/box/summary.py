"""Prints what the box pipeline produced and its headline numbers. Usage: summary.py OUT"""
import os
import sys

import protocsv

out = sys.argv[1]
_, cols, rows = protocsv.read(os.path.join(out, "growth.csv"))
last = dict(zip(cols, rows[-1]))
notes, _, mf = protocsv.read(os.path.join(out, "massfunction.csv"))
print(f"\nPeriodic box: {os.path.abspath(out)}/")
print(f"    largest-scale bin at z = {last['z']:.2f}: P / (D^2 P_ICs) = {last['bin1']:.3f}")
print("    mass function: " + next((n for n in notes if n.startswith("all ")), "no halos above the threshold"))
products = "fig_power.png growth.csv fig_massfunction.png massfunction.csv power_*.csv fof/"
if os.path.exists(os.path.join(out, "gas.csv")):
    _, gcols, grows = protocsv.read(os.path.join(out, "gas.csv"))
    g = [dict(zip(gcols, r)) for r in grows]
    early = next((r for r in g if round(r["z"]) == 15), g[0])
    print(f"    gas: mean T at z = {early['z']:.2f} is {early['ratio']:.3f} of its adiabatic track, "
          f"at z = {g[-1]['z']:.2f} {g[-1]['T_mean']:.3g} K ({g[-1]['ratio']:.3g} of it: shock heating)")
    products += " fig_gas.png gas.csv"
print("    " + products)
