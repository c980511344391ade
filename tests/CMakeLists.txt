include(GoogleTest)
# tests/ itself: the headers shared by several test files (support/study_constants.hpp).
include_directories(${CMAKE_CURRENT_SOURCE_DIR})
function(fragsim_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE fragsim_engine GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()
# fragsim_unit_test(NAME SOURCE TIMEOUT_S LIBRARY... [PREFIX P]): the GoogleTest executable of one
# test source (under tests/unit/) linking LIBRARY..., its tests named P<suite>.<test>.
function(fragsim_unit_test name source timeout)
  cmake_parse_arguments(ARG "" "PREFIX" "" ${ARGN})
  add_executable(${name} ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/unit/${source})
  target_link_libraries(${name} PRIVATE ${ARG_UNPARSED_ARGUMENTS} GTest::gtest_main)
  if(ARG_PREFIX)
    gtest_discover_tests(${name} TEST_PREFIX "${ARG_PREFIX}" DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${timeout})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${timeout})
  endif()
endfunction()

fragsim_test(test_engine_unit
  unit/test_beam.cpp
  unit/test_beam_stiffness.cpp
  unit/test_beam_lanes.cpp
  unit/test_contact.cpp
  unit/test_contact_viscous.cpp
  unit/test_fields.cpp
  unit/test_neighbors.cpp
  unit/test_spatial_order.cpp
  unit/test_timestep.cpp
)
fragsim_test(test_engine_validation
  validation/test_hertz.cpp
  validation/test_beam_statics.cpp
  validation/test_energy.cpp
  validation/test_integrators.cpp
  validation/test_rotation.cpp
  validation/test_breaking.cpp
  validation/test_waves.cpp
  validation/test_disorder.cpp
  validation/test_determinism.cpp
  validation/test_scaling.cpp
  validation/test_printed_beam.cpp
)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/unit/io/CMakeLists.txt)
  add_subdirectory(unit/io)
endif()

if(TARGET fragsim_scene_impact)
  fragsim_unit_test(test_impact_scene test_impact_scene.cpp 900 fragsim_scene_impact fragsim_specimen)
endif()

# Pipeline tests (stages, DAG, resume, bad input): shell scripts on the tiny scale.
add_subdirectory(schema)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/CMakeLists.txt)
  add_subdirectory(pipeline)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/pipeline/calibrate.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/pipeline/impact.cmake)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/analysis.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/pipeline/analysis.cmake)
endif()
