# The impact stage: determinism, resume after SIGKILL, SIGTERM, refusals.
if(TARGET fragsim-impact AND TARGET fragsim-calibrate)
  add_test(NAME pipeline_impact
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/test_impact.sh $<TARGET_FILE_DIR:fragsim-impact> ${PROJECT_SOURCE_DIR})
  set_tests_properties(pipeline_impact PROPERTIES TIMEOUT 900)
endif()
