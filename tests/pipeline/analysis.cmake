# Tests of the analysis library and the label/fit stages (issue 5). Included from tests/CMakeLists.txt.
include(GoogleTest)
if(TARGET fragsim_analysis)
  find_package(Boost REQUIRED)  # Boost.Graph (headers): an independent check of the labelling
  add_executable(test_fragments ${CMAKE_CURRENT_LIST_DIR}/../unit/test_fragments.cpp)
  target_link_libraries(test_fragments PRIVATE fragsim_analysis Boost::headers GTest::gtest_main)
  gtest_discover_tests(test_fragments DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
  add_executable(test_fits ${CMAKE_CURRENT_LIST_DIR}/../unit/test_fits.cpp)
  target_link_libraries(test_fits PRIVATE fragsim_analysis GTest::gtest_main)
  gtest_discover_tests(test_fits DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  add_executable(test_fits_study ${CMAKE_CURRENT_LIST_DIR}/../unit/test_fits_study.cpp)
  target_link_libraries(test_fits_study PRIVATE fragsim_analysis GTest::gtest_main)
  gtest_discover_tests(test_fits_study DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  add_executable(test_cracks ${CMAKE_CURRENT_LIST_DIR}/../unit/test_cracks.cpp)
  target_link_libraries(test_cracks PRIVATE fragsim_analysis GTest::gtest_main)
  gtest_discover_tests(test_cracks TEST_PREFIX "cracks." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
  add_executable(test_tradeoff ${CMAKE_CURRENT_LIST_DIR}/../unit/test_tradeoff.cpp)
  target_link_libraries(test_tradeoff PRIVATE fragsim_analysis GTest::gtest_main)
  gtest_discover_tests(test_tradeoff DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)
  add_executable(test_first_damage ${CMAKE_CURRENT_LIST_DIR}/../unit/test_first_damage.cpp)
  target_link_libraries(test_first_damage PRIVATE fragsim_analysis GTest::gtest_main)
  gtest_discover_tests(test_first_damage TEST_PREFIX "first_damage." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)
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
