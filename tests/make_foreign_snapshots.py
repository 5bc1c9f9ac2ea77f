"""Writes one known system in the snapshot layouts of other codes, for tests/foreign_snapshots.sh.

The system (physical units): a uniform sphere of radius 50 kpc holding 2000 dark-matter
particles (1e11 Msun) and 1000 gas particles (1e10 Msun), half of the gas at 1e6 K and half
at 1e3 K, everything moving with a peculiar velocity of (100, 0, 0) km/s, at z = 1 in a
flat LCDM cosmology (Omega0 0.3, OmegaLambda 0.7, h 0.7), centred at (500, 600, 700)
comoving kpc/h in a periodic box of 2000 kpc/h. Known answers: one FoF group of 3000
particles and 1.1e11 Msun; V_c(80 kpc) = (G 1.1e11 Msun / 80 kpc)^1/2 = 76.92 km/s; a hot
(T > 3e4 K) gas fraction of 1/2; the whole mass inside a 200 kpc map frame.

Variants: gadget4.hdf5 (uint64 counts, no HighWord or flags, cosmology only in /Parameters,
a_scaling/h_scaling attributes), gadget2.hdf5 (HighWord counts, Flag_*, cosmology in the
Header, MassTable masses for the dark matter, ElectronAbundance), gadget2_multi.{0,1}.hdf5
(the same in two pieces), swift.hdf5 (Code "SWIFT", /Units and /Cosmology, plural names,
h-free Mpc and 1e10 Msun, peculiar velocities without sqrt(a)), binary1_le (SnapFormat 1,
little-endian, float32, 32-bit IDs) and binary2_be (SnapFormat 2, big-endian, 64-bit IDs).

Usage: make_foreign_snapshots.py OUT_DIR
"""
import os
import struct
import sys

import h5py
import numpy as np

out = sys.argv[1]
os.makedirs(out, exist_ok=True)
rng = np.random.default_rng(17)
z, h, om, ol = 1.0, 0.7, 0.3, 0.7
a = 1 / (1 + z)
R = 50.0  # kpc physical
centre = np.array([500.0, 600.0, 700.0])  # comoving kpc/h
box = 2000.0
n_dm, n_gas = 2000, 1000


def ball(n):
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    return d * (R * rng.uniform(size=n) ** (1 / 3))[:, None]


x_dm, x_gas = ball(n_dm), ball(n_gas)  # physical kpc about the centre
# GADGET numbers: comoving kpc/h, 1e10 Msun/h, v_pec / sqrt(a), u in (km/s)^2.
pos = {0: centre + x_gas / a * h, 1: centre + x_dm / a * h}
mass = {0: np.full(n_gas, 1e10 / n_gas / 1e10 * h), 1: np.full(n_dm, 1e11 / n_dm / 1e10 * h)}
vel = {t: np.tile([100.0 / np.sqrt(a), 0, 0], (len(pos[t]), 1)) for t in (0, 1)}
kB, mp = 1.380649e-16, 1.67262192e-24
hot = np.arange(n_gas) % 2 == 0
u = np.where(hot, kB * 1e6 / (2 / 3 * 0.59 * mp), kB * 1e3 / (2 / 3 * 1.22 * mp)) / 1e10
ne = np.where(hot, 1.158, 0.0)
hsml = np.full(n_gas, 8.0)  # comoving kpc/h (support 2h)
ids = {0: np.arange(1, n_gas + 1), 1: np.arange(n_gas + 1, n_gas + n_dm + 1)}
units = dict(UnitLength_in_cm=3.085678e21, UnitMass_in_g=1.989e43, UnitVelocity_in_cm_per_s=1e5)


def gadget_hdf5(path, style, parts=((0, n_gas, 0, n_dm),), ifile=0, nfiles=1):
    g0, g1, d0, d1 = parts[ifile]
    with h5py.File(path, "w") as f:
        hd = f.create_group("Header")
        this = np.array([g1 - g0, d1 - d0, 0, 0, 0, 0])
        tot = np.array([n_gas, n_dm, 0, 0, 0, 0])
        if style == "gadget4":
            hd.attrs["NumPart_ThisFile"] = this.astype(np.uint64)
            hd.attrs["NumPart_Total"] = tot.astype(np.uint64)
            hd.attrs["MassTable"] = np.zeros(6)
        else:
            hd.attrs["NumPart_ThisFile"] = this.astype(np.uint32)
            hd.attrs["NumPart_Total"] = tot.astype(np.uint32)
            hd.attrs["NumPart_Total_HighWord"] = np.zeros(6, dtype=np.uint32)
            hd.attrs["MassTable"] = np.array([0, mass[1][0], 0, 0, 0, 0])
            for flag in ("Flag_Sfr", "Flag_Cooling", "Flag_Feedback", "Flag_StellarAge", "Flag_Metals"):
                hd.attrs[flag] = np.int32(0)
            hd.attrs["Omega0"], hd.attrs["OmegaLambda"], hd.attrs["HubbleParam"] = om, ol, h
        hd.attrs["Time"], hd.attrs["Redshift"], hd.attrs["BoxSize"] = a, z, box
        hd.attrs["NumFilesPerSnapshot"] = np.int32(nfiles)
        if style == "gadget4":
            p = f.create_group("Parameters")
            p.attrs["Omega0"], p.attrs["OmegaLambda"], p.attrs["HubbleParam"] = om, ol, h
            p.attrs["OmegaBaryon"], p.attrs["BoxSize"], p.attrs["ComovingIntegrationOn"] = 0.045, box, 1
            for k, v in units.items():
                p.attrs[k] = v
            f.create_group("Config")
        for t, (lo, hi) in ((0, (g0, g1)), (1, (d0, d1))):
            g = f.create_group(f"PartType{t}")
            sl = slice(lo, hi)
            for name, data, ascale in (("Coordinates", pos[t][sl], 1.0), ("Velocities", vel[t][sl], 0.5)):
                ds = g.create_dataset(name, data=data.astype(np.float32 if style != "gadget4" else np.float64))
                if style == "gadget4":
                    ds.attrs["a_scaling"], ds.attrs["h_scaling"] = ascale, (-1.0 if name == "Coordinates" else 0.0)
            g["ParticleIDs"] = ids[t][sl].astype(np.uint64 if style == "gadget4" else np.uint32)
            if t == 0 or style == "gadget4":
                g["Masses"] = mass[t][sl]
            if t == 0:
                g["InternalEnergy"] = u[sl]
                g["SmoothingLength"] = hsml[sl]
                g["Density"] = np.full(hi - lo, 1.0)
                if style == "gadget2":
                    g["ElectronAbundance"] = ne[sl]


