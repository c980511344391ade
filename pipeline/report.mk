# The report (paper/report.tex -> $(DATA)/report/fragsim_report.pdf; docs/report.md).
# Included by the Makefile after pipeline/figures.mk. It uses: $(DATA), $(BIN),
# $(REPORT_FIGURES) (the figure PDFs), $(CALIBRATION), $(SPECIMEN_SPHERE), $(IMPACTS),
# $(FIG_IMPACT_ARTIFACT) (the impact of the wave figure), $(FITS) (one fit per Weibull shape, the
# main scan first) and $(RESULTS_TEX) (their macro files, in the same order).
#
# 1. verified.stamp: fragsim-verify checks the provenance chain of every artifact the report
#    uses (files present, unchanged since written, the ones their consumers read); the stamp is
#    touched only when it passes, and the PDF depends on it.
# 2. Macro files under $(DATA)/report/, each from one pipeline/report/*.py reading artifacts only:
#    params.tex (parameter table), calibration.tex, impact.tex, cost.tex (compute cost from the
#    stages' .cost records), fits.tex (\input's $(RESULTS_TEX), the Weibull shape of each scan).
# 3. The PDF: latexmk in the source root, TEXINPUTS = paper/, $(DATA)/report/ and the figures'
#    folder, so one paper/report.tex serves every scale. `-g`: make has decided the PDF is out of
#    date, so latexmk must not skip the run by its own file list (it misses a section file that
#    \IfFileExists did not find last time, such as tradeoff.tex or variants.tex once made). Its log goes to a file; on failure the
#    LaTeX error (else the log's tail) is printed. An undefined macro, a missing figure and an
#    undefined reference all fail the build.

CALIBRATION ?= $(DATA)/calibration.h5
SPECIMEN_SPHERE ?= $(SPECIMENS)/specimen_sphere.h5
REPORT_PYTHON ?= /usr/bin/python3 -B
LATEXMK ?= latexmk

