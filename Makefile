# fragsim — the reproduction as a DAG: params/ -> artifacts under data/$(SCALE)/ -> figures, report.
#   make                 install missing packages, build, run the smoke reproduction
#   make SCALE=paper     the study's sizes (params/scale/paper.toml)
#   make test            build and run every test
#   make bench           engine benchmarks (figures, not tests)
#   make specimens       pack + bond the sphere and the bar at $(SCALE)
#   make calibration     tensile test + calibration loop + stress-strain figure
#   make impacts         every (shape, speed, realization) of the design in params/impact.toml
#   make fragments, fit  label every impact; the statistics and macros per Weibull shape
#   make figures, figN   every figure of SPEC §5 (N = 2..11, the study's numbering)
#   make paper           the report (PDF) after verifying the provenance of what it uses
#   make tradeoff        the speed-accuracy map (params/tradeoff.toml): tradeoff.h5, figure 12 and
#                        the report's section (not part of `make`)
# Variables:
#   SCALE   smoke | paper | any params/scale/<name>.toml            (default smoke)
#   RUN     launcher prefixed to every stage command, e.g. RUN="srun -n1 -c2"
#   THREADS OpenMP threads per stage (0: the runtime's default)
#   VARIANT, PRESET  a model variant (params/variants/) and a speed-accuracy preset (params/preset/)
#   RESOLUTION, RESOLUTION_FILE  a resolution of the speed-accuracy map (set by `make tradeoff`)
#   DATA_ROOT  where artifacts go (default data; artifacts under $(DATA_ROOT)/$(SCALE))
#   BUILD, JOBS, CMAKE_FLAGS  build folder, parallel build jobs, CMake options
BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release
SCALE ?= smoke
RUN ?=
THREADS ?= 0

DATA_ROOT ?= data
# A model variant (params/variants/<name>.toml, applied after the scale file) gets its own
# calibration, impacts, fragments, fits, figures and report under $(DATA); the specimens are the
# scale's, shared by every variant ($(SPECIMENS)): a variant never changes a specimen.
VARIANT ?=
VARIANT_FILE := $(if $(VARIANT),params/variants/$(VARIANT).toml)
# A preset (params/preset/<name>.toml: fast, default, reference; docs/speed-accuracy.md) sets
# the knobs that trade speed for accuracy, applied after the variant; its artifacts go under
# $(DATA)/preset/<name> (the specimens stay the scale's).
PRESET ?=
PRESET_FILE := $(if $(PRESET),params/preset/$(PRESET).toml)
# A resolution (the speed-accuracy map's rows; pipeline/tradeoff.mk runs them): the overlay
# RESOLUTION_FILE (D1, d and the packings' counts, written by fragsim-params --tradeoff-design) is
# applied after the scale to every stage, the specimens included, which go under
# $(DATA_ROOT)/$(SCALE)/resolution/$(RESOLUTION).
RESOLUTION ?=
RESOLUTION_FILE ?=
OVERLAY_FILES := $(RESOLUTION_FILE) $(VARIANT_FILE) $(PRESET_FILE)
OVERLAY_FLAGS := $(addprefix --variant ,$(OVERLAY_FILES))
# data_of(specimens folder): the folder of the variant's and preset's artifacts on those specimens
data_of = $(1)$(if $(VARIANT),/variants/$(VARIANT))$(if $(PRESET),/preset/$(PRESET))
SPECIMENS := $(DATA_ROOT)/$(SCALE)$(if $(RESOLUTION),/resolution/$(RESOLUTION))
DATA := $(call data_of,$(SPECIMENS))
SCALE_FILE := params/scale/$(SCALE).toml
BIN := $(BUILD)/stages
STAGE_FLAGS = --scale $(SCALE_FILE) $(OVERLAY_FLAGS) --threads $(THREADS)
SPECIMEN_FLAGS = --scale $(SCALE_FILE) $(addprefix --variant ,$(RESOLUTION_FILE)) --threads $(THREADS)
# Parameter stamps: $(STAMPS)/<stage>.toml holds the canonical text of the parameters a stage
# reads (fragsim-params, the stage's own scope), rewritten only when that text changes. Stages
# depend on their stamp, not on the parameter files: a touch, a comment, or a key only another
# stage reads (the impact design's speeds, say) reruns nothing. `+`: also under make -n/-q, so that
# a dry run compares the stamps' real timestamps.
STAMPS := $(DATA)/params
SPECIMEN_STAMPS := $(SPECIMENS)/params
param_stamp = +@$(BIN)/fragsim-params $(1) $(addprefix --params ,$(2)) --scale $(SCALE_FILE) $(OVERLAY_FLAGS) -o $@
specimen_param_stamp = +@$(BIN)/fragsim-params $(1) $(addprefix --params ,$(2)) --scale $(SCALE_FILE) $(addprefix --variant ,$(RESOLUTION_FILE)) -o $@
.PHONY: FORCE
FORCE:

