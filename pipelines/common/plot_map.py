"""Renders a protogal-map FITS file as a PNG: one row per species (gas, dark matter), the
x-y, x-z and y-z views side by side, log surface density in M_sun/kpc^2 with axes in
physical kpc from the WCS. With --snapshot SNAP (a protogal snapshot, the one projected)
each species gets a second row of particle positions in the same frames (paper Figs. 7-8).

Usage: plot_map.py MAP.fits OUT.png [TITLE] [--snapshot SNAP.hdf5]
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from astropy.io import fits  # noqa: E402
from astropy.wcs import WCS  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import protocsv  # noqa: E402


def particle_positions(snap, species):
    """Physical kpc positions of a species (GAS: type 0; DM: the other types) of our snapshot."""
    import h5py

    with h5py.File(snap, "r") as f:
        hdr, prm = f["Header"].attrs, f["Parameters"].attrs
        cosmo = hdr.get("Omega0", 0) > 0 and hdr.get("Redshift", 0) > 0
        a = 1 / (1 + hdr["Redshift"]) if cosmo else 1.0
        h = hdr.get("HubbleParam", 1.0) if hdr.get("Omega0", 0) > 0 else 1.0
        kpc = prm["UnitLength_in_cm"] / 3.0856775814913673e21 * a / h
        types = [0] if species == "GAS" else [t for t in range(1, 6) if f"PartType{t}" in f]
        return np.concatenate([f[f"PartType{t}/Coordinates"][:] for t in types]) * kpc


def main(path, out, title=None, snap=None):
    with fits.open(path) as hdul:
        images = [h for h in hdul[1:] if h.data is not None]
        species = sorted({h.header["EXTNAME"].split("_")[0] for h in images}, key=lambda s: s != "GAS")
        rows = len(species) * (2 if snap else 1)
        fig, axes = plt.subplots(rows, 3, figsize=(12, 4 * rows), squeeze=False)
        centre = np.array([hdul[0].header.get(k, 0.0) for k in ("CENTERX", "CENTERY", "CENTERZ")])
        half = 0.5 * hdul[0].header.get("FRAME", 0.0)
        depth = 0.5 * hdul[0].header.get("DEPTH", 2 * half)
        for k, sp in enumerate(species):
            row = k * (2 if snap else 1)
            views = [h for h in images if h.header["EXTNAME"].startswith(sp + "_")]
            positive = np.concatenate([v.data[v.data > 0].ravel() for v in views] + [np.array([1.0])])
            vmax = np.log10(positive.max())
            vmin = vmax - 4
            for col, h in enumerate(views):
                w = WCS(h.header)
                n = h.data.shape[0]
                (x0, y0), (x1, y1) = w.wcs_pix2world([[-0.5, -0.5], [n - 0.5, n - 0.5]], 0)
                ax = axes[row][col]
                with np.errstate(divide="ignore"):
                    im = ax.imshow(np.log10(h.data), origin="lower", extent=[x0, x1, y0, y1], vmin=vmin, vmax=vmax,
                                   cmap="magma" if sp == "GAS" else "viridis")
                view = h.header["EXTNAME"][-2:].lower()  # e.g. "xy": image axes u, v
                ax.set_xlabel(f"{view[0]} [kpc]")
                ax.set_ylabel(f"{view[1]} [kpc]")
                ax.set_title(f"{'gas' if sp == 'GAS' else 'dark matter'}, {h.header['EXTNAME'][-2:].lower()}")
            fig.colorbar(im, ax=list(axes[row]), label=r"log$_{10}$ $\Sigma$ [M$_\odot$ kpc$^{-2}$]", shrink=0.8)
            if snap:
                x = particle_positions(snap, sp) - centre
                for col, h in enumerate(views):
                    view = h.header["EXTNAME"][-2:].lower()
                    iu, iv = "xyz".index(view[0]), "xyz".index(view[1])
                    iw = 3 - iu - iv
                    sel = (np.abs(x[:, iu]) < half) & (np.abs(x[:, iv]) < half) & (np.abs(x[:, iw]) < depth)
                    ax = axes[row + 1][col]
                    ax.plot(x[sel, iu] + centre[iu], x[sel, iv] + centre[iv], ",", color="k")
                    ax.set_xlim(centre[iu] - half, centre[iu] + half)
                    ax.set_ylim(centre[iv] - half, centre[iv] + half)
                    ax.set_aspect("equal")
                    ax.set_xlabel(f"{view[0]} [kpc]")
                    ax.set_ylabel(f"{view[1]} [kpc]")
                    ax.set_title(f"{'gas' if sp == 'GAS' else 'dark matter'} particles, {view} ({int(sel.sum())})")
        z = hdul[0].header.get("REDSHIFT", 0.0)
        fig.suptitle(f"{title or os.path.basename(path)}: z = {z:.2f}, {hdul[0].header.get('FRAME', 0):g} kpc frames")
        protocsv.save_figure(fig, out)


if __name__ == "__main__":
    argv = sys.argv[1:]
    snapshot = None
    if "--snapshot" in argv:
        i = argv.index("--snapshot")
        snapshot = argv[i + 1]
        del argv[i:i + 2]
    if len(argv) not in (2, 3):
        raise SystemExit(__doc__)
    main(argv[0], argv[1], argv[2] if len(argv) > 2 else None, snapshot)
