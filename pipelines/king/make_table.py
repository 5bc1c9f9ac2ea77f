"""Table 1 of the paper (Sect. 4.1) from the four King runs. Usage: make_table.py OUT_DIR TABLE.csv"""
import os
import sys

import protocsv

out, dest = sys.argv[1], sys.argv[2]
RUNS = {
    "run1": "N1, theta 1.0, individual steps",
    "run2": "N2, theta 1.0, individual steps",
    "run3": "N2, theta 0.5, individual steps",
    "run4": "N1, theta 1.0, constant step = 5 x run 1's smallest",
}
rows = []
for run, label in RUNS.items():
    d = os.path.join(out, run)
    fit = protocsv.read(os.path.join(d, "fit.csv"))
    cons = protocsv.read(os.path.join(d, "conservation.csv"))
    timing = protocsv.read(os.path.join(d, "timing.csv"))
    f = dict(zip(fit[1], fit[2][0]))
    c = dict(zip(cons[1], cons[2][0]))
    t = dict(zip(timing[1], timing[2][0]))
    n = protocsv.column(os.path.join(d, "diffusion.csv"), "N")[-1]
    rows.append([run, label, int(n), f["S_final"], f["mean_final"], f["D"], f["slope"], c["dE_rel_max"],
                 c["dp_max"], c["dL_max"], c["dxcm_max"], t["cpu_s"], t["wall_s"], int(c["levels_max"]),
                 c["dt_min"], int(t["steps"])])
protocsv.write(
    dest,
    ["Table 1 (Hultman & Kallander 1997, Sect. 4.1) reproduced: King W0 = 5, G = M = 1, E = -1/2",
     "S, mean: spread and mean of delta_i = (E_i(t_end) - E_i(0))/E_i(0); D from S^2 = D t [1/time]; "
     "slope of log S vs log t",
     "dE_rel_max = max |E - E0|/|E0|; dp, dL, dxcm: max deviations in N-body units; cpu_s, wall_s in seconds"],
    ["run", "setup", "N", "S", "mean", "D", "slope", "dE_rel_max", "dp_max", "dL_max", "dxcm_max", "cpu_s",
     "wall_s", "levels", "dt_min", "steps"],
    rows)