# Idle OpenMP threads sleep: stages sharing cores under make -jN do not starve each other.
OMP_WAIT_POLICY ?= passive
export OMP_WAIT_POLICY

.PHONY: all deps configure build test bench demo specimens clean clean-data
.DEFAULT_GOAL := all
# A stage killed mid-run never leaves its target (the artifact layer writes a temporary and
# renames it); this removes a target whose recipe failed after it was written, too.
.DELETE_ON_ERROR:

# The smoke reproduction (and any SCALE): specimens, calibration, impacts, fragments, fits, every
# figure and the report.
all: specimens calibration table1 impacts fit figures $(if $(wildcard pipeline/report.mk),paper)

deps:
	@pipeline/install-deps.sh

$(BUILD)/CMakeCache.txt: | deps
	@cmake -S . -B $(BUILD) $(CMAKE_FLAGS) > $(BUILD).configure.log 2>&1 || { cat $(BUILD).configure.log; exit 1; }

# The build is a node of the DAG: stage executables are prerequisites of the artifacts they make,
# so changed code rebuilds exactly the artifacts downstream of it (an unchanged executable keeps
# its timestamp and rebuilds nothing).
build: deps $(BUILD)/CMakeCache.txt
	+@cmake --build $(BUILD) -j$(JOBS) > $(BUILD).build.log 2>&1 || { tail -n 60 $(BUILD).build.log; echo "build failed (full log: $(BUILD).build.log)"; exit 1; }
	+@test -x $(BIN)/fragsim-pack

# `+`: also under `make -n`/`-q`, so that a dry run sees the executables' real timestamps.
$(BIN)/fragsim-%: build
	+@:

ifeq ($(wildcard $(SCALE_FILE)),)
$(error no scale file $(SCALE_FILE): SCALE must name a file in params/scale/)
endif
# $(call require_overlay,VAR,FILE,KIND,FOLDER): stops make when VAR is set but names no file
# params/FOLDER/ (FILE: what VAR names).
require_overlay = $(if $($(1)),$(if $(wildcard $(2)),,$(error no $(3) file $(2): $(1) must name a file in params/$(4)/)))
$(call require_overlay,VARIANT,$(VARIANT_FILE),variant,variants)
ifneq ($(RESOLUTION),)
ifeq ($(wildcard $(RESOLUTION_FILE)),)
$(error RESOLUTION=$(RESOLUTION) needs its overlay RESOLUTION_FILE (no file '$(RESOLUTION_FILE)'): `make tradeoff` writes and passes it)
endif
endif
$(call require_overlay,PRESET,$(PRESET_FILE),preset,preset)

# The Python the figures and the report share: the number formatter and the artifact schemas
# (pipeline/pylib/artifact_schema.json, fragsim-schema's JSON): a prerequisite of every script's output.
PYTHON_LIB := pipeline/pylib/numfmt.py pipeline/pylib/schema.py pipeline/pylib/artifact_schema.json

include pipeline/specimen.mk
include pipeline/calibrate.mk
include pipeline/survey.mk
include pipeline/impact.mk
include pipeline/analysis.mk
include pipeline/figures.mk
include pipeline/tradeoff.mk
-include pipeline/report.mk

demo: build
	@$(BUILD)/stages/fragsim_demo

test: build
	@cd $(BUILD) && ctest --output-on-failure --no-tests=error

bench: build
	@$(BUILD)/bench/bench_engine --benchmark_counters_tabular=true

clean-data:
	rm -rf $(DATA)

clean:
	rm -rf $(BUILD) $(BUILD).configure.log
