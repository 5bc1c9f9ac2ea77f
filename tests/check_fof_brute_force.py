"""Checks the catalogues of mpi_fof.sh: every process count gives the bits of the run
without mpirun, and the groups are those of a brute-force friends-of-friends of the
snapshot (scipy's k-d tree, periodic where the box is): dark matter linked closer than the
catalogue's linking length, gas attached to its nearest dark-matter particle within it
(ties to the smaller index), groups of at least min_length members.

Usage: check_fof_brute_force.py SNAPSHOT_PIECE DIR MIN_LENGTH   (DIR/alone, DIR/np1, np2, np4)
"""
import glob
import re
import sys

import h5py
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

piece, top, min_length = sys.argv[1], sys.argv[2], int(sys.argv[3])
prefix = re.sub(r"\.[0-9]+\.hdf5$", "", piece)
files = sorted(glob.glob(prefix + ".*.hdf5"), key=lambda n: int(n.split(".")[-2]))
pos = {0: [], 1: []}
ids = {0: [], 1: []}
for name in files:
    with h5py.File(name, "r") as f:
        box = float(f["Header"].attrs["BoxSize"])
        for t in (0, 1):
            if f"PartType{t}" in f:
                pos[t].append(f[f"PartType{t}/Coordinates"][()].astype(np.float64))
                ids[t].append(f[f"PartType{t}/ParticleIDs"][()])
pos = {t: np.concatenate(v) for t, v in pos.items()}
ids = {t: np.concatenate(v) for t, v in ids.items()}
if box > 0:
    pos = {t: np.mod(v, box) for t, v in pos.items()}

tab = glob.glob(f"{top}/alone/fof_tab_*[0-9].hdf5")
tab = [t for t in tab if not t.endswith(".0.hdf5")][0]
name = tab.split("/")[-1]
ok = True


def datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda n, o: out.__setitem__(n, o[()]) if isinstance(o, h5py.Dataset) and
                     not n.startswith("Parameters") else None)
        out["Header"] = dict(f["Header"].attrs)
    return out


ref = datasets(tab)
for np_ in (1, 2, 4):
    other = datasets(f"{top}/np{np_}/{name}")
    differ = [k for k in ref if k != "Header" and not np.array_equal(ref[k], other.get(k))]
    differ += [f"Header/{k}" for k, v in ref["Header"].items() if not np.array_equal(v, other["Header"].get(k))]
    ok &= not differ
    print(("ok  " if not differ else "FAIL") + f" {top}: {np_} processes give the bits of the run without mpirun"
          + (f" (differ: {differ})" if differ else ""))

l = float(ref["Header"]["LinkingLength"])
kw = {"boxsize": box} if box > 0 else {}
tree = cKDTree(pos[1], **kw)
pairs = tree.query_pairs(l, output_type="ndarray")
pairs = pairs[np.linalg.norm(((pos[1][pairs[:, 0]] - pos[1][pairs[:, 1]] + 0.5 * box) % box - 0.5 * box)
                             if box > 0 else pos[1][pairs[:, 0]] - pos[1][pairs[:, 1]], axis=1) < l]
n = len(pos[1])
_, comp = connected_components(coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n)),
                               directed=False)
d, k = tree.query(pos[0], k=8, distance_upper_bound=l)
gas_comp = np.full(len(pos[0]), -1)
for i in range(len(pos[0])):
    near = [(d[i, j], k[i, j]) for j in range(8) if np.isfinite(d[i, j]) and d[i, j] < l]
    if near:
        gas_comp[i] = comp[min(near)[1]]
members = {}
for i, c in enumerate(comp):
    members.setdefault(c, set()).add(int(ids[1][i]))
for i, c in enumerate(gas_comp):
    if c >= 0:
        members[c].add(int(ids[0][i]))
expected = sorted((frozenset(m) for m in members.values() if len(m) >= min_length), key=lambda s: (-len(s), min(s)))
got = []
offsets = np.concatenate([[0], np.cumsum(ref["Group/GroupLen"])]).astype(np.int64)
for g in range(len(ref["Group/GroupLen"])):
    got.append(frozenset(int(x) for x in ref["IDs/ID"][offsets[g]:offsets[g + 1]]))
same = set(got) == set(expected)
ok &= same and len(got) > 1
print(("ok  " if same else "FAIL") + f" {top}: {len(got)} groups of at least {min_length}, as brute force finds "
      f"({len(expected)}; linking length {l:g}{', periodic' if box > 0 else ', isolated'})")
sys.exit(0 if ok else 1)
