add_executable(fragsim_demo demo_main.cpp)
target_link_libraries(fragsim_demo PRIVATE fragsim_engine)

# One executable per stage, fragsim-<stage>, from <stage>_main.cpp; a stage's scene library
# (fragsim_scene_<scene>) is linked when it exists. `verify` is no stage (it writes no artifact):
# it checks the provenance chain before the report is built (docs/report.md); nor is `params`,
# which writes the DAG's parameter stamps (the parameters each stage reads), nor `schema`, which
# prints the artifact schemas (the tables of docs/artifacts.md, the JSON of pipeline/pylib).
if(TARGET fragsim_stagelib)
  foreach(stage pack bond calibrate survey impact label fit tradeoff verify params schema)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}_main.cpp)
      add_executable(fragsim-${stage} ${stage}_main.cpp)
      target_link_libraries(fragsim-${stage} PRIVATE fragsim_stagelib)
    endif()
  endforeach()
  foreach(stage calibrate survey)
    if(TARGET fragsim-${stage} AND TARGET fragsim_scene_tensile)
      target_link_libraries(fragsim-${stage} PRIVATE fragsim_scene_tensile)
    endif()
  endforeach()
  if(TARGET fragsim-impact AND TARGET fragsim_scene_impact)
    target_link_libraries(fragsim-impact PRIVATE fragsim_scene_impact)
  endif()
  foreach(stage label fit tradeoff)
    if(TARGET fragsim-${stage} AND TARGET fragsim_analysis)
      target_link_libraries(fragsim-${stage} PRIVATE fragsim_analysis)
    endif()
  endforeach()
endif()
