#!/usr/bin/env python3
"""The scaling model of docs/scaling.md (issue 15, item 9), from bench/processes_model.sh's table.

Per process and force computation with every particle active, on R processes of N/R particles:

    T(N, R) = t_int * I(N, R) / R  +  x(N, R)  +  b(N, R) / B  +  5 (R - 1) lambda

- t_int: seconds per interaction, measured on one process (one thread);
- I(N, R): the interactions of all processes, I(N, 1) (1 + w(N, R)); w is the split's extra
  work, fitted as w = g1 n^(-1/3) + g2 (R - 1), n = N / R (with the top tree every process
  holds, a group's walk is that of the one tree: w is within 0.1% of 0);
- x(N, R): CPU seconds of the exchange's own work (the top leaves and the top tree, the boxes
  of the groups and the leaves they ask for, cutting out what the others asked for),
  measured as CPU time so that it holds on the shared cores too, fitted as
  k1 n^(2/3) + k2 (R - 1): the imports near this domain grow with its surface, and every
  other process adds its top leaves;
- b(N, R): bytes one process sends, fitted as beta_s n^(2/3) + beta_r (R - 1): the imports
  grow with a domain's surface, and every other process gets this one's top leaves;
  the (R - 1) terms are fitted over the uniform cubes of WEAK particles a process on 8 or
  more processes, whose domains keep their shape as R grows (a King model's do not: its
  halo's become shells), where they also take up what is left of the growth of a domain's
  shared surface, so they bound what a far process costs from above; the n^(2/3) terms
  then over the King models, whose domains share more surface for their particles;
- B, lambda: the network's bandwidth per process and latency (assumed, not measured here:
  this machine has no network); 5 exchanges per computation (the top leaves, the boxes and
  the leaves asked for, the nodes and the particles sent back), each with R - 1 partners.

Efficiency E = T(N, 1) / (R T(N, R)). Prints the fits, the model against the measured times
of 2 processes, and the predictions for 64 and 512 processes; never asserts. Beside them, a
concentrated system's: x and b with both terms fitted over the King models alone, whose
domains cut the core (their exchange does not fall with n^(2/3) up to 64 processes).

With --sph (the Evrard spheres of bench/processes_model.sh), the SPH passes of a run whose
particles are all gas add, per process and computation,

    T_sph(N, R) = t_sph N / R  +  x_h(N, R)  +  b_h(N, R) / B  +  6 (R - 1) lambda

- t_sph: seconds per gas particle of the density and force passes, on one process; the
  passes gather over each target's neighbours, own or ghost, so a split adds no pairs;
- g: the ghosts a process receives per computation, fitted as gamma n^(2/3) where other
  domains surround it (R >= 4): a domain's surface;
- x_h: CPU seconds of the halo exchange's own work (the own gas near the others' boxes, the
  records, the ghosts' tree), fitted as h g;
- b_h: bytes the halo sends (its boxes to the processes they may reach, ghosts, bins),
  fitted as eta g;
- 6 exchanges with R - 1 partners: the boxes and the ghosts of the density and of the force
  pass, and the limiter's bins both ways.
Usage: processes_model.py measured.csv [--sph measured_sph.csv] [--bandwidth B/s] [--latency s]
"""
import argparse
import csv
import math

