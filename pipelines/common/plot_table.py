"""Plots columns of a protogal CSV table as a PNG (e.g. a rotation curve from
protogal-rotcurve, hot-gas fractions from protogal-hotgas, largest.csv from protogal-fof).
The table's comment lines (what it is, its units) become the figure's caption.

Usage: plot_table.py TABLE.csv X Y[,Y...] OUT.png [--logx] [--logy]
  e.g. plot_table.py vc.csv r_kpc vc_all,vc_gas,vc_dm vc.png
       plot_table.py hot.csv redshift hot_fraction hot.png
"""
import os
import sys
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import protocsv  # noqa: E402

args = [a for a in sys.argv[1:] if not a.startswith("--")]
if len(args) != 4:
    raise SystemExit(__doc__)
table, x, ys, out = args
comments, _, _ = protocsv.read(table)
fig, ax = plt.subplots(figsize=(6.4, 4.8))
for y in ys.split(","):
    ax.plot(protocsv.column(table, x), protocsv.column(table, y), "o-", ms=3, label=y)
if "--logx" in sys.argv:
    ax.set_xscale("log")
if "--logy" in sys.argv:
    ax.set_yscale("log")
ax.set_xlabel(x)
ax.legend(fontsize=8)
ax.set_title(os.path.basename(table), fontsize=9)
fig.text(0.01, 0.01, "\n".join(textwrap.wrap(" | ".join(comments), 120)[:4]), fontsize=6, va="bottom")
fig.subplots_adjust(bottom=0.25)
protocsv.save_figure(fig, out)
