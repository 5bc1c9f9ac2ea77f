"""Prints what the galaxy-formation pipeline produced. Usage: summary.py OUT_DIR"""
import os
import sys

import protocsv

out = sys.argv[1]
_, cols, rows = protocsv.read(os.path.join(out, "table_galaxy.csv"))
comments = protocsv.read(os.path.join(out, "table_galaxy.csv"))[0]
with open(os.path.join(out, "cooling.txt")) as f:
    cooling = f.read().strip()
print(f"\nGalaxy formation from a CDM proto-galaxy (paper Sect. 4.4): products in {os.path.abspath(out)}/")
print("  fig12_14_A.png fig12_14_B.png fig12_14_C.png (gas and dark matter at the end, three 136 kpc views; "
      "RUN/map.fits)")
print("  fig15_mass.png (largest gas object against z)  fig16_hotgas.png  fig_rotcurve.png  fig_ngas.png  "
      "table_galaxy.csv")
print(f"  cooling: {cooling}")
print("  run  N_gas start->end  N_dm  z_end  largest gas object [Msun]  hot fraction  cpu [s]  steps")
for r in rows:
    d = dict(zip(cols, r))
    print(f"  {d['run']:3s} {int(d['N_gas_start']):6d} -> {int(d['N_gas_end']):6d} {int(d['N_dm']):5d}  {d['z_end']:5.2f}"
          f"  {d['largest_gas_mass']:12.4g}               {d['hot_fraction']:6.3f}    {d['cpu_s']:8.1f}  {int(d['steps'])}")
print("  " + comments[-1])
print("  (paper: one dominant gas object with a compact core and a thin disk at z = 0 in all runs; similar mass "
      "build-up; ~10% hot gas at z = 0; merging several times cheaper)")