import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("table")
    ap.add_argument("--bandwidth", type=float, default=3e9,
                    help="bytes per second per process (default 3e9: a 100 Gb/s link shared by 4 processes)")
    ap.add_argument("--latency", type=float, default=2e-6, help="seconds per message (default 2e-6)")
    ap.add_argument("--sph", help="the Evrard spheres' table: the SPH halo's terms")
    a = ap.parse_args()
    rows = read_table(a.table)
    king = [r for r in rows if r.get("model", "king") == "king"]
    one = {r["N"]: r for r in king if r["R"] == 1}
    sizes = sorted(one)
    several = [r for r in rows if r["R"] > 1]
    split = [r for r in king if r["R"] > 1 and r["N"] in one]  # the sizes also run on one process

    # Time per interaction (one process, one thread).
    t_int = {n: one[n]["gravity_walk_s"] / one[n]["interactions"] for n in sizes}
    t = float(np.mean(list(t_int.values())))
    # Interactions per particle on one process against ln N, for larger N.
    per_particle = [one[n]["interactions"] / one[n]["computations"] / n for n in sizes]
    slope = (per_particle[-1] - per_particle[0]) / math.log(sizes[-1] / sizes[0]) if len(sizes) > 1 else 0.0

    def interactions_one(n_total):
        return n_total * (per_particle[-1] + slope * math.log(n_total / sizes[-1]))

    # Extra work of the split and bytes per process: linear least squares.
    n_of = lambda r: r["N"] / r["R"]
    g, g_rms = least_squares(split, lambda r: [n_of(r) ** (-1 / 3), r["R"] - 1],
                             lambda r: r["interactions"] / one[r["N"]]["interactions"] - 1, relative=False)
    # Bytes and exchange CPU per process: what each other process adds, from the uniform cubes
    # where other domains surround a domain (R >= 8), whose domains keep their shape (the King
    # models' change it with R: the halo's domains become shells, which a fit would read as a
    # cost of each other process); then the surface term from the King models, whose domains
    # share more surface than a cube's for their particles.
    surrounded = [r for r in several if r.get("model") == "cube" and r["R"] >= 8] or several
    king_several = [r for r in several if r.get("model", "king") == "king"] or several
    surface = lambda r: [n_of(r) ** (2 / 3), r["R"] - 1]

    def fit(value):
        per_process = least_squares(surrounded, surface, value)[0][1]
        c, rms = least_squares(king_several, lambda r: [n_of(r) ** (2 / 3)], lambda r: value(r) - per_process * (r["R"] - 1))
        return [c[0], per_process], rms

    bytes_of = lambda r: r["bytes_sent"] / r["R"] / r["computations"]
    cpu_of = lambda r: r["exchange_cpu_s"] / r["computations"]  # already the mean over processes
    beta, beta_rms = fit(bytes_of)
    k, k_rms = fit(cpu_of)
    # A concentrated system: both terms fitted over the King models alone, whose domains cut
    # the core, so that their surface does not shrink as n^(2/3) until they are far smaller.
    beta_c, beta_c_rms = least_squares(king_several, surface, bytes_of)
    k_c, k_c_rms = least_squares(king_several, surface, cpu_of)

    def extra(n_total, R):  # the fit, never below 0 (the split itself does not save work)
        n = n_total / R
        return max(0.0, g[0] * n ** (-1 / 3) + g[1] * (R - 1)) if R > 1 else 0.0

    def surface_terms(c, n_total, R):
        return max(0.0, c[0] * (n_total / R) ** (2 / 3) + c[1] * (R - 1)) if R > 1 else 0.0

    def exchange_cpu(n_total, R, cpu=k):
        return surface_terms(cpu, n_total, R)

    def bytes_sent(n_total, R, sent=beta):
        return surface_terms(sent, n_total, R)

    def T(n_total, R, cpu=k, sent=beta):
        compute = t * interactions_one(n_total) * (1 + extra(n_total, R)) / R + exchange_cpu(n_total, R, cpu)
        return compute, bytes_sent(n_total, R, sent) / a.bandwidth + 5 * (R - 1) * a.latency

    def efficiency(n_total, R, cpu=k, sent=beta):
        c1, _ = T(n_total, 1)
        c, m = T(n_total, R, cpu, sent)
        return c1 / (R * (c + m))

    def falls_below(n_total, cpu=k, sent=beta):
        return next((R for R in (2 ** e for e in range(1, 17)) if efficiency(n_total, R, cpu, sent) < 0.8), None)

    print("measured, per process and force computation (every particle active):")
    print("  model  N        R   bytes sent   imported particles   extra interactions   exchange CPU s   communication s")
    for r in several:
        extra_work = "%.3f" % (r["interactions"] / one[r["N"]]["interactions"] - 1) if r in split else "-"
        print("  %-6s %-8.3g %-3d %-12.3g %-20.3g %-20s %-16.3g %.3g" % (
            r.get("model", "king"), r["N"], r["R"], r["bytes_sent"] / r["R"] / r["computations"],
            r["imported_particles"] / r["R"] / r["computations"], extra_work,
            r["exchange_cpu_s"] / r["computations"], r["communication_s"] / r["computations"]))
    print("fits: t_int = %.3g s per interaction (%s); interactions per particle %.0f + %.0f ln(N / %.3g)" % (
        t, ", ".join("%.3g at N = %.3g" % (t_int[n], n) for n in sizes), per_particle[-1], slope, sizes[-1]))
    print("      extra work w = %.3g n^(-1/3) + %.3g (R - 1) (residual rms %.3f)" % (
        g[0], g[1], g_rms))
    print("      bytes b = %.3g n^(2/3) (King models) + %.3g (R - 1) (uniform cubes, R >= 8); residual rms %.2g of the mean" % (
        beta[0], beta[1], beta_rms))
    print("      exchange CPU x = %.3g n^(2/3) (King models) + %.3g (R - 1) s (uniform cubes, R >= 8); residual rms %.2g of the mean" % (
        k[0], k[1], k_rms))
    print("      a concentrated system, both terms over the King models alone: bytes %.3g n^(2/3) + %.3g (R - 1), "
          "exchange CPU %.3g n^(2/3) + %.3g (R - 1) s; residual rms %.2g and %.2g of the mean" % (
              beta_c[0], beta_c[1], k_c[0], k_c[1], beta_c_rms, k_c_rms))
    print("check, the King models: bytes and exchange CPU per process and computation, model / measured")
    for r in split:
        print("  N = %-8.3g R = %-3d bytes %.3g / %.3g   exchange CPU %.3g / %.3g s" % (
            r["N"], r["R"], bytes_sent(r["N"], r["R"]), r["bytes_sent"] / r["R"] / r["computations"],
            exchange_cpu(r["N"], r["R"]), r["exchange_cpu_s"] / r["computations"]))
    for r in split:
        if r["R"] == 2:
            c, m = T(r["N"], 2)
            print("check, 2 processes, N = %.3g: model %.2f s per computation (network as assumed), measured %.2f s "
                  "(rank 0's gravity walk, %.2f s of it in calls between the processes)" % (
                      r["N"], c + m, r["gravity_walk_s"] / r["computations"], r["communication_s"] / r["computations"]))
    print("predicted (bandwidth %.3g B/s per process, latency %.3g s):" % (a.bandwidth, a.latency))
    print("  N        R     particles/process  compute s  exchange s  network s  efficiency  concentrated")
    never = lambda R: R if R else "> 65536"
    for n_total in (1e6, 1e7, 1e8):
        for R in (2, 8, 64, 512):
            c, m = T(n_total, R)
            print("  %-8.3g %-5d %-18.3g %-10.3g %-11.3g %-10.3g %-11.2f %.2f" % (
                n_total, R, n_total / R, c, exchange_cpu(n_total, R), m, efficiency(n_total, R),
                efficiency(n_total, R, k_c, beta_c)))
        print("  N = %.3g: efficiency falls below 0.8 at R = %s (a concentrated system: R = %s)" % (
            n_total, never(falls_below(n_total)), never(falls_below(n_total, k_c, beta_c))))
    if a.sph:
        sph_model(read_table(a.sph), T, a)


