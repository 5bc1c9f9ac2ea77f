"""Prints what the box pipeline produced and its headline numbers. Usage: summary.py OUT"""
import os
import sys

import protocsv

out = sys.argv[1]
_, cols, rows = protocsv.read(os.path.join(out, "growth.csv"))
last = dict(zip(cols, rows[-1]))
n = len(protocsv.read(os.path.join(out, "massfunction.csv"))[2])
print(f"\nPeriodic dark-matter box: {os.path.abspath(out)}/")
print(f"    largest-scale bin at z = {last['z']:.2f}: P / (D^2 P_ICs) = {last['bin1']:.3f}; "
      f"{n} FoF groups of >= 20 particles at the end")
print("    fig_power.png growth.csv fig_massfunction.png massfunction.csv power_*.csv fof/")
