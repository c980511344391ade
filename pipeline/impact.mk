# Impacts (SPEC §4): one artifact per (Weibull shape, speed, realization), the design read from
# params/impact.toml [design] and the scale file. Each is an independent job:
# `make -jN RUN="srun -n1 -c2" impacts` spreads them over a cluster. An interrupted impact resumes
# from its checkpoint <target>.ckpt.
#
# Layout: the first shape of the design (the main scan) under $(DATA)/impact/v<speed>/r<r>.h5;
# the second (the disorder comparison, SPEC §5.10) under $(DATA)/k<shape>/impact/...

IMPACT_PARAMS := params/particles.toml params/impact.toml

# The design through the validated parameter reader (fragsim-params --design): the same errors,
# naming file and key, as every stage's keys. Goals that run no stage do not read it (make clean
# builds nothing).
$(DATA)/design.mk: params/impact.toml $(SCALE_FILE) $(OVERLAY_FILES) | build $(DATA)
	+@$(BIN)/fragsim-params --design --params params/impact.toml --scale $(SCALE_FILE) $(OVERLAY_FLAGS) -o $@
NO_DESIGN_GOALS := clean clean-data deps configure build test bench demo
ifneq ($(if $(MAKECMDGOALS),$(filter-out $(NO_DESIGN_GOALS),$(MAKECMDGOALS)),all),)
-include $(DATA)/design.mk
endif

REALIZATION_INDICES = $(shell seq 0 $$(( $(REALIZATIONS) - 1 )))
PRIMARY_SHAPE = $(firstword $(SHAPES))
# shape_dir(k): the folder of shape k's impacts, fragments and fit
shape_dir = $(if $(filter $(1),$(PRIMARY_SHAPE)),$(DATA),$(DATA)/k$(1))

# The impacts' stamp leaves [design] out: adding a speed or realizations runs only the new impacts.
$(STAMPS)/impact.toml: $(BIN)/fragsim-params FORCE
	$(call param_stamp,--stage impact,$(IMPACT_PARAMS))

# IMPACT_RUN_RULE(speed, realization, shape): the rule alone (the tradeoff's scan runs more
# realizations with it); IMPACT_RULE: the design's, listed in IMPACTS.
define IMPACT_RUN_RULE
$(call shape_dir,$(3))/impact/v$(1)/r$(2).h5: $(SPECIMENS)/specimen_sphere.h5 $(DATA)/calibration.h5 $(BIN)/fragsim-impact $(STAMPS)/impact.toml
	@mkdir -p $$(@D)
	$(RUN) $(BIN)/fragsim-impact $(addprefix --params ,$(IMPACT_PARAMS)) $(STAGE_FLAGS) --specimen $(SPECIMENS)/specimen_sphere.h5 --calibration $(DATA)/calibration.h5 --speed $(1) --realization $(2) --weibull-shape $(3) -o $$@
endef
define IMPACT_RULE
$(call IMPACT_RUN_RULE,$(1),$(2),$(3))
IMPACTS_k$(3) += $(call shape_dir,$(3))/impact/v$(1)/r$(2).h5
IMPACTS += $(call shape_dir,$(3))/impact/v$(1)/r$(2).h5
endef
$(foreach k,$(SHAPES),$(foreach v,$(SPEEDS),$(foreach r,$(REALIZATION_INDICES),$(eval $(call IMPACT_RULE,$(v),$(r),$(k))))))

.PHONY: impacts
impacts: $(IMPACTS)

# The speeds shown alone (wave figure, early damage, cone): the middle one; the highest for the
# secondary cracks; up to six spread over the scan for the final crack patterns.
# ($(SPEEDS) is empty until $(DATA)/design.mk exists; make rereads this file once it is made.)
MIDDLE_SPEED := $(if $(SPEEDS),$(word $(shell echo $$(( ($(words $(SPEEDS)) + 1) / 2 ))),$(SPEEDS)))
HIGHEST_SPEED := $(lastword $(SPEEDS))
FIG_IMPACT_ARTIFACT := $(DATA)/impact/v$(MIDDLE_SPEED)/r0.h5
