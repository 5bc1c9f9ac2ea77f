# Rotating collapse with cooling and merging (Hultman & Kallander 1997, Sect. 4.3).
#   make small   1000 gas + 1000 DM to t = 170      -> out-small/
#   make paper   2000 gas + 2000 DM to t = 170      -> out-paper/
#   make tiny    250 gas + 250 DM to t = 170 (a CI-sized chain) -> out-tiny/
# Runs: nomerge (64 neighbours), merge (64, merging on), ngb32 (32 neighbours, no merging).
# Products: fig7_8_positions.png, fig9_ngas.png, fig10_hotgas.png, fig11_rotcurve.png,
# table_rotating.csv (gas mass inside 3 kpc, CPU time in total and per unit time at the end).

HERE   := $(dir $(abspath $(lastword $(MAKEFILE_LIST))))
include $(HERE)../common/config.mk
OUT    ?= out
NG     ?= 2000
ND     ?= 2000
T_END  ?= 170
# The paper's cooling: the Sutherland & Dopita 0.1 solar table, by name from data/sd93
# (or COOLING_TABLE=PATH); a missing table stops the run and says where it looked.
COOLING_TABLE ?= m-10
COOLING := -P Cooling:table=$(COOLING_TABLE)
SIM_YML := $(HERE)sim.yml
RUNS := nomerge merge ngb32
OPTS_nomerge :=
OPTS_merge := -P Merging:enabled=true
OPTS_ngb32 := -P Hydro:neighbours=32

.DELETE_ON_ERROR:
.PHONY: all small paper tiny clean
PRODUCTS := fig7_8_positions.png fig9_ngas.png fig10_hotgas.png fig11_rotcurve.png table_rotating.csv
all: $(addprefix $(OUT)/,$(PRODUCTS))
	@$(PY) $(HERE)summary.py $(OUT)

small:
	$(MAKE) -f $(HERE)Makefile all OUT=out-small NG=1000 ND=1000
paper:
	$(MAKE) -f $(HERE)Makefile all OUT=out-paper NG=2000 ND=2000
TINY_OUT ?= out-tiny
tiny:
	$(MAKE) -f $(HERE)Makefile all OUT=$(TINY_OUT) NG=250 ND=250

$(OUT)/ics.hdf5: $(BIN)/protogal-ics
	$(BIN)/protogal-ics rotating-sphere -q -o $@ -P Rotating:N_gas=$(NG) -P Rotating:N_dm=$(ND)

$(OUT)/%/.done: $(OUT)/ics.hdf5 $(SIM_YML) $(BIN)/protogal-sim
	rm -rf $(OUT)/$*
	@$(MPIRUN) $(BIN)/protogal-sim -q --progress $(SIM_YML) -P InitialConditions:file=$< -P Output:directory=$(OUT)/$* \
	  -P TimeIntegration:time_end=$(T_END) $(COOLING) $(OPTS_$*)
	touch $@

$(OUT)/%/hotgas.csv: $(OUT)/%/.done $(BIN)/protogal-hotgas
	$(BIN)/protogal-hotgas -q $(OUT)/$*/snap_*.hdf5 -o $@ -P Hotgas:table=$(COOLING_TABLE)
$(OUT)/%/vc.csv: $(OUT)/%/.done $(BIN)/protogal-rotcurve
	$(BIN)/protogal-rotcurve -q $$(ls $(OUT)/$*/snap_*.hdf5 | tail -1) -o $@ -P Rotcurve:rmin=0.5 -P Rotcurve:rmax=100

$(OUT)/fig7_8_positions.png: $(foreach r,nomerge merge,$(OUT)/$(r)/.done) $(HERE)plot_rotating.py
	$(PY) $(HERE)plot_rotating.py positions $(OUT) $@
$(OUT)/fig9_ngas.png: $(foreach r,$(RUNS),$(OUT)/$(r)/.done) $(HERE)plot_rotating.py
	$(PY) $(HERE)plot_rotating.py ngas $(OUT) $@
$(OUT)/fig10_hotgas.png: $(foreach r,$(RUNS),$(OUT)/$(r)/hotgas.csv) $(HERE)plot_rotating.py
	$(PY) $(HERE)plot_rotating.py hotgas $(OUT) $@
$(OUT)/fig11_rotcurve.png: $(foreach r,$(RUNS),$(OUT)/$(r)/vc.csv) $(HERE)plot_rotating.py
	$(PY) $(HERE)plot_rotating.py rotcurve $(OUT) $@
$(OUT)/table_rotating.csv: $(foreach r,$(RUNS),$(OUT)/$(r)/vc.csv $(OUT)/$(r)/hotgas.csv) $(HERE)make_table.py
	$(PY) $(HERE)make_table.py $(OUT) $@

.PRECIOUS: $(OUT)/ics.hdf5 $(OUT)/%/.done $(OUT)/%/hotgas.csv $(OUT)/%/vc.csv
clean:
	rm -rf out out-small out-paper out-tiny
