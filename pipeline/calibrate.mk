# Calibration (SPEC §4 "Tensile test", §5.1): the tensile test on the bar, the loop that fits the
# beam parameters to E and strength (SPEC §3), the quasi-static rate check. Its figure, fig2, is
# made in pipeline/figures.mk.

CALIBRATE_PARAMS := params/particles.toml params/beams.toml params/calibrate.toml

$(STAMPS)/calibrate.toml: $(BIN)/fragsim-params FORCE
	$(call param_stamp,--stage calibrate,$(CALIBRATE_PARAMS))

$(DATA)/calibration.h5: $(SPECIMENS)/specimen_bar.h5 $(BIN)/fragsim-calibrate $(STAMPS)/calibrate.toml
	$(RUN) $(BIN)/fragsim-calibrate $(addprefix --params ,$(CALIBRATE_PARAMS)) $(STAGE_FLAGS) --in $< -o $@

.PHONY: calibration
calibration: $(DATA)/calibration.h5 fig2
