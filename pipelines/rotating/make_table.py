"""Numbers of the rotating collapse (Sect. 4.3) per run. Usage: make_table.py OUT_DIR TABLE.csv"""
import os
import sys

import numpy as np

import protocsv

out, dest = sys.argv[1], sys.argv[2]
rows = []
for run in ["nomerge", "merge", "ngb32"]:
    d = os.path.join(out, run)
    r = np.array(protocsv.column(os.path.join(d, "vc.csv"), "r_kpc"))
    mg = np.array(protocsv.column(os.path.join(d, "vc.csv"), "M_gas"))
    m3 = float(np.exp(np.interp(np.log(3.0), np.log(r), np.log(np.maximum(mg, 1e-300)))))
    timing = protocsv.read(os.path.join(d, "timing.csv"))
    t = dict(zip(timing[1], timing[2][0]))
    steps = os.path.join(d, "timesteps.csv")
    time, wall = np.array(protocsv.column(steps, "time")), np.array(protocsv.column(steps, "wall_s"))
    span = 0.1 * time[-1]
    early = np.interp(span, time, wall) / span
    late = (wall[-1] - np.interp(time[-1] - span, time, wall)) / span
    energy = os.path.join(d, "energy.csv")
    ngas = protocsv.column(energy, "N_gas")
    hot = max(protocsv.column(os.path.join(d, "hotgas.csv"), "hot_fraction"))
    rows.append([run, int(ngas[0]), int(ngas[-1]), m3, hot, t["cpu_s"], t["wall_s"], early, late])
protocsv.write(dest,
               ["Rotating collapse (Hultman & Kallander 1997, Sect. 4.3); masses in 1.002e10 Msun, time unit 4.71 Myr",
                "gas_mass_3kpc: gas mass within 3 kpc of the shrinking-sphere centre at the end; hot_max: largest "
                "mass fraction with T > 3e4 K; wall_per_unit_first/last: wall seconds per time unit over the first "
                "and the last 10% of the run"],
               ["run", "N_gas_start", "N_gas_end", "gas_mass_3kpc", "hot_max", "cpu_s", "wall_s",
                "wall_per_unit_first", "wall_per_unit_last"], rows)
