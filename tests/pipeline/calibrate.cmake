# Tests of the tensile scene and the calibrate stage. Included from tests/CMakeLists.txt.
include(GoogleTest)
if(TARGET fragsim_scene_tensile)
  fragsim_unit_test(test_tensile_analysis test_tensile_analysis.cpp 120 fragsim_scene_tensile)
endif()
if(TARGET fragsim-calibrate AND TARGET fragsim-pack AND TARGET fragsim-bond)
  # pack -> bond -> calibrate at the tiny scale in a temporary DATA_ROOT; asserts on the artifact.
  add_test(NAME pipeline_calibrate
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/test_calibrate.sh $<TARGET_FILE_DIR:fragsim-calibrate> ${PROJECT_SOURCE_DIR})
  set_tests_properties(pipeline_calibrate PROPERTIES TIMEOUT 1800 LABELS pipeline)
endif()
