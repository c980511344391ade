# The speed-accuracy map: `make tradeoff` -> $(DATA)/tradeoff.h5, figure 12 and the
# report's section ($(DATA)/report/tradeoff.tex, which the report \input's once it exists). Every
# run is the impact or label stage as the main design runs it, with one knob changed by --set
# (no second copy of the physics); the design is params/tradeoff.toml (with the scale's [tradeoff]
# overrides) through fragsim-params --tradeoff-design. Layout under $(DATA)/tradeoff/:
#   elastic/<integrator>/dt<fraction>.h5    the elastic scene (breaking off), realization 0
#   elastic/reference/dt<fraction>.h5       Verlet at the reference dt and at half of it
#   ensemble/<knob>/<value>/r<r>.h5         the breaking impact (impact/ and fragments/ beside)
#   ensemble/reference/r<r>.h5              params/ as it is
#   tensile/rate<R>.h5, tensile/mass<M>.h5  the calibration's tensile test (survey stage, one rate)
#   tensile/reference.h5                    at the reference rate, mass scale 1
# and the scan (v_th, tau, m_1 against realizations) under the main layout: the design's impacts
# and fragments of its first Weibull shape, with more realizations run there (impact.mk's recipe).
# Each run has its own parameter stamp (its --set included): changing one knob's values reruns
# only the runs it names.

TRADEOFF_PARAMS := params/tradeoff.toml
TRADEOFF_STAGE_PARAMS := $(TRADEOFF_PARAMS) $(ANALYSIS_PARAMS)  # the stage analyses the scan as fit does
TRADEOFF_DIR := $(DATA)/tradeoff

# (the design reader also writes the resolution rows' overlays, from the geometry of these files, and
# takes the mass scales' rate from calibrate.toml; a resolution's own sub-make, below, has none)
TRADEOFF_GEOMETRY_PARAMS := params/particles.toml params/beams.toml params/packing.toml params/bonding.toml \
  params/calibrate.toml
$(DATA)/tradeoff.mk: $(TRADEOFF_PARAMS) $(TRADEOFF_GEOMETRY_PARAMS) $(SCALE_FILE) $(OVERLAY_FILES) | build $(DATA)
	+@$(BIN)/fragsim-params --tradeoff-design $(addprefix --params ,$(TRADEOFF_PARAMS) $(TRADEOFF_GEOMETRY_PARAMS)) --scale $(SCALE_FILE) $(OVERLAY_FLAGS) $(if $(RESOLUTION),--set 'tradeoff.resolution.elements_across=[]') --resolution-dir $(TRADEOFF_DIR)/resolution -o $@
TRADEOFF_GOALS := tradeoff fig12 $(DATA)/tradeoff.h5 $(DATA)/report/tradeoff.tex tradeoff-resolution-runs
# (also once the report has the section: the report then depends on the map)
ifneq ($(filter $(TRADEOFF_GOALS),$(MAKECMDGOALS))$(wildcard $(DATA)/report/tradeoff.tex),)
-include $(DATA)/tradeoff.mk
endif

# tradeoff_impact(target, speed, realization, sets, overlays): one impact run with --set overrides
# (after the scale, the variant and the preset file `overlays`, if any: a preset's own row), and
# its parameter stamp (the impact's scope, everything applied in the same order) beside the target.
define TRADEOFF_IMPACT_RULE
$(1).params: $(BIN)/fragsim-params FORCE
	+@$(BIN)/fragsim-params --stage impact $(addprefix --params ,$(IMPACT_PARAMS)) --scale $(SCALE_FILE) $(OVERLAY_FLAGS) $(addprefix --variant ,$(5)) $(addprefix --set ,$(4)) -o $$@
$(1): $(SPECIMENS)/specimen_sphere.h5 $(DATA)/calibration.h5 $(BIN)/fragsim-impact $(1).params $(5)
	@mkdir -p $$(@D)
	$(RUN) $(BIN)/fragsim-impact $(addprefix --params ,$(IMPACT_PARAMS)) $(STAGE_FLAGS) $(addprefix --variant ,$(5)) $(addprefix --set ,$(4)) --specimen $(SPECIMENS)/specimen_sphere.h5 --calibration $(DATA)/calibration.h5 --speed $(2) --realization $(3) -o $$@
