# Figures (SPEC §5), numbered as the study's figures 2–11: one script per figure,
# pipeline/figures/figNN_name.py --out STEM INPUT..., writing STEM.pdf and STEM.png from artifacts
# only. `make figN` makes one, `make figures` all. Which impacts each shows: pipeline/impact.mk
# (MIDDLE_SPEED, HIGHEST_SPEED) and CRACK_PATTERN_SPEEDS below.

FIGURE_PYTHON ?= /usr/bin/python3
FIGURES_DIR := $(DATA)/figures
FIGURE_LIB := pipeline/figures/common.py $(PYTHON_LIB)

# Realization 0 (the one with snapshots) of a speed of the main scan: its impact and fragments.
pair_r0 = $(DATA)/impact/v$(1)/r0.h5 $(DATA)/fragments/v$(1)/r0.h5
# Up to six speeds spread over the scan (all when it has at most six), for fig8.
CRACK_PATTERN_SPEEDS := $(if $(SPEEDS),$(shell /usr/bin/python3 -c 'import sys; s = sys.argv[1:]; n = len(s); \
  print(" ".join(s if n <= 6 else [s[round(i * (n - 1) / 5)] for i in range(6)]))' $(SPEEDS)))

# figure(number, name, inputs): the rule for $(FIGURES_DIR)/figNN_name.{pdf,png} and `make figN`.
define FIGURE_RULE
$(FIGURES_DIR)/$(2).pdf $(FIGURES_DIR)/$(2).png &: $(3) pipeline/figures/$(2).py $(FIGURE_LIB)
	@mkdir -p $$(@D)
	$(FIGURE_PYTHON) pipeline/figures/$(2).py $(4) --out $(FIGURES_DIR)/$(2) $(3)
.PHONY: fig$(1)
fig$(1): $(FIGURES_DIR)/$(2).pdf $(FIGURES_DIR)/$(2).png
REPORT_FIGURES += $(FIGURES_DIR)/$(2).pdf
FIGURE_FILES += $(FIGURES_DIR)/$(2).pdf $(FIGURES_DIR)/$(2).png
endef

FIGURE_SHAPE_LABELS := $(foreach k,$(SHAPES),"k = $(k)")
$(eval $(call FIGURE_RULE,2,fig02_stress_strain,$(DATA)/calibration.h5))
$(eval $(call FIGURE_RULE,3,fig03_wave_energy,$(FIG_IMPACT_ARTIFACT)))
$(eval $(call FIGURE_RULE,4,fig04_early_damage,$(call pair_r0,$(MIDDLE_SPEED))))
$(eval $(call FIGURE_RULE,5,fig05_meridional_cracks,$(call pair_r0,$(MIDDLE_SPEED))))
$(eval $(call FIGURE_RULE,6,fig06_cone,$(call pair_r0,$(MIDDLE_SPEED))))
$(eval $(call FIGURE_RULE,7,fig07_secondary_cracks,$(call pair_r0,$(HIGHEST_SPEED))))
$(eval $(call FIGURE_RULE,8,fig08_crack_patterns,$(foreach v,$(CRACK_PATTERN_SPEEDS),$(call pair_r0,$(v)))))
$(eval $(call FIGURE_RULE,9,fig09_regimes,$(DATA)/fit.h5))
$(eval $(call FIGURE_RULE,10,fig10_mass_size,$(DATA)/fit.h5))
$(eval $(call FIGURE_RULE,11,fig11_disorder,$(FITS),--labels $(FIGURE_SHAPE_LABELS)))

.PHONY: figures
figures: $(FIGURE_FILES)
