# The artifact schemas declared once (src/fragsim/io/schema.hpp): the visitors' round trip and
# checks, the fit artifact written, read and written again from its table; the tables of
# docs/artifacts.md and pipeline/pylib/artifact_schema.json against fragsim-schema (a drift fails);
# the Python readers through the JSON (pipeline/pylib). Included from tests/CMakeLists.txt.
include(GoogleTest)
if(TARGET fragsim_stagelib)
  add_executable(test_schema test_schema.cpp)
  target_link_libraries(test_schema PRIVATE fragsim_stagelib GTest::gtest_main)
  gtest_discover_tests(test_schema TEST_PREFIX "schema." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
endif()
if(TARGET fragsim-schema)
  add_test(NAME schema_doc_drift
           COMMAND fragsim-schema --check-doc ${PROJECT_SOURCE_DIR}/docs/artifacts.md
                   --check-json ${PROJECT_SOURCE_DIR}/pipeline/pylib/artifact_schema.json)
  set_tests_properties(schema_doc_drift PROPERTIES TIMEOUT 30)
endif()
add_test(NAME schema_python COMMAND /usr/bin/python3 -B ${CMAKE_CURRENT_SOURCE_DIR}/test_pylib.py ${PROJECT_SOURCE_DIR})
set_tests_properties(schema_python PROPERTIES TIMEOUT 60)
