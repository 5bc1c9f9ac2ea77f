"""Prints what the Evrard pipeline produced and its headline numbers. Usage: summary.py RUN_DIR..."""
import os
import sys

import protocsv

print("\nEvrard collapse (paper Sect. 4.2):")
for d in sys.argv[1:]:
    energy = os.path.join(d, "run", "energy.csv")
    t = protocsv.column(energy, "time")
    K, U = protocsv.column(energy, "E_kin"), protocsv.column(energy, "E_th")
    ik, iu = max(range(len(K)), key=K.__getitem__), max(range(len(U)), key=U.__getitem__)
    _, ccols, crows = protocsv.read(os.path.join(d, "table4_conservation.csv"))
    c = dict(zip(ccols, crows[0]))
    timing = protocsv.read(os.path.join(d, "run", "timing.csv"))
    w = dict(zip(timing[1], timing[2][0]))
    dev = protocsv.column(os.path.join(d, "reference_t0.8.csv"), "mean_abs_log10_rho_ratio")[0]
    _, gc, gr = protocsv.read(os.path.join(d, "table2_sampling_grid.csv"))
    _, rc, rr = protocsv.read(os.path.join(d, "table3_sampling_random.csv"))
    g, r = dict(zip(gc, gr[0])), dict(zip(rc, rr[0]))
    print(f"  {os.path.abspath(d)}/")
    print(f"    E_kin max {K[ik]:.3f} at t = {t[ik]:.2f}; E_th max {U[iu]:.3f} at t = {t[iu]:.2f} "
          f"(1-D reference: 0.450 at 0.88, 1.758 at 1.07)")
    print(f"    max |dE/E| = {c['dE_rel_max']:.2e}; {int(c['levels_max'])} time levels, shortest step {c['dt_min']:.3g}; "
          f"{int(w['steps'])} steps in {w['wall_s']:.1f} s wall")
    print(f"    t = 0.8: mean |log10(rho/rho_ref)| over 0.05 < r < 0.8 = {dev:.3f}")
    print(f"    sampling (r < 0.7): grid unity {g['unity_mean']:.4f} +- {g['unity_sd']:.4f}, gradient {g['gradient_mean']:.4f}; "
          f"random unity {r['unity_mean']:.4f} +- {r['unity_sd']:.4f}, gradient {r['gradient_mean']:.4f}")
    print("    fig4_profiles_t0.8.png fig5_profiles.png fig6_energies.png table2_sampling_grid.csv "
          "table3_sampling_random.csv table4_conservation.csv")
