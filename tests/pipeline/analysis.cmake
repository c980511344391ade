# Tests of the analysis library and the label/fit stages. Included from tests/CMakeLists.txt.
include(GoogleTest)
if(TARGET fragsim_analysis)
  find_package(Boost REQUIRED)  # Boost.Graph (headers): an independent check of the labelling
  fragsim_unit_test(test_fragments test_fragments.cpp 120 fragsim_analysis Boost::headers)
  fragsim_unit_test(test_fits test_fits.cpp 300 fragsim_analysis)
  fragsim_unit_test(test_fits_study test_fits_study.cpp 300 fragsim_analysis)
  fragsim_unit_test(test_cracks test_cracks.cpp 120 fragsim_analysis PREFIX "cracks.")
  fragsim_unit_test(test_tradeoff test_tradeoff.cpp 60 fragsim_analysis)
  fragsim_unit_test(test_first_damage test_first_damage.cpp 60 fragsim_analysis PREFIX "first_damage.")
endif()
if(TARGET fragsim-label AND TARGET fragsim-fit AND TARGET fragsim-impact AND TARGET fragsim-calibrate)
  # make SCALE=tiny fit in a scratch DATA_ROOT (pack, bond, calibrate, impact, label, fit): the
  # fragments artifact's sums, the fit artifact, the macro file. Its `make` runs the `build` node
  # on this build folder, like the DAG tests: serialised with them.
  add_test(NAME pipeline_label_fit
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/test_label_fit.sh $<TARGET_FILE_DIR:fragsim-label> ${PROJECT_SOURCE_DIR})
  # (TIMEOUT: the checks take ~30 s; the untimed warm-up build of make_lib.sh up to 25 min)
  set_tests_properties(pipeline_label_fit PROPERTIES TIMEOUT 1800 LABELS pipeline SKIP_RETURN_CODE 77
                       RUN_SERIAL TRUE RESOURCE_LOCK fragsim_build_tree)
endif()
