# A periodic LCDM box (issue 16; docs/physics.md#periodic-boxes, #treepm, #periodic-sph,
# #power-spectrum, #mass-function), z = 49 to 0, gas without cooling (GAS=false: dark matter only).
#   make small   2 x 32^3 in 25 Mpc/h                        -> out-small/
#   make paper   64^3 dark matter in 100 Mpc/h (SEED=...)     -> out-paper/
#   make paper-gas  2 x 64^3 in 100 Mpc/h                     -> out-paper-gas/
#   make tiny    2 x 16^3 in 50 Mpc/h (a CI-sized chain)       -> out-tiny/
# Products: power_NNNN.csv (P(k) of every output), fig_power.png (against the linear theory
# D(a)^2 P_ICs), growth.csv (the largest modes' growth against D^2), fof/ (FoF b = 0.2
# catalogue of z = 0), massfunction.csv and fig_massfunction.png (dn/dln M of halos of at
# least MIN_PARTICLES against Warren et al. 2006 and Sheth & Tormen 1999), with gas
# gas.csv and fig_gas.png (the mean gas temperature against its adiabatic track).

HERE   := $(dir $(abspath $(lastword $(MAKEFILE_LIST))))
include $(HERE)../common/config.mk
OUT    ?= out
N      ?= 32
SIZE   ?= 50
GAS    ?= true
SEED   ?= 1
MIN_PARTICLES ?= 100
SIM_YML := $(HERE)sim.yml
OUTPUTS ?= $(HERE)outputs.txt
# Softening 1/25 of the mean spacing (comoving kpc/h); the mesh twice the particles per side.
SOFT   = $(shell awk 'BEGIN {print $(SIZE) * 1000 / $(N) / 25}')
MESH   = $(shell awk 'BEGIN {print 2 * $(N)}')

.DELETE_ON_ERROR:
.PHONY: all small paper paper-gas tiny clean

GAS_PRODUCTS := $(if $(filter true,$(GAS)),$(OUT)/fig_gas.png $(OUT)/gas.csv)
all: $(OUT)/fig_power.png $(OUT)/growth.csv $(OUT)/fig_massfunction.png $(GAS_PRODUCTS)
	@$(PY) $(HERE)summary.py $(OUT)

small:
	$(MAKE) -f $(HERE)Makefile all OUT=out-small N=32 SIZE=25
paper:
	$(MAKE) -f $(HERE)Makefile all OUT=out-paper$(if $(filter-out 1,$(SEED)),-seed$(SEED)) N=64 SIZE=100 GAS=false
paper-gas:
	$(MAKE) -f $(HERE)Makefile all OUT=out-paper-gas N=64 SIZE=100
TINY_OUT ?= out-tiny
tiny:
	$(MAKE) -f $(HERE)Makefile all OUT=$(TINY_OUT) N=16 SIZE=50 MIN_PARTICLES=20

$(OUT)/ics.hdf5: $(BIN)/protogal-ics
	mkdir -p $(OUT)
	$(BIN)/protogal-ics cdm-box -q -o $@ -P Box:N=$(N) -P Box:size=$(SIZE) -P Box:gas=$(GAS) -P Box:seed=$(SEED)

$(OUT)/run/.done: $(OUT)/ics.hdf5 $(SIM_YML) $(OUTPUTS) $(BIN)/protogal-sim
	rm -rf $(OUT)/run
	@$(MPIRUN) $(BIN)/protogal-sim -q --progress $(SIM_YML) -P InitialConditions:file=$< -P Output:directory=$(OUT)/run \
	  -P Output:output_list=$(OUTPUTS) -P Gravity:softening_type0=$(SOFT) -P Gravity:softening_type1=$(SOFT) \
	  -P Gravity:pm_mesh=$(MESH)
	touch $@

# P(k) of every output, four mesh cells per particle spacing. No shot noise is subtracted:
# particles that started on a lattice keep less than Poisson noise for long (subtracting
# V/N took half the power off the z = 3 output's smallest scales); the figure marks V/N.
$(OUT)/power.done: $(OUT)/run/.done $(BIN)/protogal-power
	for s in $(OUT)/run/snap_*.hdf5; do \
	  n=$$(basename $$s .hdf5 | sed 's/snap_//'); \
	  $(BIN)/protogal-power -q $$s -o $(OUT)/power_$$n.csv -P Power:mesh=$$((4 * $(N))) -P Power:shot_noise=false || exit 1; \
	done
	touch $@

$(OUT)/fof/.done: $(OUT)/run/.done $(BIN)/protogal-fof
	rm -rf $(OUT)/fof
	$(MPIRUN) $(BIN)/protogal-fof -q $$(ls $(OUT)/run/snap_*.hdf5 | tail -1) -o $(OUT)/fof -P FoF:b=0.2
	touch $@

$(OUT)/fig_power.png $(OUT)/growth.csv: $(OUT)/power.done $(HERE)plot_box.py
	$(PY) $(HERE)plot_box.py power $(OUT) $(OUT)/fig_power.png $(OUT)/growth.csv
# The fits take the ICs' cosmology and spectrum (the defaults of both tools).
$(OUT)/massfunction.csv: $(OUT)/fof/.done $(BIN)/protogal-massfunction
	$(BIN)/protogal-massfunction -q $$(ls $(OUT)/fof/fof_tab_*[0-9].hdf5 | tail -1) -o $@ \
	  -P MassFunction:min_particles=$(MIN_PARTICLES)
$(OUT)/fig_massfunction.png: $(OUT)/massfunction.csv $(HERE)plot_box.py
	$(PY) $(HERE)plot_box.py massfunction $< $@
$(OUT)/fig_gas.png $(OUT)/gas.csv: $(OUT)/run/.done $(HERE)plot_box.py
	$(PY) $(HERE)plot_box.py gas $(OUT) $(OUT)/fig_gas.png $(OUT)/gas.csv

.PRECIOUS: $(OUT)/ics.hdf5 $(OUT)/run/.done $(OUT)/power.done $(OUT)/fof/.done
clean:
	rm -rf out out-small out-paper out-paper-seed* out-paper-gas out-tiny