endef

# The elastic scene: unbreakable beams, the series at every step (the lattice's highest modes, a few
# steps long, are in the plate force: any coarser sampling would measure its own interpolation),
# no snapshots, the run to the end of the contact (quiet_contact_times after first contact and the
# plate force below 1 %). The map's cost leaves the recording out (phase_recording_s).
TRADEOFF_ELASTIC_SETS = impact.scene.breaking=false impact.recording.series_interval_steps=1 \
  impact.recording.snapshot_interval_steps=0 impact.scene.quiet_contact_times=$(TRADEOFF_ELASTIC_QUIET)
elastic_run = $(TRADEOFF_DIR)/elastic/$(1)/dt$(2).h5
define TRADEOFF_ELASTIC_RULE
$(call TRADEOFF_IMPACT_RULE,$(call elastic_run,$(1),$(2)),$(TRADEOFF_ELASTIC_SPEED),0,$(TRADEOFF_ELASTIC_SETS) 'impact.scene.integrator="$(3)"' impact.scene.dt_fraction=$(2))
endef
$(foreach f,$(TRADEOFF_ELASTIC_VERLET_DT),$(eval $(call TRADEOFF_ELASTIC_RULE,verlet,$(f),verlet)))
$(foreach f,$(TRADEOFF_ELASTIC_GEAR_DT),$(eval $(call TRADEOFF_ELASTIC_RULE,gear_pc6,$(f),gear_pc6)))
$(foreach f,$(TRADEOFF_REFERENCE_DT),$(eval $(call TRADEOFF_ELASTIC_RULE,reference,$(f),verlet)))
# ... and the default step (impact.scene.dt_s, no dt_fraction): the default's own row
$(eval $(call TRADEOFF_IMPACT_RULE,$(TRADEOFF_DIR)/elastic/verlet/default.h5,$(TRADEOFF_ELASTIC_SPEED),0,$(TRADEOFF_ELASTIC_SETS) 'impact.scene.integrator="verlet"'))
TRADEOFF_ELASTIC := $(foreach f,$(TRADEOFF_ELASTIC_VERLET_DT),$(call elastic_run,verlet,$(f))) \
  $(foreach f,$(TRADEOFF_ELASTIC_GEAR_DT),$(call elastic_run,gear_pc6,$(f))) $(TRADEOFF_DIR)/elastic/verlet/default.h5
TRADEOFF_ELASTIC_REFERENCE := $(foreach f,$(TRADEOFF_REFERENCE_DT),$(call elastic_run,reference,$(f)))

# The breaking impact: each setting's realizations, labelled as the main design's are.
TRADEOFF_R = $(shell seq 0 $$(( $(TRADEOFF_REALIZATIONS) - 1 )))
ensemble_dir = $(TRADEOFF_DIR)/ensemble/$(1)$(if $(2),/$(2))
# tradeoff_setting(knob, value, sets, overlays): the impacts, their fragments, and the --ensemble arguments
define TRADEOFF_SETTING
$(foreach r,$(TRADEOFF_R),$(eval $(call TRADEOFF_IMPACT_RULE,$(call ensemble_dir,$(1),$(2))/impact/r$(r).h5,$(TRADEOFF_ENSEMBLE_SPEED),$(r),$(3),$(4))))
$(call ensemble_dir,$(1),$(2))/fragments/r%.h5: $(call ensemble_dir,$(1),$(2))/impact/r%.h5 $(BIN)/fragsim-label $(STAMPS)/label.toml
	@mkdir -p $$(@D)
	$(RUN) $(BIN)/fragsim-label --params $(ANALYSIS_PARAMS) $(STAGE_FLAGS) --in $$< -o $$@
