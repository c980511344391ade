# Calibration (SPEC §4 "Tensile test", §5.1): the tensile test on the bar, the loop that fits the
# beam parameters to E and strength (SPEC §3), the quasi-static rate check; the stress–strain figure.

CALIBRATE_PARAMS := params/particles.toml params/beams.toml params/calibrate.toml
FIGURE_PYTHON ?= /usr/bin/python3

$(DATA)/calibration.h5: $(DATA)/specimen_bar.h5 $(BIN)/fragsim-calibrate $(CALIBRATE_PARAMS) $(SCALE_FILE)
	$(RUN) $(BIN)/fragsim-calibrate $(addprefix --params ,$(CALIBRATE_PARAMS)) $(STAGE_FLAGS) --in $< -o $@

$(DATA)/figures/fig_stress_strain.pdf $(DATA)/figures/fig_stress_strain.png &: $(DATA)/calibration.h5 pipeline/figures/fig_stress_strain.py
	@mkdir -p $(@D)
	$(FIGURE_PYTHON) pipeline/figures/fig_stress_strain.py $< $(DATA)/figures/fig_stress_strain

.PHONY: calibration
calibration: $(DATA)/calibration.h5 $(DATA)/figures/fig_stress_strain.pdf $(DATA)/figures/fig_stress_strain.png
