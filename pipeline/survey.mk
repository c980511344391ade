# Table 1 from the study's own micro parameters: the tensile test on the bar, uncalibrated
# (params/beams.toml as printed in the study), for every combination of beam law x (P5) strain term
# x Hertz contact between bonded spheres, at every rate of [calibrate.survey]. One artifact per
# combination, $(DATA)/survey/<law>-<term>-<bonded>.h5, independent jobs (make -jN); the table
# ($(DATA)/report/table1.tex for the report, $(DATA)/table1.md for docs/results.md) reads them all.
# The combinations are the pipeline's, overridable: make table1 SURVEY_LAWS=printed.

SURVEY_PARAMS := params/particles.toml params/beams.toml params/calibrate.toml
SURVEY_LAWS ?= euler_bernoulli printed study_literal
SURVEY_TERMS ?= squared stretching
SURVEY_BONDED ?= 0 1

$(STAMPS)/survey.toml: $(BIN)/fragsim-params FORCE
	$(call param_stamp,--stage survey,$(SURVEY_PARAMS))

define SURVEY_RULE
$(DATA)/survey/$(1)-$(2)-$(3).h5: $(SPECIMENS)/specimen_bar.h5 $(BIN)/fragsim-survey $(STAMPS)/survey.toml
	@mkdir -p $$(@D)
	$(RUN) $(BIN)/fragsim-survey $(SURVEY_PARAMS:%=--params %) $(STAGE_FLAGS) --in $$< --bending-variant $(1) --strain-term $(2) --hertz-between-bonded $(3) -o $$@
SURVEYS += $(DATA)/survey/$(1)-$(2)-$(3).h5
endef
$(foreach l,$(SURVEY_LAWS),$(foreach t,$(SURVEY_TERMS),$(foreach b,$(SURVEY_BONDED),$(eval $(call SURVEY_RULE,$(l),$(t),$(b))))))

$(DATA)/table1.md $(DATA)/report/table1.tex &: $(SURVEYS) pipeline/report/table1.py pipeline/report/texlib.py $(PYTHON_LIB)
	@mkdir -p $(DATA)/report
	/usr/bin/python3 -B pipeline/report/table1.py --markdown $(DATA)/table1.md --tex $(DATA)/report/table1.tex $(SURVEYS)

.PHONY: survey table1
survey: $(SURVEYS)
table1: $(DATA)/table1.md $(DATA)/report/table1.tex

# Impact observables per model variant: every params/variants/*.toml (or
# VARIANTS=...) runs its own calibration, the impacts of its [impact.design] and their fragments
# (a recursive make with VARIANT=<name>, so each is the ordinary DAG); the table reads them all.
VARIANTS ?= $(basename $(notdir $(wildcard params/variants/*.toml)))
VARIANT_TABLE := $(SPECIMENS)/variants.md
# One variant after the other (each sub-make builds the code first: two at once would race in the
# build folder); the impacts of one variant run in parallel under make -jN.
.PHONY: variants
variants:
	+@for v in $(VARIANTS); do \
	  $(MAKE) --no-print-directory SCALE=$(SCALE) VARIANT=$$v DATA_ROOT=$(DATA_ROOT) THREADS=$(THREADS) fragments || exit 1; \
	done
	@mkdir -p $(SPECIMENS)/report
	/usr/bin/python3 -B pipeline/report/variants.py --markdown $(VARIANT_TABLE) --tex $(SPECIMENS)/report/variants.tex \
	  $(VARIANTS:%=$(SPECIMENS)/variants/%)
	@cat $(VARIANT_TABLE)
