# fragsim — top-level entry points.
#   make          install missing packages, build, run the default (smoke) reproduction
#   make test     build and run every test (unit, validation, pipeline)
#   make bench    engine benchmarks (figures, not tests)
# Variables: BUILD (build folder), JOBS (parallel build jobs), CMAKE_FLAGS.
BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release

.PHONY: all deps configure build test bench demo clean
.DEFAULT_GOAL := all

all: demo

deps:
	@pipeline/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) $(CMAKE_FLAGS) > $(BUILD).configure.log 2>&1 || { cat $(BUILD).configure.log; exit 1; }

build: configure
	@cmake --build $(BUILD) -j$(JOBS)

# Until the stages exist, the default reproduction is the engine demo scene.
demo: build
	@$(BUILD)/stages/fragsim_demo

test: build
	@cd $(BUILD) && ctest --output-on-failure

bench: build
	@$(BUILD)/bench/bench_engine --benchmark_counters_tabular=true

clean:
	rm -rf $(BUILD) $(BUILD).configure.log
