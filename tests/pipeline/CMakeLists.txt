# Pipeline tests: bash scripts driving the stage executables and the Makefile at the
# tiny scale (params/scale/tiny.toml), each in a fresh temporary folder, with artifact checks in
# artifact_checks.py (run under /usr/bin/python3: Debian's h5py and numpy). Each test takes the
# stage executables' folder and the source folder; `ctest -L pipeline` runs them all.
# Added from tests/CMakeLists.txt with add_subdirectory(pipeline).
if(NOT (TARGET fragsim-pack AND TARGET fragsim-bond))
  message(STATUS "pipeline tests: no fragsim-pack/fragsim-bond targets, skipped")
  return()
endif()

get_filename_component(FRAGSIM_PIPELINE_SOURCE_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

# fragsim_pipeline_test(NAME SCRIPT TIMEOUT_S [SCRIPT ARGS...])
function(fragsim_pipeline_test name script timeout)
  add_test(NAME pipeline_${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script} $<TARGET_FILE_DIR:fragsim-pack>
                   ${FRAGSIM_PIPELINE_SOURCE_ROOT} ${ARGN})
  # 77: inconclusive, the executables under test were rebuilt while it ran (lib.sh finish)
  set_tests_properties(pipeline_${name} PROPERTIES TIMEOUT ${timeout} LABELS pipeline SKIP_RETURN_CODE 77)
endfunction()

# 1. pack -> bond for the sphere and the bar; contents, figures, units, provenance, sidecars (~5 s)
fragsim_pipeline_test(smoke test_smoke.sh 120)
# 2. same seed -> bit-identical, 1 or 2 threads (also above the OpenMP threshold); other seeds (~12 s)
fragsim_pipeline_test(determinism test_determinism.sh 240)
# 3. SIGKILL/SIGTERM while computing and while writing; failed stages leave no target (~8 s)
fragsim_pipeline_test(atomicity test_atomicity.sh 120)
# 4. bad input: parameter files, scale files, input artifacts, command lines (~2-5 s each)
fragsim_pipeline_test(bad_params test_bad_input.sh 120 params)
fragsim_pipeline_test(bad_scale test_bad_input.sh 120 scale)
fragsim_pipeline_test(bad_artifacts test_bad_input.sh 120 artifacts)
fragsim_pipeline_test(bad_cli test_bad_input.sh 120 cli)
# 4b. damaged and wrong-kind input artifacts: a checkpoint with a flipped bit (discarded,
# restart from step 0), content hashes verified by every stage, physical ranges, wrong kinds (~15 s)
if(TARGET fragsim-calibrate AND TARGET fragsim-impact AND TARGET fragsim-label AND TARGET fragsim-fit
   AND TARGET fragsim-verify)
  fragsim_pipeline_test(bad_hashed_inputs test_bad_artifacts.sh 300)
  # 4c. values that void a result or were refused for the wrong cause: damping
  # the step cannot resolve, runs without end, shapes that carve nothing, a density the specimen
  # contradicts, an energy balance above its limit; a killed run's temporaries; the design reader (~15 s)
  fragsim_pipeline_test(void_params test_void_params.sh 300)
  # 4d. the knobs at their extremes: v_i 1e-3 .. 5000 m/s, dt 1e-15 s and 0.99 / 1.01 of
  # the critical step for both integrators, the wall-time limit, Weibull k 1e-3 .. 1e6, plate modulus 1 Pa
  # .. 1e14 Pa, mass scale 1e-30 .. 1e4: a correct result or a clear refusal, never NaN (~15 s)
  fragsim_pipeline_test(extremes test_extremes.sh 300)
endif()
# 5. the DAG through the Makefile (~60-90 s), its dry run (~30 s), a failing build (~5 s).
# The first two run `make` with BUILD = this build folder, whose `build` node runs
# `cmake --build` here: nothing else may run meanwhile (it could relink what another test runs).
# Their timeouts leave room for a warm-up build when this folder is behind its sources.
fragsim_pipeline_test(dag test_dag.sh 1800)
fragsim_pipeline_test(make_dryrun test_make_dryrun.sh 1800)
# 5b. the speed-accuracy map through the Makefile at the tiny scale: make tradeoff, its
# artifact, figure 12, the report section, a cost-only knob that changes nothing (~60 s)
fragsim_pipeline_test(tradeoff test_tradeoff.sh 1800)
set_tests_properties(pipeline_dag pipeline_make_dryrun pipeline_tradeoff PROPERTIES RUN_SERIAL TRUE RESOURCE_LOCK fragsim_build_tree)
# (its BUILD is a scratch folder with links to the stage executables: no lock needed)
fragsim_pipeline_test(make_build_error test_make_build_error.sh 120)
# 6. fragsim-verify on a pack -> bond chain: passes intact; replaced, truncated, missing and modified files fail naming the file (~10 s)
fragsim_pipeline_test(verify test_verify.sh 180)
# 7. the XDMF sidecar checker on synthetic sidecars, good and broken (~1 s); it checks
# every sidecar the pipeline makes in test_smoke.sh (specimens), test_impact.sh and
# test_label_fit.sh (every sidecar under the scratch DATA_ROOT: specimens, impacts, fragments)
add_test(NAME pipeline_xdmf_checker COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_xdmf.py --self-test)
set_tests_properties(pipeline_xdmf_checker PROPERTIES TIMEOUT 60 LABELS pipeline)
# 8. the fuzz suite: >= 200 generated cases, seeded -- mutated parameter files (wrong
# type, missing, unknown and duplicated keys, NaN, +-inf, 0, negative, huge, tiny, empty, garbage),
# impact command-line values, the design reader, damaged and wrong input artifacts (truncation, bit
# flips, another kind, a missing dataset, a wrong shape, NaN, wrong units, empty, a directory, a
# missing path); each must end in a refusal naming the file and the key or dataset, or in a result
# checked to be legitimate (~100 s in all; `test_fuzz.py BIN SRC --list` lists the cases). One ctest
# per share of the cases (fuzz/runner.py FAMILIES), each making its own good artifacts (~5 s).
if(TARGET fragsim-calibrate AND TARGET fragsim-survey AND TARGET fragsim-impact AND TARGET fragsim-label
   AND TARGET fragsim-fit AND TARGET fragsim-verify)
  foreach(family params_specimen params_runs hdf5 cli)
    add_test(NAME pipeline_fuzz_${family}
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_fuzz.py $<TARGET_FILE_DIR:fragsim-pack>
                     ${FRAGSIM_PIPELINE_SOURCE_ROOT} --family ${family})
    # 77: inconclusive, the executables under test were rebuilt while it ran
    set_tests_properties(pipeline_fuzz_${family} PROPERTIES TIMEOUT 400 LABELS pipeline SKIP_RETURN_CODE 77)
  endforeach()
endif()
# 7. the DAG under a real Slurm scheduler: installs Debian's Slurm (install-deps.sh
# --slurm), starts a single-node Slurm of its own; make -j4 RUN="srun -n1 -c1" gives the local
# run's content hashes; an impact cancelled with scancel resumes from its checkpoint (~35 s,
# ~45 s when it installs the packages). Skips only when not root or Slurm cannot be installed.
fragsim_pipeline_test(slurm test_slurm.sh 1200)
set_tests_properties(pipeline_slurm PROPERTIES LABELS "pipeline;slurm")
