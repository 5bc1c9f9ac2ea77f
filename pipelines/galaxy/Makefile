# Galaxy formation from a CDM proto-galaxy, z = 30 to 0 (Hultman & Kallander 1997, Sect. 4.4).
#   make small   A, B: 1000 gas + 1000 DM; C: 4000 gas + 1000 DM   -> out-small/
#   make paper   A, B: 4000 gas + 4000 DM; C: 40000 gas + 4000 DM  -> out-paper/
#   make tiny    a CI-sized chain: 250 + 250, z = 30 to 10         -> out-tiny/
# Runs from one realisation of the constrained field (same seed, grid and box):
#   A  no merging; B  with merging; C  ten times more gas than A, with merging.
# Products: fig12_14_A/B/C.png (+ map_*.fits: gas and dark matter, three 136 kpc views at
# z = 0), fig15_mass.png (gas mass of the most massive FoF object, overdensity > 1000,
# against z), fig16_hotgas.png (hot gas fraction against z), fig_rotcurve.png (V_c at z = 0),
# fig_ngas.png (gas particles against z), table_galaxy.csv (CPU time, ratio A/B, particle
# numbers, z = 0 masses), cooling.txt (which cooling function ran).

HERE   := $(dir $(abspath $(lastword $(MAKEFILE_LIST))))
include $(HERE)../common/config.mk
OUT    ?= out
NG     ?= 4000
ND     ?= 4000
NG_C   ?= 40000
ND_C   ?= 4000
A_END  ?= 1.0
OUTPUTS ?= $(HERE)outputs.txt
# The paper's cooling: the Sutherland & Dopita 0.1 solar table, by name from data/sd93
# (or COOLING_TABLE=PATH); a missing table stops the run and says where it looked.
COOLING_TABLE ?= m-10
COOLING := -P Cooling:table=$(COOLING_TABLE)
HOTGAS_TABLE := -P Hotgas:table=$(COOLING_TABLE)
SIM_YML := $(HERE)sim.yml
RUNS := A B C
ICS_A := ics.hdf5
ICS_B := ics.hdf5
ICS_C := ics_c.hdf5
OPTS_A :=
OPTS_B := -P Merging:enabled=true
OPTS_C := -P Merging:enabled=true
FOF := -P FoF:primary_types=0 -P FoF:overdensity=1000 -P FoF:b=0.1 -P FoF:min_length=16
CDM ?=

.DELETE_ON_ERROR:
.PHONY: all small paper tiny clean
PRODUCTS := $(foreach r,$(RUNS),fig12_14_$(r).png) fig15_mass.png fig16_hotgas.png fig_rotcurve.png fig_ngas.png \
            table_galaxy.csv cooling.txt
all: $(addprefix $(OUT)/,$(PRODUCTS))
	@$(PY) $(HERE)summary.py $(OUT)

small:
	$(MAKE) -f $(HERE)Makefile all OUT=out-small NG=1000 ND=1000 NG_C=4000 ND_C=1000
paper:
	$(MAKE) -f $(HERE)Makefile all OUT=out-paper NG=4000 ND=4000 NG_C=40000 ND_C=4000
TINY_OUT ?= out-tiny
tiny:
	$(MAKE) -f $(HERE)Makefile all OUT=$(TINY_OUT) NG=250 ND=250 NG_C=1000 ND_C=250 A_END=0.0909091 \
	  OUTPUTS=$(HERE)outputs_tiny.txt CDM="-P CDM:grid=32"

# What the simulator says it ran (the header of run A's energy.csv).
$(OUT)/cooling.txt: $(OUT)/A/.done
	sed -n 's/^# cooling: //p' $(OUT)/A/energy.csv > $@.tmp && test -s $@.tmp && mv $@.tmp $@

$(OUT)/ics.hdf5: $(BIN)/protogal-ics
	mkdir -p $(OUT)
	$(BIN)/protogal-ics cdm-sphere -q -o $@ -P CDM:N_gas=$(NG) -P CDM:N_dm=$(ND) $(CDM)
