"""Numbers of the galaxy-formation test (Sect. 4.4) per run. Usage: make_table.py OUT_DIR TABLE.csv"""
import os
import sys

import protocsv

out, dest = sys.argv[1], sys.argv[2]
rows = []
cpu = {}
for run in ["A", "B", "C"]:
    d = os.path.join(out, run)
    if not os.path.isdir(d):
        continue
    _, cols, trows = protocsv.read(os.path.join(d, "timing.csv"))
    t = dict(zip(cols, trows[0]))
    energy = os.path.join(d, "energy.csv")
    ngas, nall, z = protocsv.column(energy, "N_gas"), protocsv.column(energy, "N"), protocsv.column(energy, "z")
    largest = os.path.join(d, "fof", "largest.csv")
    hot = protocsv.column(os.path.join(d, "hotgas.csv"), "hot_fraction")
    cpu[run] = t["cpu_s"]
    rows.append([run, int(ngas[0]), int(ngas[-1]), int(nall[0] - ngas[0]), z[-1], protocsv.column(largest, "gas_mass_Msun")[-1],
                 protocsv.column(largest, "mass_Msun")[-1], hot[-1], t["cpu_s"], t["wall_s"], int(t["steps"]),
                 t["gravity_walk_s"] + t["tree_s"], t["sph_density_s"] + t["sph_force_s"], t["kicks_cooling_s"], t["merging_s"], t["io_s"]])
ratio = cpu["A"] / cpu["B"] if "A" in cpu and "B" in cpu and cpu["B"] > 0 else float("nan")
protocsv.write(dest,
               ["Galaxy formation from a CDM proto-galaxy (Hultman & Kallander 1997, Sect. 4.4)",
                "largest_*: the most massive FoF object (gas with overdensity > 1000) at the last output, Msun; "
                "hot_fraction: gas mass fraction with T > 3e4 K there; cpu_s, wall_s and the split in seconds",
                f"CPU time ratio A/B = {ratio:.3f} (the paper: 64 h / 13 h = 4.9 on a Cray Y-MP)"],
               ["run", "N_gas_start", "N_gas_end", "N_dm", "z_end", "largest_gas_mass", "largest_mass", "hot_fraction",
                "cpu_s", "wall_s", "steps", "gravity_s", "sph_s", "kicks_cooling_s", "merging_s", "io_s"], rows)
