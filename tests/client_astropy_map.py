"""Client test: astropy (Debian's python3-astropy) reads a protogal-map FITS file and its WCS,
the file maps the species the snapshot has, and the maps hold the mass of the particles
inside the frame to 1%.

Usage: client_astropy_map.py MAP.fits SNAPSHOT.hdf5
"""
import os
import sys

import astropy.units as u
import h5py
import numpy as np
from astropy.io import fits
from astropy.wcs import WCS
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import check, finish  # noqa: E402



path, snap = sys.argv[1], sys.argv[2]
with h5py.File(snap, "r") as f:
    hdr = f["Header"].attrs
    params = f["Parameters"].attrs
    L = params["UnitLength_in_cm"] / 3.0856775814913673e21  # kpc per internal length
    M = params["UnitMass_in_g"] / 1.98847e33                # Msun per internal mass
    species = {"GAS": [0] if "PartType0" in f else [], "DM": [t for t in range(1, 6) if f"PartType{t}" in f]}
    species = {k: v for k, v in species.items() if v}
    data = {k: (np.concatenate([f[f"PartType{t}/Coordinates"][:] for t in v]) * L,
                np.concatenate([f[f"PartType{t}/Masses"][:] for t in v]) * M) for k, v in species.items()}

with fits.open(path) as hdul:
    check(f"three views of each species in the file ({', '.join(species)})",
          len(hdul) == 1 + 3 * len(species) and all(h.data is not None and h.data.ndim == 2 for h in hdul[1:])
          and sorted({h.header["EXTNAME"].split("_")[0] for h in hdul[1:]}) == sorted(species))
    hdul.verify("exception")
    check("checksums", all(h.verify_checksum() == 1 for h in hdul[1:]))
    frame = hdul[0].header["FRAME"]
    depth = hdul[0].header["DEPTH"]
    centre = np.array([hdul[0].header[k] for k in ("CENTERX", "CENTERY", "CENTERZ")])
    for h in hdul[1:]:
        name = h.header["EXTNAME"]
        w = WCS(h.header)
        n = h.data.shape[0]
        check(f"{name}: WCS in kpc", [str(x) for x in w.world_axis_units] == ["kpc", "kpc"])
        view = name.split("_")[1].lower()
        iu, iv = "xyz".index(view[0]), "xyz".index(view[1])
        iw = 3 - iu - iv
        cx, cy = w.wcs_pix2world([[0.5 * (n - 1), 0.5 * (n - 1)]], 0)[0]  # the frame centre, 0-based pixels
        check(f"{name}: frame centre from the WCS", abs(cx - centre[iu]) < 1e-6 * max(1, frame) and
              abs(cy - centre[iv]) < 1e-6 * max(1, frame))
        pix = abs(w.wcs.cdelt[0])
        check(f"{name}: pixel size", abs(pix * n - frame) < 1e-6 * frame)
        check(f"{name}: BUNIT parses", u.Unit(h.header["BUNIT"]) == u.Msun / u.kpc**2)
        x, m = data[name.split("_")[0]]
        d = x - centre
        inside = (np.abs(d[:, iu]) < frame / 2) & (np.abs(d[:, iv]) < frame / 2) & (np.abs(d[:, iw]) < depth / 2)
        total = h.data.astype(np.float64).sum() * pix * pix
        check(f"{name}: map mass {total:.5g} vs particles in the frame {m[inside].sum():.5g} Msun",
              abs(total / m[inside].sum() - 1) < 0.01)
finish()