TRADEOFF_FRAGMENTS_$(1)_$(2) := $(foreach r,$(TRADEOFF_R),$(call ensemble_dir,$(1),$(2))/fragments/r$(r).h5)
TRADEOFF_FRAGMENTS += $$(TRADEOFF_FRAGMENTS_$(1)_$(2))
$(if $(2),TRADEOFF_ENSEMBLE_ARGS += $$(foreach f,$$(TRADEOFF_FRAGMENTS_$(1)_$(2)),--ensemble $(1)=$(2)@$$(f)))
endef
$(eval $(call TRADEOFF_SETTING,reference,,))
$(foreach f,$(TRADEOFF_ENSEMBLE_VERLET_DT),$(eval $(call TRADEOFF_SETTING,dt_fraction,$(f),impact.scene.dt_fraction=$(f))))
$(foreach f,$(TRADEOFF_ENSEMBLE_GEAR_DT),$(eval $(call TRADEOFF_SETTING,gear_dt_fraction,$(f),'impact.scene.integrator="gear_pc6"' impact.scene.dt_fraction=$(f))))
$(foreach q,$(TRADEOFF_ENSEMBLE_QUIET),$(eval $(call TRADEOFF_SETTING,quiet_contact_times,$(q),impact.scene.quiet_contact_times=$(q))))
$(foreach s,$(TRADEOFF_ENSEMBLE_SKIN),$(eval $(call TRADEOFF_SETTING,neighbor_skin_diameters,$(s),impact.scene.neighbor_skin_diameters=$(s))))
# The presets (params/preset/, docs/speed-accuracy.md) other than the default, each a row of its own (value 0):
# what `make PRESET=<name>` would run, measured against the default.
TRADEOFF_PRESETS := $(filter-out default,$(basename $(notdir $(wildcard params/preset/*.toml))))
$(foreach p,$(TRADEOFF_PRESETS),$(eval $(call TRADEOFF_SETTING,preset_$(p),0,,params/preset/$(p).toml)))

# The calibration's tensile test: the survey stage (the default model: no variant flags) at one rate,
# one knob changed by --set; each run with its own stamp.
define TRADEOFF_TENSILE_RULE
$(1).params: $(BIN)/fragsim-params FORCE
	+@$(BIN)/fragsim-params --stage survey $(addprefix --params ,$(SURVEY_PARAMS)) --scale $(SCALE_FILE) $(OVERLAY_FLAGS) $(addprefix --set ,$(2)) -o $$@
$(1): $(SPECIMENS)/specimen_bar.h5 $(BIN)/fragsim-survey $(1).params
	@mkdir -p $$(@D)
	$(RUN) $(BIN)/fragsim-survey $(addprefix --params ,$(SURVEY_PARAMS)) $(STAGE_FLAGS) $(addprefix --set ,$(2)) --in $(SPECIMENS)/specimen_bar.h5 -o $$@
endef
tensile_rate_sets = 'calibrate.survey.strain_rates_1_s=[$(1)]' calibrate.test.mass_scale=$(2)
$(foreach v,$(TRADEOFF_TENSILE_RATES),$(eval $(call TRADEOFF_TENSILE_RULE,$(TRADEOFF_DIR)/tensile/rate$(v).h5,$(call tensile_rate_sets,$(v),1.0))))
$(foreach m,$(TRADEOFF_TENSILE_MASS_SCALES),$(eval $(call TRADEOFF_TENSILE_RULE,$(TRADEOFF_DIR)/tensile/mass$(m).h5,$(call tensile_rate_sets,$(TRADEOFF_TENSILE_MASS_SCALE_RATE),$(m)))))
$(eval $(call TRADEOFF_TENSILE_RULE,$(TRADEOFF_DIR)/tensile/reference.h5,$(call tensile_rate_sets,$(TRADEOFF_TENSILE_REFERENCE_RATE),1.0)))
TRADEOFF_TENSILE := $(foreach v,$(TRADEOFF_TENSILE_RATES),$(TRADEOFF_DIR)/tensile/rate$(v).h5) \
  $(foreach m,$(TRADEOFF_TENSILE_MASS_SCALES),$(TRADEOFF_DIR)/tensile/mass$(m).h5)
TRADEOFF_TENSILE_ARGS := $(foreach v,$(TRADEOFF_TENSILE_RATES),--tensile strain_rate_1_s=$(v)@$(TRADEOFF_DIR)/tensile/rate$(v).h5) \
  $(foreach m,$(TRADEOFF_TENSILE_MASS_SCALES),--tensile mass_scale=$(m)@$(TRADEOFF_DIR)/tensile/mass$(m).h5)

# The scan with TRADEOFF_SCAN_REALIZATIONS per speed: the design's first shape (PRIMARY_SHAPE), its
# own impacts and fragments, and beyond its REALIZATIONS more of the same runs in the same layout
# (impact.mk's recipe, label's rule; not in IMPACTS: the design's fit does not read them).
TRADEOFF_SCAN_R = $(shell seq 0 $$(( $(TRADEOFF_SCAN_REALIZATIONS) - 1 )))
TRADEOFF_SCAN_EXTRA_R = $(filter-out $(REALIZATION_INDICES),$(TRADEOFF_SCAN_R))
$(foreach v,$(SPEEDS),$(foreach r,$(TRADEOFF_SCAN_EXTRA_R),$(eval $(call IMPACT_RUN_RULE,$(v),$(r),$(PRIMARY_SHAPE)))))
TRADEOFF_SCAN_EXTRA := $(foreach v,$(SPEEDS),$(foreach r,$(TRADEOFF_SCAN_EXTRA_R),$(call shape_dir,$(PRIMARY_SHAPE))/fragments/v$(v)/r$(r).h5))
$(if $(TRADEOFF_SCAN_EXTRA),$(eval $(call LABEL_LIST_RULE,$(PRIMARY_SHAPE),$(TRADEOFF_SCAN_EXTRA))))
# each speed's realizations in order (the stage takes the first n of each)
TRADEOFF_SCAN := $(foreach v,$(SPEEDS),$(foreach r,$(TRADEOFF_SCAN_R),$(call shape_dir,$(PRIMARY_SHAPE))/fragments/v$(v)/r$(r).h5))

# Resolution (elements across the sphere at fixed D and material): per TRADEOFF_RESOLUTIONS name
# (n<elements>) a sub-make with RESOLUTION set builds that resolution's specimens, its own
# calibration (the micro parameters recalibrated to the targets), the reference ensemble's impacts
# and fragments, and the tensile test at the reference rate with the study's micro parameters (held
# fixed), under $(SPECIMENS)/resolution/<name>. The scale's own resolution is the reference above.
# One sub-make at a time (each runs the build node: two at once would race in the build folder).
resolution_data = $(call data_of,$(DATA_ROOT)/$(SCALE)/resolution/$(1))
resolution_outputs = $(call resolution_data,$(1))/calibration.h5 $(call resolution_data,$(1))/tradeoff/tensile/reference.h5 \
  $(foreach r,$(TRADEOFF_R),$(call resolution_data,$(1))/tradeoff/ensemble/reference/fragments/r$(r).h5)
ifeq ($(RESOLUTION),)
define TRADEOFF_RESOLUTION_RULE
$(call resolution_outputs,$(1)) &: $(TRADEOFF_DIR)/resolution/$(1).toml FORCE | $(2)
	+$(MAKE) --no-print-directory SCALE=$(SCALE) VARIANT=$(VARIANT) PRESET=$(PRESET) DATA_ROOT=$(DATA_ROOT) THREADS=$(THREADS) RUN='$(RUN)' BUILD=$(BUILD) JOBS=$(JOBS) RESOLUTION=$(1) RESOLUTION_FILE=$(TRADEOFF_DIR)/resolution/$(1).toml tradeoff-resolution-runs
endef
$(TRADEOFF_DIR)/resolution/%.toml: $(DATA)/tradeoff.mk
	@test -f $@ || { echo "$@: not written by fragsim-params --tradeoff-design"; exit 1; }
TRADEOFF_RESOLUTION_PREVIOUS :=
$(foreach n,$(TRADEOFF_RESOLUTIONS),$(eval $(call TRADEOFF_RESOLUTION_RULE,$(n),$(TRADEOFF_RESOLUTION_PREVIOUS)))$(eval TRADEOFF_RESOLUTION_PREVIOUS := $(call resolution_outputs,$(n))))
TRADEOFF_RESOLUTION_INPUTS := $(foreach n,$(TRADEOFF_RESOLUTIONS),$(call resolution_outputs,$(n)))
# the stage's --resolution arguments: the scale's own resolution first, then each row's
# resolution_args(elements across, calibration, tensile test, fragments)
resolution_args = --resolution calibration=$(1)@$(2) --resolution tensile=$(1)@$(3) $(foreach f,$(4),--resolution fragments=$(1)@$(f))
TRADEOFF_RESOLUTION_ARGS := $(call resolution_args,$(TRADEOFF_RESOLUTION_DEFAULT),$(DATA)/calibration.h5,$(TRADEOFF_DIR)/tensile/reference.h5,$(TRADEOFF_FRAGMENTS_reference_)) \
  $(foreach n,$(TRADEOFF_RESOLUTIONS),$(call resolution_args,$(TRADEOFF_RESOLUTION_ELEMENTS_$(n)),$(call resolution_data,$(n))/calibration.h5,$(call resolution_data,$(n))/tradeoff/tensile/reference.h5,$(foreach r,$(TRADEOFF_R),$(call resolution_data,$(n))/tradeoff/ensemble/reference/fragments/r$(r).h5)))
endif
.PHONY: tradeoff-resolution-runs
tradeoff-resolution-runs: $(DATA)/calibration.h5 $(TRADEOFF_DIR)/tensile/reference.h5 $(TRADEOFF_FRAGMENTS_reference_)

$(STAMPS)/tradeoff.toml: $(BIN)/fragsim-params FORCE
	$(call param_stamp,--stage tradeoff,$(TRADEOFF_STAGE_PARAMS))

$(DATA)/tradeoff.h5: $(TRADEOFF_ELASTIC) $(TRADEOFF_ELASTIC_REFERENCE) $(TRADEOFF_FRAGMENTS) $(TRADEOFF_TENSILE) $(TRADEOFF_DIR)/tensile/reference.h5 $(TRADEOFF_SCAN) $(TRADEOFF_RESOLUTION_INPUTS) $(BIN)/fragsim-tradeoff $(STAMPS)/tradeoff.toml
	$(RUN) $(BIN)/fragsim-tradeoff $(addprefix --params ,$(TRADEOFF_STAGE_PARAMS)) $(STAGE_FLAGS) --elastic-reference $(TRADEOFF_ELASTIC_REFERENCE) $(addprefix --elastic ,$(TRADEOFF_ELASTIC)) $(addprefix --reference ,$(TRADEOFF_FRAGMENTS_reference_)) $(TRADEOFF_ENSEMBLE_ARGS) --tensile-reference $(TRADEOFF_DIR)/tensile/reference.h5 $(TRADEOFF_TENSILE_ARGS) $(addprefix --scan ,$(TRADEOFF_SCAN)) $(TRADEOFF_RESOLUTION_ARGS) -o $@

$(eval $(call FIGURE_RULE,12,fig12_tradeoff,$(DATA)/tradeoff.h5))
# (FIGURE_RULE adds figure 12 to the report's figures; the report shows it only with the section)
REPORT_FIGURES := $(filter-out $(FIGURES_DIR)/fig12_tradeoff.pdf,$(REPORT_FIGURES)) $(if $(wildcard $(DATA)/report/tradeoff.tex),$(FIGURES_DIR)/fig12_tradeoff.pdf)
FIGURE_FILES := $(filter-out $(FIGURES_DIR)/fig12_tradeoff.%,$(FIGURE_FILES))

$(DATA)/report/tradeoff.tex $(DATA)/report/tradeoff.md &: $(DATA)/tradeoff.h5 pipeline/report/tradeoff.py pipeline/report/texlib.py $(PYTHON_LIB)
	@mkdir -p $(@D)
	$(REPORT_PYTHON) pipeline/report/tradeoff.py --tex $(DATA)/report/tradeoff.tex --markdown $(DATA)/report/tradeoff.md $(DATA)/tradeoff.h5

.PHONY: tradeoff
tradeoff: $(DATA)/tradeoff.h5 fig12 $(DATA)/report/tradeoff.tex
