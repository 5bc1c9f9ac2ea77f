#!/usr/bin/env bash
# protogal-massfunction on a catalogue another code wrote: a GADGET-4 fof_tab (float32
# GroupMass, int32 GroupLen, cosmology and units only in /Parameters, lengths in Mpc/h and
# masses in 1e10 Msun/h) of a 100 Mpc/h box. Checks: every halo of >= 100 particles is
# counted once, the masses come out in Msun/h (a group of 5.0e13 Msun/h in its bin), the box
# in Mpc/h (dn/dln M = N / (V dln M)), and the fits' sigma(M) are those of the ICs' spectrum.
# Usage: foreign_catalogue.sh BIN_DIR
source "$(dirname "$0")/script_setup.sh" "$1"
cd "$work"
"$py" - <<'PY'
import h5py, numpy as np
rng = np.random.default_rng(3)
length = np.concatenate([rng.integers(20, 2000, 300), [5000]]).astype(np.int32)
mass = (length * 1e-3 * 1.0).astype(np.float32)  # 1e7 Msun/h particles, in 1e10 Msun/h
mass[-1] = 5000.0  # 5e13 Msun/h
with h5py.File("fof_tab_042.hdf5", "w") as f:
    h = f.create_group("Header")
    for k, v in {"Ngroups_Total": len(length), "Ngroups_ThisFile": len(length), "Nsubhalos_Total": 0,
                 "NumFiles": 1, "BoxSize": 100.0, "Time": 1.0, "Redshift": 0.0}.items():
        h.attrs[k] = v
    p = f.create_group("Parameters")
    for k, v in {"Omega0": 0.3, "OmegaLambda": 0.7, "OmegaBaryon": 0.045, "HubbleParam": 0.7,
                 "UnitLength_in_cm": 3.085678e24, "UnitMass_in_g": 1.989e43, "UnitVelocity_in_cm_per_s": 1e5,
                 "ComovingIntegrationOn": 1}.items():
        p.attrs[k] = v
    g = f.create_group("Group")
    g.create_dataset("GroupMass", data=mass)
    g.create_dataset("GroupLen", data=length)
np.save("length.npy", length)
PY
"$bin/protogal-massfunction" -q fof_tab_042.hdf5 -o mf.csv -P MassFunction:warren_correction=false
"$py" - "$here" <<'PY'
import os, sys
import numpy as np
sys.path.insert(0, sys.argv[1])
sys.path.insert(0, os.path.join(sys.argv[1], "..", "pipelines", "common"))
from checks import check, finish
import protocsv
notes, cols, rows = protocsv.read("mf.csv")
c = {n: np.array([r[cols.index(n)] for r in rows]) for n in cols}
length = np.load("length.npy")
check(f"every halo of >= 100 particles counted once: {int(c['N'].sum())} of {int((length >= 100).sum())}",
      int(c["N"].sum()) == int((length >= 100).sum()))
last = len(rows) - 1
check(f"masses in Msun/h: the 5e13 group alone in the last bin ({c['M_mean'][last]:.4g})",
      c["N"][last] == 1 and abs(c["M_mean"][last] / 5e13 - 1) < 1e-3)
dlnm = np.log(c["M_hi"] / c["M_lo"])
check("dn/dln M = N / (V dln M) with V = (100 Mpc/h)^3",
      np.allclose(c["dn_dlnM"], c["N"] / 1e6 / dlnm, rtol=1e-12))
check(f"sigma(5e13 Msun/h) of the default spectrum at z = 0: {c['sigma'][last]:.4f} (between 0.9 and 1.2)",
      0.9 < c["sigma"][last] < 1.2)
finish()
PY
