"""Renders a protogal-map FITS file as a PNG: one row per species (gas, dark matter), the
x-y, x-z and y-z views side by side, log surface density in M_sun/kpc^2 with axes in
physical kpc from the WCS.

Usage: plot_map.py MAP.fits OUT.png [TITLE]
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


def main(path, out, title=None):
    with fits.open(path) as hdul:
        images = [h for h in hdul[1:] if h.data is not None]
        species = sorted({h.header["EXTNAME"].split("_")[0] for h in images}, key=lambda s: s != "GAS")
        fig, axes = plt.subplots(len(species), 3, figsize=(12, 4 * len(species)), squeeze=False)
        for row, sp in enumerate(species):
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
        z = hdul[0].header.get("REDSHIFT", 0.0)
        fig.suptitle(f"{title or os.path.basename(path)}: z = {z:.2f}, {hdul[0].header.get('FRAME', 0):g} kpc frames")
        protocsv.save_figure(fig, out)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else None)