$(OUT)/ics_c.hdf5: $(BIN)/protogal-ics
	mkdir -p $(OUT)
	$(BIN)/protogal-ics cdm-sphere -q -o $@ -P CDM:N_gas=$(NG_C) -P CDM:N_dm=$(ND_C) $(CDM)

# One run: a fresh folder, the simulation, then .done (so an interrupted run is redone).
.SECONDEXPANSION:
$(OUT)/%/.done: $(OUT)/$$(ICS_$$*) $(SIM_YML) $(OUTPUTS) $(BIN)/protogal-sim
	rm -rf $(OUT)/$*
	@$(MPIRUN) $(BIN)/protogal-sim -q --progress $(SIM_YML) -P InitialConditions:file=$< -P Output:directory=$(OUT)/$* \
	  -P Output:output_list=$(OUTPUTS) -P TimeIntegration:time_end=$(A_END) $(COOLING) $(OPTS_$*)
	touch $@

$(OUT)/%/fof/largest.csv: $(OUT)/%/.done $(BIN)/protogal-fof
	rm -rf $(OUT)/$*/fof
	$(MPIRUN) $(BIN)/protogal-fof -q $(OUT)/$*/snap_*.hdf5 -o $(OUT)/$*/fof $(FOF)
$(OUT)/%/hotgas.csv: $(OUT)/%/.done $(BIN)/protogal-hotgas
	$(BIN)/protogal-hotgas -q $(OUT)/$*/snap_*.hdf5 -o $@ $(HOTGAS_TABLE)
$(OUT)/%/vc.csv: $(OUT)/%/.done $(BIN)/protogal-rotcurve
	$(BIN)/protogal-rotcurve -q $$(ls $(OUT)/$*/snap_*.hdf5 | tail -1) -o $@ -P Rotcurve:rmin=0.5 -P Rotcurve:rmax=100
$(OUT)/%/map.fits: $(OUT)/%/.done $(BIN)/protogal-map
	$(BIN)/protogal-map -q $$(ls $(OUT)/$*/snap_*.hdf5 | tail -1) -o $@ -P Map:frame=136
$(OUT)/fig12_14_%.png: $(OUT)/%/map.fits $(HERE)../common/plot_map.py
	$(PY) $(HERE)../common/plot_map.py $< $@ "run $*" --snapshot $$(ls $(OUT)/$*/snap_*.hdf5 | tail -1)

$(OUT)/fig15_mass.png: $(foreach r,$(RUNS),$(OUT)/$(r)/fof/largest.csv) $(HERE)plot_galaxy.py
	$(PY) $(HERE)plot_galaxy.py mass $(OUT) $@
$(OUT)/fig16_hotgas.png: $(foreach r,$(RUNS),$(OUT)/$(r)/hotgas.csv) $(HERE)plot_galaxy.py
	$(PY) $(HERE)plot_galaxy.py hotgas $(OUT) $@
$(OUT)/fig_rotcurve.png: $(foreach r,$(RUNS),$(OUT)/$(r)/vc.csv) $(HERE)plot_galaxy.py
	$(PY) $(HERE)plot_galaxy.py rotcurve $(OUT) $@
$(OUT)/fig_ngas.png: $(foreach r,$(RUNS),$(OUT)/$(r)/.done) $(HERE)plot_galaxy.py
	$(PY) $(HERE)plot_galaxy.py ngas $(OUT) $@
$(OUT)/table_galaxy.csv: $(foreach r,$(RUNS),$(OUT)/$(r)/fof/largest.csv $(OUT)/$(r)/hotgas.csv) $(HERE)make_table.py
	$(PY) $(HERE)make_table.py $(OUT) $@

.PRECIOUS: $(OUT)/ics.hdf5 $(OUT)/ics_c.hdf5 $(OUT)/%/.done $(OUT)/%/hotgas.csv $(OUT)/%/vc.csv $(OUT)/%/map.fits \
           $(OUT)/%/fof/largest.csv
clean:
	rm -rf out out-small out-paper out-tiny
