# Analysis (SPEC §5.8–5.10): `label` turns every impact into a fragments artifact, `fit`
# takes those of one Weibull shape to its fit artifact, pipeline/report/results.py that to the
# report's macros (results.tex). $(IMPACTS), $(SHAPES)
# and shape_dir come from pipeline/impact.mk. `label` reads params/analysis.toml [cracks] (the
# g(theta) rules) and [run_length] (the cut-off times of /run_length; the fragments themselves
# have no parameters), `fit` all of it.

ANALYSIS_PARAMS := params/analysis.toml
fragments_of = $(patsubst $(call shape_dir,$(1))/impact/%,$(call shape_dir,$(1))/fragments/%,$(IMPACTS_k$(1)))
FRAGMENTS := $(foreach k,$(SHAPES),$(call fragments_of,$(k)))

$(STAMPS)/label.toml: $(BIN)/fragsim-params FORCE
	$(call param_stamp,--stage label,$(ANALYSIS_PARAMS))
$(STAMPS)/fit.toml: $(BIN)/fragsim-params FORCE
	$(call param_stamp,--stage fit,$(ANALYSIS_PARAMS))

# LABEL_LIST_RULE(shape, fragments): label's rule for those fragments of shape k (the tradeoff's
# scan labels its extra realizations with it); LABEL_RULE: the design's.
define LABEL_LIST_RULE
$(2): $(call shape_dir,$(1))/fragments/%.h5: $(call shape_dir,$(1))/impact/%.h5 $(BIN)/fragsim-label $(STAMPS)/label.toml
	@mkdir -p $$(@D)
	$(RUN) $(BIN)/fragsim-label --params $(ANALYSIS_PARAMS) $(STAGE_FLAGS) --in $$< -o $$@
endef
LABEL_RULE = $(call LABEL_LIST_RULE,$(1),$(call fragments_of,$(1)))
$(foreach k,$(SHAPES),$(eval $(call LABEL_RULE,$(k))))

# The design's speed of the two-part fit (TWO_PART_SPEED from design.mk; empty: none)
# reaches fit as --two-part-speed; its stamp, rewritten only when it changes, reruns the fits.
two_part_flag = $(if $(TWO_PART_SPEED),--two-part-speed $(TWO_PART_SPEED))
$(STAMPS)/fit_two_part_speed.txt: FORCE
	+@mkdir -p $(@D); echo '$(TWO_PART_SPEED)' | cmp -s - $@ 2>/dev/null || echo '$(TWO_PART_SPEED)' > $@

# One fit per shape, and its macro file from it (a Python rule: a change of results.py or of the
# shared Python remakes the macros, not the fit). The second shape's macros carry the prefix `alt`
# (\altvth, \altfsv{...}{...}) so that the report can read both.
macro_prefix = $(if $(filter $(1),$(PRIMARY_SHAPE)),,--prefix alt)
RESULTS_PY := pipeline/report/results.py
define FIT_RULE
$(call shape_dir,$(1))/fit.h5: $(call fragments_of,$(1)) $(BIN)/fragsim-fit $(STAMPS)/fit.toml $(STAMPS)/fit_two_part_speed.txt
	$(RUN) $(BIN)/fragsim-fit --params $(ANALYSIS_PARAMS) $(STAGE_FLAGS) $$(addprefix --in ,$(call fragments_of,$(1))) $$(two_part_flag) -o $$@
$(call shape_dir,$(1))/results.tex: $(call shape_dir,$(1))/fit.h5 $(RESULTS_PY) pipeline/report/texlib.py $(PYTHON_LIB)
	/usr/bin/python3 -B $(RESULTS_PY) --out $$@ --scale $(SCALE) $(call macro_prefix,$(1)) $$<
endef
$(foreach k,$(SHAPES),$(eval $(call FIT_RULE,$(k))))

FITS := $(foreach k,$(SHAPES),$(call shape_dir,$(k))/fit.h5)
RESULTS_TEX := $(foreach k,$(SHAPES),$(call shape_dir,$(k))/results.tex)

.PHONY: fragments fit
fragments: $(FRAGMENTS)
fit: $(FITS) $(RESULTS_TEX)
