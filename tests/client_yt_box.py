"""Client test: a periodic box from protogal-ics cdm-box, opened by yt as a cosmological,
periodic dataset with no extra arguments, and protogal-power's P(k) of it against an
independent numpy estimate (a cloud-in-cell mesh, its window divided out; not nearest-grid-
point, which on a lattice sitting on its cell edges is all noise).

Usage: client_yt_box.py ICS.hdf5 POWER.csv
"""
import os
import sys

import h5py
import numpy as np
import yt
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import check, finish  # noqa: E402

yt.set_log_level(40)
path, power_csv = sys.argv[1], sys.argv[2]
with h5py.File(path, "r") as f:
    hdr = dict(f["Header"].attrs)
    box = float(hdr["BoxSize"])
    pos = np.concatenate([f[g]["Coordinates"][:] for g in ("PartType0", "PartType1") if g in f])
    mass = np.concatenate([f[g]["Masses"][:] for g in ("PartType0", "PartType1") if g in f])

ds = yt.load(path)
check("yt: a cosmological simulation", bool(ds.cosmological_simulation))
check("yt: periodic on every axis", all(ds.periodicity))
check("yt: the domain is the box", np.allclose(ds.domain_right_edge.to("code_length").d, box, rtol=1e-12)
      and np.allclose(ds.domain_left_edge.d, 0))
check("yt: its cosmology", abs(ds.omega_matter - hdr["Omega0"]) < 1e-12 and abs(ds.hubble_constant - hdr["HubbleParam"]) < 1e-12)
check("yt: its redshift", abs(ds.current_redshift - hdr["Redshift"]) < 1e-9)
ad = ds.all_data()
check("yt: every particle", len(ad["all", "particle_mass"]) == len(pos))
check("every position inside [0, BoxSize)", bool(np.all((pos >= 0) & (pos < box))))

# numpy: CIC on 80^3 cells (not a multiple of the 32 lattice, whose images would add coherently), the window sinc(pi m / n)^4 per axis divided out, no shot noise
# (a lattice is not Poisson), bins of width 2 pi / L as protogal-power's.
n = 80
u = pos / box * n
i0 = np.floor(u).astype(int)
f1 = u - i0
rho = np.zeros((n, n, n))
for corner in range(8):
    o = np.array([(corner >> 2) & 1, (corner >> 1) & 1, corner & 1])
    wgt = mass * np.prod(np.where(o == 1, f1, 1 - f1), axis=1)
    idx = (i0 + o) % n
    np.add.at(rho, (idx[:, 0], idx[:, 1], idx[:, 2]), wgt)
delta = rho / rho.mean() - 1
dk = np.fft.rfftn(delta) / delta.size
m = np.fft.fftfreq(n, 1 / n)
mz = np.arange(n // 2 + 1)
MX, MY, MZ = np.meshgrid(m, m, mz, indexing="ij")
mm = np.sqrt(MX ** 2 + MY ** 2 + MZ ** 2)
win = (np.sinc(MX / n) * np.sinc(MY / n) * np.sinc(MZ / n)) ** 2
L_mpc = box / 1e3  # kpc/h to Mpc/h
p = np.abs(dk) ** 2 * L_mpc ** 3 / win ** 2
w = np.where((MZ == 0) | (MZ == n // 2), 1.0, 2.0)
b = np.floor(mm + 0.5).astype(int) - 1
rows = [line for line in open(power_csv) if not line.startswith("#")]
tab = np.genfromtxt(rows[1:], delimiter=",")
cols = rows[0].strip().split(",")
k_tool, p_tool = tab[:, cols.index("k")], tab[:, cols.index("P")]
worst = 0
for i in range(8):  # k up to 8 k_f, a quarter of the numpy mesh's Nyquist frequency
    sel = b == i
    k_np = np.sum(w[sel] * mm[sel]) / np.sum(w[sel]) * 2 * np.pi / L_mpc
    p_np = np.sum(w[sel] * p[sel]) / np.sum(w[sel])
    j = np.argmin(np.abs(k_tool - k_np))
    check(f"k of bin {i} ({k_np:.4f} h/Mpc) in protogal-power's table", abs(k_tool[j] - k_np) < 1e-6 * k_np)
    worst = max(worst, abs(p_tool[j] / p_np - 1))
    print(f"     bin {i}: k = {k_np:.4f} h/Mpc, P = {p_tool[j]:.5g} (protogal-power), {p_np:.5g} (numpy) (Mpc/h)^3")
check(f"P(k) in (Mpc/h)^3 against numpy, 8 lowest bins (worst {worst:.2%})", worst < 0.03)
finish()
