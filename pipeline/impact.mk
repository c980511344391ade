# Impacts (SPEC §4): one artifact per (speed, realization), the design read from params/impact.toml
# and the scale file. Each is an independent job: `make -jN RUN="srun -n1 -c2" impacts` spreads
# them over a cluster. An interrupted impact resumes from its checkpoint <target>.ckpt.

IMPACT_PARAMS := params/particles.toml params/impact.toml

$(DATA)/design.mk: params/impact.toml $(SCALE_FILE) pipeline/design.py | deps $(DATA)
	@/usr/bin/python3 pipeline/design.py params/impact.toml $(SCALE_FILE) > $@.tmp && mv $@.tmp $@
-include $(DATA)/design.mk

REALIZATION_INDICES = $(shell seq 0 $$(( $(REALIZATIONS) - 1 )))

define IMPACT_RULE
$(DATA)/impact/v$(1)/r$(2).h5: $(DATA)/specimen_sphere.h5 $(DATA)/calibration.h5 $(BIN)/fragsim-impact $(IMPACT_PARAMS) $(SCALE_FILE)
	@mkdir -p $$(@D)
	$(RUN) $(BIN)/fragsim-impact $(addprefix --params ,$(IMPACT_PARAMS)) $(STAGE_FLAGS) --specimen $(DATA)/specimen_sphere.h5 --calibration $(DATA)/calibration.h5 --speed $(1) --realization $(2) -o $$@
IMPACTS += $(DATA)/impact/v$(1)/r$(2).h5
endef
$(foreach v,$(SPEEDS),$(foreach r,$(REALIZATION_INDICES),$(eval $(call IMPACT_RULE,$(v),$(r)))))

.PHONY: impacts
impacts: $(IMPACTS)

# Elastic wave and energy figure (SPEC §5.2) for the first realization of the middle speed.
FIGURE_PYTHON ?= /usr/bin/python3
# ($(SPEEDS) is empty until $(DATA)/design.mk exists; make rereads this file once it is made.)
FIG_IMPACT_SPEED := $(if $(SPEEDS),$(word $(shell echo $$(( ($(words $(SPEEDS)) + 1) / 2 ))),$(SPEEDS)))
FIG_IMPACT := $(DATA)/figures/fig_impact_wave_energy

$(FIG_IMPACT).pdf $(FIG_IMPACT).png &: $(DATA)/impact/v$(FIG_IMPACT_SPEED)/r0.h5 pipeline/figures/fig_impact_wave_energy.py
	@mkdir -p $(@D)
	$(FIGURE_PYTHON) pipeline/figures/fig_impact_wave_energy.py $< $(FIG_IMPACT)

.PHONY: impact-figures
impact-figures: $(FIG_IMPACT).pdf $(FIG_IMPACT).png
