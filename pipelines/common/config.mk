# Settings every pipeline Makefile includes: where the protogal executables are and which
# Python runs the plot scripts. Works in the source tree (build/bin) and in an installation
# (PREFIX/share/protogal/pipelines/NAME with the executables in PREFIX/bin).
COMMON := $(dir $(abspath $(lastword $(MAKEFILE_LIST))))
BIN    ?= $(abspath $(dir $(firstword $(wildcard $(COMMON)../../build/bin/protogal-sim \
                                              $(COMMON)../../../../bin/protogal-sim) \
                                   $(COMMON)../../build/bin/protogal-sim)))
# Debian's interpreter has numpy, h5py, matplotlib, yt and astropy (a pyenv python may not).
PYTHON ?= $(shell [ -x /usr/bin/python3 ] && echo /usr/bin/python3 || echo python3)
PY     := PYTHONPATH=$(COMMON) $(PYTHON)
# A launcher put before protogal-sim and protogal-fof (the MPI build), for runs on several
# processes: make small MPIRUN="mpirun -np 4". Empty: one process, threads as OMP_NUM_THREADS.
MPIRUN ?=
