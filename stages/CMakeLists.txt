add_executable(fragsim_demo demo_main.cpp)
target_link_libraries(fragsim_demo PRIVATE fragsim_engine)

# One executable per stage, fragsim-<stage>, from <stage>_main.cpp; a stage's scene library
# (fragsim_scene_<scene>) is linked when it exists.
if(TARGET fragsim_stagelib)
  foreach(stage pack bond calibrate impact)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}_main.cpp)
      add_executable(fragsim-${stage} ${stage}_main.cpp)
      target_link_libraries(fragsim-${stage} PRIVATE fragsim_stagelib)
    endif()
  endforeach()
  if(TARGET fragsim-calibrate AND TARGET fragsim_scene_tensile)
    target_link_libraries(fragsim-calibrate PRIVATE fragsim_scene_tensile)
  endif()
  if(TARGET fragsim-impact AND TARGET fragsim_scene_impact)
    target_link_libraries(fragsim-impact PRIVATE fragsim_scene_impact)
  endif()
endif()