gadget_hdf5(os.path.join(out, "gadget4.hdf5"), "gadget4")
gadget_hdf5(os.path.join(out, "gadget2.hdf5"), "gadget2")
halves = ((0, n_gas // 2, 0, n_dm // 2), (n_gas // 2, n_gas, n_dm // 2, n_dm))
for k in (0, 1):
    gadget_hdf5(os.path.join(out, f"gadget2_multi.{k}.hdf5"), "gadget2", halves, k, 2)

# SWIFT: h-free comoving Mpc, 1e10 Msun, km/s, peculiar velocities a dx/dt, support 1.825742 h.
with h5py.File(os.path.join(out, "swift.hdf5"), "w") as f:
    hd = f.create_group("Header")
    hd.attrs["Code"] = np.bytes_("SWIFT")
    hd.attrs["NumPart_ThisFile"] = np.array([n_gas, n_dm, 0, 0, 0, 0], dtype=np.uint64)
    hd.attrs["NumPart_Total"] = np.array([n_gas, n_dm, 0, 0, 0, 0], dtype=np.uint64)
    hd.attrs["NumPart_Total_HighWord"] = np.zeros(6, dtype=np.uint32)
    hd.attrs["MassTable"] = np.zeros(6)
    hd.attrs["Time"] = 5.9  # SWIFT: cosmic time, in internal units
    hd.attrs["Redshift"], hd.attrs["Scale-factor"] = z, a
    hd.attrs["BoxSize"] = np.full(3, box / h / 1000)
    hd.attrs["NumFilesPerSnapshot"] = np.int32(1)
    c = f.create_group("Cosmology")
    c.attrs["Cosmological run"] = np.array([1])
    c.attrs["Omega_m"], c.attrs["Omega_lambda"], c.attrs["Omega_b"] = [om], [ol], [0.045]
    c.attrs["h"], c.attrs["Redshift"] = [h], [z]
    un = f.create_group("Units")
    un.attrs["Unit length in cgs (U_L)"] = [3.085678e24]
    un.attrs["Unit mass in cgs (U_M)"] = [1.989e43]
    un.attrs["Unit time in cgs (U_t)"] = [3.085678e24 / 1e5]
    f.create_group("Policy")
    for t in (0, 1):
        g = f.create_group(f"PartType{t}")
        g["Coordinates"] = pos[t] / h / 1000
        g["Velocities"] = vel[t] * np.sqrt(a)
        g["ParticleIDs"] = ids[t].astype(np.uint64)
        g["Masses"] = mass[t] / h
        if t == 0:
            g["InternalEnergies"] = u
            g["SmoothingLengths"] = hsml / h / 1000 * 2 / 1.825742
            g["Densities"] = np.full(n_gas, 1.0)


def record(f, payload, endian):
    f.write(struct.pack(endian + "I", len(payload)))
    f.write(payload)
    f.write(struct.pack(endian + "I", len(payload)))


def binary(path, fmt, endian, id_type):
    hdr = struct.pack(endian + "6I", n_gas, n_dm, 0, 0, 0, 0)
    hdr += struct.pack(endian + "6d", 0, 0, 0, 0, 0, 0)
    hdr += struct.pack(endian + "dd", a, z) + struct.pack(endian + "ii", 0, 0)
    hdr += struct.pack(endian + "6I", n_gas, n_dm, 0, 0, 0, 0) + struct.pack(endian + "ii", 0, 1)
    hdr += struct.pack(endian + "4d", box, om, ol, h) + struct.pack(endian + "ii", 0, 0)
    hdr += struct.pack(endian + "6I", 0, 0, 0, 0, 0, 0)
    hdr += b"\0" * (256 - len(hdr))
    dt = np.dtype(np.float32).newbyteorder(endian)
    blocks = [("HEAD", hdr),
              ("POS ", np.concatenate([pos[0], pos[1]]).astype(dt).tobytes()),
              ("VEL ", np.concatenate([vel[0], vel[1]]).astype(dt).tobytes()),
              ("ID  ", np.concatenate([ids[0], ids[1]]).astype(np.dtype(id_type).newbyteorder(endian)).tobytes()),
              ("MASS", np.concatenate([mass[0], mass[1]]).astype(dt).tobytes()),
              ("U   ", u.astype(dt).tobytes()),
              ("RHO ", np.ones(n_gas).astype(dt).tobytes()),
              ("HSML", hsml.astype(dt).tobytes())]
    with open(path, "wb") as f:
        for label, payload in blocks:
            if fmt == 2:
                record(f, label.encode() + struct.pack(endian + "I", len(payload) + 8), endian)
            record(f, payload, endian)


binary(os.path.join(out, "binary1_le"), 1, "<", np.uint32)
binary(os.path.join(out, "binary2_be"), 2, ">", np.uint64)
