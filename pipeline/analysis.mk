# Analysis (SPEC §5.8–5.10, issue 5): `label` turns every impact into a fragments artifact, `fit`
# takes them all to the fit artifact and the report's LaTeX macros. $(IMPACTS) is defined in
# pipeline/impact.mk. `label` reads no key of params/analysis.toml (fragments have no parameters)
# but loads it, so it is a prerequisite like every --params file.

ANALYSIS_PARAMS := params/analysis.toml
FRAGMENTS := $(patsubst $(DATA)/impact/%,$(DATA)/fragments/%,$(IMPACTS))

$(FRAGMENTS): $(DATA)/fragments/%.h5: $(DATA)/impact/%.h5 $(BIN)/fragsim-label $(ANALYSIS_PARAMS) $(SCALE_FILE)
	@mkdir -p $(@D)
	$(RUN) $(BIN)/fragsim-label --params $(ANALYSIS_PARAMS) $(STAGE_FLAGS) --in $< -o $@

# One command writes both (a grouped target: make runs it once for the pair).
$(DATA)/fit.h5 $(DATA)/results.tex &: $(FRAGMENTS) $(BIN)/fragsim-fit $(ANALYSIS_PARAMS) $(SCALE_FILE)
	$(RUN) $(BIN)/fragsim-fit --params $(ANALYSIS_PARAMS) $(STAGE_FLAGS) $(addprefix --in ,$(FRAGMENTS)) --macros $(DATA)/results.tex -o $(DATA)/fit.h5

.PHONY: fragments fit
fragments: $(FRAGMENTS)
fit: $(DATA)/fit.h5 $(DATA)/results.tex