def read_table(path):
    def value(v):
        try:
            return float(v)
        except ValueError:
            return v  # a name (the mass model)
    with open(path) as f:
        return [{k: value(v) for k, v in r.items()} for r in csv.DictReader(f)]


def least_squares(rows, columns, value, relative=True):
    """The fit of value(r) to the columns(r) terms, and its rms residual (over the mean)."""
    A = np.array([columns(r) for r in rows])
    y = np.array([value(r) for r in rows])
    c, *_ = np.linalg.lstsq(A, y, rcond=None)
    rms = float(np.sqrt(np.mean((A @ c - y) ** 2)))
    return c, rms / np.mean(y) if relative else rms


def sph_model(rows, T_gravity, a):
    """The SPH halo's terms, and the predictions for runs whose particles are all gas."""
    one = {r["N"]: r for r in rows if r["R"] == 1}
    sizes = sorted(one)
    several = [r for r in rows if r["R"] > 1]
    per = lambda r, key: r[key] / r["R"] / r["computations"]  # per process and computation
    n_of = lambda r: r["N"] / r["R"]
    t_per = {n: one[n]["sph_s"] / one[n]["computations"] / n for n in sizes}
    t_sph = float(np.mean(list(t_per.values())))
    # The halo's bytes and CPU go with its ghosts (the boxes go only to the processes they may
    # reach), and the ghosts with a domain's surface once other domains surround it (R >= 4).
    ghosts = lambda r: per(r, "ghosts_received")
    eta, eta_rms = least_squares(several, lambda r: [ghosts(r)], lambda r: per(r, "sph_bytes_sent"))
    # The CPU column is already the mean over processes.
    h, h_rms = least_squares(several, lambda r: [ghosts(r)], lambda r: r["sph_exchange_cpu_s"] / r["computations"])
    surrounded = [r for r in several if r["R"] >= 4]
    gamma, gamma_rms = least_squares(surrounded, lambda r: [n_of(r) ** (2 / 3)], ghosts)

    def halo(n_total, R):
        if R == 1:
            return 0.0, 0.0
        g = gamma[0] * (n_total / R) ** (2 / 3)
        return h[0] * g, eta[0] * g

    def T(n_total, R):
        x, b = halo(n_total, R)
        return t_sph * n_total / R + x, b / a.bandwidth + 6 * (R - 1) * a.latency

    print()
    print("SPH halo, measured per process and computation (Evrard spheres, every particle gas and active):")
    print("  N        R   halo bytes   ghosts   ghosts/own   halo exchange CPU s   communication s")
    for r in several:
        print("  %-8.3g %-3d %-12.3g %-8.3g %-12.3f %-21.3g %.3g" % (
            r["N"], r["R"], per(r, "sph_bytes_sent"), per(r, "ghosts_received"),
            per(r, "ghosts_received") / n_of(r) / 2,  # per exchange: two a computation, density and forces
            r["sph_exchange_cpu_s"] / r["computations"], r["communication_s"] / r["computations"]))
    print("fits: t_sph = %.3g s per gas particle (%s)" % (
        t_sph, ", ".join("%.3g at N = %.3g" % (t_per[n], n) for n in sizes)))
    print("      ghosts g = %.3g n^(2/3) per computation, R >= 4 (residual rms %.2g of the mean)" % (gamma[0], gamma_rms))
    print("      halo bytes b_h = %.3g g (residual rms %.2g of the mean)" % (eta[0], eta_rms))
    print("      halo exchange CPU x_h = %.3g g s (residual rms %.2g of the mean)" % (h[0], h_rms))
    for r in several:
        if r["R"] == 2 and r["N"] in one:
            c, m = T(r["N"], 2)
            print("check, 2 processes, N = %.3g: model %.3f s of SPH per computation (network as assumed), "
                  "measured %.3f s (rank 0's SPH passes)" % (r["N"], c + m, r["sph_s"] / r["computations"]))
    print("predicted for runs of gas only (gravity and SPH; bandwidth %.3g B/s per process, latency %.3g s):" % (
        a.bandwidth, a.latency))
    print("  N        R     particles/process  compute s  halo exchange s  network s  efficiency  without SPH")

    def both(n_total, R):
        cg, mg = T_gravity(n_total, R)
        cs, ms = T(n_total, R)
        return cg + cs, mg + ms

    def efficiency(n_total, R, model):
        c1, m1 = model(n_total, 1)
        c, m = model(n_total, R)
        return (c1 + m1) / (R * (c + m))

    for n_total in (1e6, 1e7, 1e8):
        for R in (2, 8, 64, 512):
            c, m = both(n_total, R)
            print("  %-8.3g %-5d %-18.3g %-10.3g %-16.3g %-10.3g %-11.2f %.2f" % (
                n_total, R, n_total / R, c, halo(n_total, R)[0], m, efficiency(n_total, R, both),
                efficiency(n_total, R, T_gravity)))
        below = next((R for R in (2 ** e for e in range(1, 17)) if efficiency(n_total, R, both) < 0.8), None)
        print("  N = %.3g, gas: efficiency falls below 0.8 at R = %s" % (n_total, below if below else "> 65536"))


if __name__ == "__main__":
    main()
