# Evrard adiabatic collapse (Hultman & Kallander 1997, Sect. 4.2; docs/physics.md#evrard-collapse).
#   make small   N = 4000 (the paper's) and N = 10^4       -> out-small/N<N>/
#   make paper   N = 4000 and N = 10^5                     -> out-paper/N<N>/
#   make tiny    N = 1000 (a CI-sized chain)               -> out-tiny/N1000/
# Per N: fig4_profiles_t0.8.png (+ profile CSV, reference comparison), fig5_profiles.png,
# fig6_energies.png, table2_sampling_grid.csv, table3_sampling_random.csv, table4_conservation.csv.

HERE   := $(dir $(abspath $(lastword $(MAKEFILE_LIST))))
include $(HERE)../common/config.mk
OUT    ?= out
NS     ?= 4000
# The 1-D PPM solution of Steinmetz & Mueller (1993), shipped in data/evrard (or REFERENCE=PATH).
REFERENCE ?= ppm1oaf_SM93_t0.8
SIM_YML := $(HERE)sim.yml
TIMES  := 4 8 12 20 30

.DELETE_ON_ERROR:
.PHONY: all small paper tiny clean

PRODUCTS = fig4_profiles_t0.8.png fig5_profiles.png fig6_energies.png table2_sampling_grid.csv \
           table3_sampling_random.csv table4_conservation.csv
all: $(foreach n,$(NS),$(addprefix $(OUT)/N$(n)/,$(PRODUCTS)))
	@$(PY) $(HERE)summary.py $(foreach n,$(NS),$(OUT)/N$(n))

small:
	$(MAKE) -f $(HERE)Makefile all OUT=out-small NS="4000 10000"
paper:
	$(MAKE) -f $(HERE)Makefile all OUT=out-paper NS="4000 100000"
TINY_OUT ?= out-tiny
tiny:
	$(MAKE) -f $(HERE)Makefile all OUT=$(TINY_OUT) NS=1000

$(OUT)/N%/ics.hdf5: $(BIN)/protogal-ics
	$(BIN)/protogal-ics evrard -q -o $@ -P Evrard:N=$* -P Evrard:placement=grid
$(OUT)/N%/ics_random.hdf5: $(BIN)/protogal-ics
	$(BIN)/protogal-ics evrard -q -o $@ -P Evrard:N=$* -P Evrard:placement=random

$(OUT)/N%/run/.done: $(OUT)/N%/ics.hdf5 $(SIM_YML) $(BIN)/protogal-sim
	rm -rf $(OUT)/N$*/run
	@$(MPIRUN) $(BIN)/protogal-sim -q --progress $(SIM_YML) -P InitialConditions:file=$< -P Output:directory=$(OUT)/N$*/run
	touch $@

$(OUT)/N%/table2_sampling_grid.csv: $(OUT)/N%/ics.hdf5 $(BIN)/protogal-sampling
	$(BIN)/protogal-sampling -q $< -o $@
$(OUT)/N%/table3_sampling_random.csv: $(OUT)/N%/ics_random.hdf5 $(BIN)/protogal-sampling
	$(BIN)/protogal-sampling -q $< -o $@
$(OUT)/N%/table4_conservation.csv: $(OUT)/N%/run/.done $(BIN)/protogal-energy
	$(BIN)/protogal-energy -q conservation $(OUT)/N$*/run/energy.csv -o $@

# Profiles at t = 0.4, 0.8, 1.2, 2.0, 3.0 (snapshots 4, 8, 12, 20, 30); t = 0.8 against the reference.
$(OUT)/N%/profile_t0.8.csv $(OUT)/N%/reference_t0.8.csv $(OUT)/N%/reference_profile_t0.8.csv: $(OUT)/N%/run/.done \
    $(BIN)/protogal-profile
	$(BIN)/protogal-profile -q $(OUT)/N$*/run/snap_0008.hdf5 -o $(OUT)/N$*/profile_t0.8.csv \
	  -s $(OUT)/N$*/reference_t0.8.csv --reference-profile $(OUT)/N$*/reference_profile_t0.8.csv \
	  -P Profile:reference=$(REFERENCE)
$(OUT)/N%/profiles.done: $(OUT)/N%/run/.done $(BIN)/protogal-profile
	for k in $(TIMES); do \
	  $(BIN)/protogal-profile -q $(OUT)/N$*/run/snap_$$(printf %04d $$k).hdf5 -o $(OUT)/N$*/profile_snap$$k.csv || exit 1; \
	done
	touch $@

$(OUT)/N%/fig4_profiles_t0.8.png: $(OUT)/N%/profile_t0.8.csv $(OUT)/N%/reference_t0.8.csv \
    $(OUT)/N%/reference_profile_t0.8.csv $(HERE)plot_evrard.py
	$(PY) $(HERE)plot_evrard.py fig4 $(OUT)/N$* - $@
$(OUT)/N%/fig5_profiles.png: $(OUT)/N%/profiles.done $(HERE)plot_evrard.py
	$(PY) $(HERE)plot_evrard.py fig5 $(OUT)/N$* "$(TIMES)" $@
$(OUT)/N%/fig6_energies.png: $(OUT)/N%/run/.done $(HERE)plot_evrard.py
	$(PY) $(HERE)plot_evrard.py fig6 $(OUT)/N$* - $@

.PRECIOUS: $(OUT)/N%/ics.hdf5 $(OUT)/N%/ics_random.hdf5 $(OUT)/N%/run/.done $(OUT)/N%/profiles.done \
           $(OUT)/N%/profile_t0.8.csv $(OUT)/N%/reference_t0.8.csv $(OUT)/N%/reference_profile_t0.8.csv

clean:
	rm -rf out out-small out-paper out-tiny
