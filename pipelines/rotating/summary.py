"""Prints what the rotating-collapse pipeline produced. Usage: summary.py OUT_DIR"""
import os
import sys

import protocsv

out = sys.argv[1]
_, cols, rows = protocsv.read(os.path.join(out, "table_rotating.csv"))
print(f"\nRotating collapse with cooling and merging (paper Sect. 4.3): products in {os.path.abspath(out)}/")
print("  fig7_8_positions.png fig9_ngas.png fig10_hotgas.png fig11_rotcurve.png table_rotating.csv")
print("  run      N_gas start->end  M_gas(<3 kpc)  hot max  cpu [s]  wall/unit first, last")
for r in rows:
    d = dict(zip(cols, r))
    print(f"  {d['run']:8s} {int(d['N_gas_start']):5d} -> {int(d['N_gas_end']):5d}   {float(d['gas_mass_3kpc']):9.3f}"
          f"   {float(d['hot_max']):6.3f}  {float(d['cpu_s']):7.1f}  {float(d['wall_per_unit_first']):.3f}, "
          f"{float(d['wall_per_unit_last']):.3f}")
print("  (paper: a thin disk within a collapse time; a few per cent hot gas, unchanged by merging; merging halves N_gas "
      "and the CPU time; ~30% more gas inside 3 kpc without merging)")
