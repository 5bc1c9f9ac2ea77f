"""Prints what the King pipeline produced and its headline numbers. Usage: summary.py OUT_DIR"""
import os
import sys

import protocsv

out = sys.argv[1]
_, cols, rows = protocsv.read(os.path.join(out, "table1.csv"))
print(f"\nKing-model relaxation test (paper Sect. 4.1): products in {os.path.abspath(out)}/")
for name in ("table1.csv", "fig2_delta_vs_energy.png", "fig3_diffusion.png"):
    print(f"  {name}")
print("\n  run   N      S        D         slope  max|dE/E|  cpu [s]  levels")
for r in rows:
    d = dict(zip(cols, r))
    print(f"  {d['run']}  {int(float(d['N'])):6d} {float(d['S']):.3e} {float(d['D']):.3e} {float(d['slope']):6.3f}"
          f"  {float(d['dE_rel_max']):.2e}   {float(d['cpu_s']):7.1f}  {int(float(d['levels']))}")
print("  (paper: slope 0.506; D depends mainly on N; the constant step, 5x the smallest individual one, "
      "conserved energy about 4x worse)")