REPORT_DIR := $(DATA)/report
REPORT_PDF := $(REPORT_DIR)/fragsim_report.pdf
REPORT_VERIFIED := $(REPORT_DIR)/verified.stamp
REPORT_LIB := pipeline/report/texlib.py $(PYTHON_LIB)
REPORT_MACROS := $(addprefix $(REPORT_DIR)/,params.tex calibration.tex impact.tex cost.tex fits.tex table1.tex)
# The model variants' impact table, when `make variants` has made it (pipeline/survey.mk).
REPORT_MACROS += $(wildcard $(REPORT_DIR)/variants.tex)
# The speed-accuracy map's section, when `make tradeoff` has made it (pipeline/tradeoff.mk).
REPORT_MACROS += $(wildcard $(REPORT_DIR)/tradeoff.tex)
REPORT_SOURCES := $(wildcard paper/*.tex)
REPORT_VERIFY_ARTIFACTS = $(FITS) $(CALIBRATION) $(FIG_IMPACT_ARTIFACT) $(SPECIMEN_SPHERE)

report_empty :=
report_space := $(report_empty) $(report_empty)
# paper/, the macro files, the figures' folder(s); the trailing ':' keeps TeX's own search path.
REPORT_TEXINPUTS = $(subst $(report_space),:,$(strip $(abspath paper $(REPORT_DIR) \
  $(or $(sort $(dir $(REPORT_FIGURES))),$(DATA)/figures/)))):

$(REPORT_VERIFIED): $(REPORT_VERIFY_ARTIFACTS) $(BIN)/fragsim-verify
	@mkdir -p $(@D)
	$(BIN)/fragsim-verify --quiet $(REPORT_VERIFY_ARTIFACTS)
	@touch $@

# (order-only on the stamp: verification runs first, but a new stamp rewrites no macro file)
$(REPORT_DIR)/params.tex: $(CALIBRATION) $(SPECIMEN_SPHERE) $(FIG_IMPACT_ARTIFACT) $(FITS) pipeline/report/params.py $(REPORT_LIB) | $(REPORT_VERIFIED)
	$(REPORT_PYTHON) pipeline/report/params.py --out $@ --calibration $(CALIBRATION) --specimen $(SPECIMEN_SPHERE) --impact $(FIG_IMPACT_ARTIFACT) $(addprefix --fit ,$(FITS))

$(REPORT_DIR)/calibration.tex: $(CALIBRATION) pipeline/report/calibration.py $(REPORT_LIB) | $(REPORT_VERIFIED)
	$(REPORT_PYTHON) pipeline/report/calibration.py --out $@ $(CALIBRATION)

$(REPORT_DIR)/impact.tex: $(FIG_IMPACT_ARTIFACT) $(IMPACTS) $(CALIBRATION) $(SPECIMEN_SPHERE) pipeline/report/impact.py $(REPORT_LIB) | $(REPORT_VERIFIED)
	$(REPORT_PYTHON) pipeline/report/impact.py --out $@ --shown $(FIG_IMPACT_ARTIFACT) --calibration $(CALIBRATION) --specimen $(SPECIMEN_SPHERE) $(IMPACTS)

# (the .cost records are written with their artifacts: a rebuilt artifact is a newer prerequisite
# here or upstream of one)
$(REPORT_DIR)/cost.tex: $(FITS) $(CALIBRATION) $(SPECIMEN_SPHERE) $(IMPACTS) pipeline/report/cost.py $(REPORT_LIB) | $(REPORT_VERIFIED)
	$(REPORT_PYTHON) pipeline/report/cost.py --out $@ $(FITS) $(CALIBRATION) $(SPECIMEN_SPHERE)

$(REPORT_DIR)/fits.tex: $(FITS) $(RESULTS_TEX) pipeline/report/fits.py $(REPORT_LIB) | $(REPORT_VERIFIED)
	$(REPORT_PYTHON) pipeline/report/fits.py --out $@ $(addprefix --fit ,$(FITS)) $(addprefix --results ,$(RESULTS_TEX))

# The run-length table: per Weibull shape and speed, the fragments counting only the
# beams broken by each cut-off of analysis.toml [run_length] (the fragments' /run_length); \input
# in paper/report.tex's subsection "Run length" (not a macro file), with a Markdown copy for the
# docs/results.md. One command writes both (a grouped target).
REPORT_RUNLENGTH := $(REPORT_DIR)/runlength.tex
$(REPORT_RUNLENGTH) $(REPORT_DIR)/runlength.md &: $(FRAGMENTS) pipeline/report/runlength.py $(REPORT_LIB) | $(REPORT_VERIFIED)
	$(REPORT_PYTHON) pipeline/report/runlength.py --out $(REPORT_RUNLENGTH) --markdown $(REPORT_DIR)/runlength.md $(FRAGMENTS) > /dev/null
REPORT_MACROS += $(REPORT_RUNLENGTH)

# Cracks over time and the first diffuse damage, per speed of the main scan: its
# fragments' /cracks (onset, spacing at the onset and at the end) and /first_damage, bootstrapped
# over realizations with its fit's analysis.bootstrap settings; \fsCrk{key}{speed} and
# \fsCrackTimeTable, with a Markdown copy for docs/results.md. One command writes both.
REPORT_CRACKS := $(REPORT_DIR)/cracks.tex
$(REPORT_CRACKS) $(REPORT_DIR)/cracks.md &: $(call fragments_of,$(PRIMARY_SHAPE)) $(DATA)/fit.h5 $(FIG_IMPACT_ARTIFACT) pipeline/report/cracks.py $(REPORT_LIB) | $(REPORT_VERIFIED)
	$(REPORT_PYTHON) pipeline/report/cracks.py --out $(REPORT_CRACKS) --markdown $(REPORT_DIR)/cracks.md --fit $(DATA)/fit.h5 --shown $(FIG_IMPACT_ARTIFACT) $(call fragments_of,$(PRIMARY_SHAPE)) > /dev/null
REPORT_MACROS += $(REPORT_CRACKS)

$(REPORT_PDF): paper/report.tex $(REPORT_SOURCES) $(REPORT_MACROS) $(RESULTS_TEX) $(REPORT_FIGURES) $(REPORT_VERIFIED)
	@mkdir -p $(@D)
	@echo "latexmk paper/report.tex -> $@ (log: $(REPORT_DIR)/latexmk.log)"
	@TEXINPUTS=$(REPORT_TEXINPUTS) $(LATEXMK) -norc -g -pdf -interaction=nonstopmode -halt-on-error \
	  -output-directory=$(REPORT_DIR) -jobname=fragsim_report paper/report.tex > $(REPORT_DIR)/latexmk.log 2>&1 || \
	  { grep -m3 -A7 '^!' $(REPORT_DIR)/fragsim_report.log 2> /dev/null || tail -n 40 $(REPORT_DIR)/latexmk.log; \
	    echo "report: LaTeX failed (logs: $(REPORT_DIR)/latexmk.log, $(REPORT_DIR)/fragsim_report.log)"; exit 1; }
	@if grep -E "There were undefined references|Reference .* undefined|Citation .* undefined" $(REPORT_DIR)/fragsim_report.log; then \
	  echo "report: undefined references (log: $(REPORT_DIR)/fragsim_report.log)"; exit 1; fi
	@touch $@

.PHONY: paper
paper: $(REPORT_PDF)
