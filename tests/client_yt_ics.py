"""Client test: yt (Debian's python3-yt 4.1.4) opens protogal's cosmological initial conditions.

Usage: client_yt_ics.py LCDM_ICS SCDM_ICS. For the flat LCDM file yt recognises the cosmology
by itself (it needs OmegaLambda != 0): redshift, masses in Msun/h, comoving kpc/h and the
sqrt(a) velocity factor all come from the file. For standard CDM (OmegaLambda = 0) yt turns
cosmology off; the documented workaround (docs/file-formats.md) passes physical units through
unit_base and reads the redshift from ds.parameters.
"""
import os
import sys

import h5py
import numpy as np
import yt
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import check, finish  # noqa: E402

yt.set_log_level(40)


def from_file(path):
    with h5py.File(path, "r") as f:
        hdr = dict(f["Header"].attrs)
        out = {"hdr": hdr}
        for t in (0, 1):
            g = f[f"PartType{t}"]
            o = np.argsort(g["ParticleIDs"][:])
            out[t] = {k: g[k][:][o] for k in ("Coordinates", "Velocities", "Masses")}
    return out


def yt_sorted(ad, ptype, field, units=None):
    ids = ad[ptype, "ParticleIDs"].d.astype(np.uint64)
    v = ad[ptype, field]
    v = v.to(units).d if units else v.d
    return v[np.argsort(ids)]


# Flat LCDM: cosmology detected.
lcdm = sys.argv[1]
f = from_file(lcdm)
h, z = f["hdr"]["HubbleParam"], f["hdr"]["Redshift"]
a = 1.0 / (1.0 + z)
half = float(np.ceil(np.abs(f[1]["Coordinates"]).max() * 1.05))
ds = yt.load(lcdm, bounding_box=[[-half, half]] * 3)
ad = ds.all_data()
check("LCDM: yt sees a cosmological run", ds.cosmological_simulation == 1)
check("LCDM: redshift", abs(ds.current_redshift - z) < 1e-10)
check("LCDM: particle counts", [len(ad[f"PartType{t}", "ParticleIDs"]) for t in (0, 1)] ==
      [len(f[t]["Masses"]) for t in (0, 1)])
for t in (0, 1):
    m = yt_sorted(ad, f"PartType{t}", "particle_mass", "Msun")
    check(f"LCDM: type {t} masses (1e10 Msun/h)", np.allclose(m, f[t]["Masses"] * 1e10 / h, rtol=1e-6))
    x = yt_sorted(ad, f"PartType{t}", "particle_position", "kpc")
    check(f"LCDM: type {t} physical positions a x / h", np.allclose(x, f[t]["Coordinates"] * a / h, rtol=1e-6, atol=1e-9))
    v = yt_sorted(ad, f"PartType{t}", "particle_velocity", "km/s")
    check(f"LCDM: type {t} peculiar velocities sqrt(a) v_file", np.allclose(v, f[t]["Velocities"] * np.sqrt(a), rtol=1e-6, atol=1e-9))

# Standard CDM: yt switches cosmology off; pass the units explicitly.
scdm = sys.argv[2]
f = from_file(scdm)
h, z = f["hdr"]["HubbleParam"], f["hdr"]["Redshift"]
a = 1.0 / (1.0 + z)
half = float(np.ceil(np.abs(f[1]["Coordinates"]).max() * 1.05))
ds = yt.load(scdm, bounding_box=[[-half, half]] * 3,
             unit_base={"length": (a / h, "kpc"), "mass": (1e10 / h, "Msun"), "velocity": (np.sqrt(a), "km/s")})
ad = ds.all_data()
check("SCDM: redshift from ds.parameters", abs(ds.parameters["Redshift"] - z) < 1e-10)
total = sum(ad[f"PartType{t}", "particle_mass"].to("Msun").d.sum() for t in (0, 1))
check("SCDM: total mass 9.0e11 Msun (docs/physics.md#cdm-proto-galaxy)", abs(total / 9.0e11 - 1) < 0.01)
for t in (0, 1):
    x = yt_sorted(ad, f"PartType{t}", "particle_position", "kpc")
    check(f"SCDM: type {t} physical positions", np.allclose(x, f[t]["Coordinates"] * a / h, rtol=1e-6, atol=1e-9))
    v = yt_sorted(ad, f"PartType{t}", "particle_velocity", "km/s")
    check(f"SCDM: type {t} peculiar velocities", np.allclose(v, f[t]["Velocities"] * np.sqrt(a), rtol=1e-6, atol=1e-9))
finish()
