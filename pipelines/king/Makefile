# King-model relaxation test (Hultman & Kallander 1997, Sect. 4.1; docs/physics.md#king-models).
#   make small   reduced particle numbers (a few minutes on 2 cores)   -> out-small/
#   make paper   4096 and 32768 particles                              -> out-paper/
#   make tiny    256 and 1024 particles to t = 2 (a CI-sized chain)     -> out-tiny/
# Products: table1.csv (Table 1), fig2_delta_vs_energy.png (Fig. 2), fig3_diffusion.png (Fig. 3).
# Each product depends on its inputs only, so a changed parameter re-runs what depends on it.

HERE   := $(dir $(abspath $(lastword $(MAKEFILE_LIST))))
include $(HERE)../common/config.mk
OUT    ?= out
N1     ?= 4096
N2     ?= 32768
SEED   ?= 1
T_END  ?= 7.5
SIM_YML := $(HERE)sim.yml

.DELETE_ON_ERROR:
.PHONY: all small paper tiny clean

all: $(OUT)/table1.csv $(OUT)/fig2_delta_vs_energy.png $(OUT)/fig3_diffusion.png
	@$(PY) $(HERE)summary.py $(OUT)

small:
	$(MAKE) -f $(HERE)Makefile all OUT=out-small N1=2048 N2=8192
paper:
	$(MAKE) -f $(HERE)Makefile all OUT=out-paper N1=4096 N2=32768
TINY_OUT ?= out-tiny
tiny:
	$(MAKE) -f $(HERE)Makefile all OUT=$(TINY_OUT) N1=256 N2=1024 T_END=2

$(OUT)/ics_%.hdf5: $(BIN)/protogal-ics
	$(BIN)/protogal-ics king -q -o $@ -P King:N=$* -P King:W0=5 -P King:seed=$(SEED)

# run_sim RUN ICS EXTRA-OVERRIDES: one simulation, stamped on success.
define run_sim
	rm -rf $(OUT)/$(1) && mkdir -p $(OUT)/$(1)
	@$(MPIRUN) $(BIN)/protogal-sim -q --progress $(SIM_YML) -P InitialConditions:file=$(2) -P Output:directory=$(OUT)/$(1) \
	  -P TimeIntegration:time_end=$(T_END) $(3)
	touch $(OUT)/$(1)/.done
endef

$(OUT)/run1/.done: $(OUT)/ics_$(N1).hdf5 $(SIM_YML) $(BIN)/protogal-sim
	$(call run_sim,run1,$<,-P Gravity:theta=1.0)
$(OUT)/run2/.done: $(OUT)/ics_$(N2).hdf5 $(SIM_YML) $(BIN)/protogal-sim
	$(call run_sim,run2,$<,-P Gravity:theta=1.0)
$(OUT)/run3/.done: $(OUT)/ics_$(N2).hdf5 $(SIM_YML) $(BIN)/protogal-sim
	$(call run_sim,run3,$<,-P Gravity:theta=0.5)
# Run 4: run 1 with one constant step, five times run 1's smallest individual step.
$(OUT)/run4/.done: $(OUT)/ics_$(N1).hdf5 $(OUT)/run1/conservation.csv $(SIM_YML) $(BIN)/protogal-sim
	$(call run_sim,run4,$<,-P Gravity:theta=1.0 -P TimeIntegration:individual_steps=false \
	  -P TimeIntegration:max_step=$$($(PY) $(HERE)../common/column.py $(OUT)/run1/conservation.csv dt_min 5))

$(OUT)/%/conservation.csv: $(OUT)/%/.done $(BIN)/protogal-energy
	$(BIN)/protogal-energy -q conservation $(OUT)/$*/energy.csv -o $@
# One invocation writes all three (a grouped pattern rule).
$(OUT)/%/diffusion.csv $(OUT)/%/fit.csv $(OUT)/%/particles.csv: $(OUT)/%/.done $(BIN)/protogal-energy
	$(BIN)/protogal-energy -q diffusion $$(ls $(OUT)/$*/snap_*.hdf5 | sort) -o $(OUT)/$*/diffusion.csv \
	  --fit $(OUT)/$*/fit.csv --particles $(OUT)/$*/particles.csv

RUNS := run1 run2 run3 run4
$(OUT)/table1.csv: $(foreach r,$(RUNS),$(OUT)/$(r)/diffusion.csv $(OUT)/$(r)/conservation.csv) $(HERE)make_table.py
	$(PY) $(HERE)make_table.py $(OUT) $@
$(OUT)/fig2_delta_vs_energy.png: $(OUT)/run1/particles.csv $(OUT)/run2/particles.csv $(HERE)plot_king.py
	$(PY) $(HERE)plot_king.py fig2 $(OUT) $@
$(OUT)/fig3_diffusion.png: $(foreach r,$(RUNS),$(OUT)/$(r)/diffusion.csv $(OUT)/$(r)/fit.csv) $(HERE)plot_king.py
	$(PY) $(HERE)plot_king.py fig3 $(OUT) $@

clean:
	rm -rf out out-small out-paper out-tiny
