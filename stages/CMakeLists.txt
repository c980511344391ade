add_executable(fragsim_demo demo_main.cpp)
target_link_libraries(fragsim_demo PRIVATE fragsim_engine)

if(TARGET fragsim_stagelib)
  foreach(stage pack bond)
    add_executable(fragsim-${stage} ${stage}_main.cpp)
    target_link_libraries(fragsim-${stage} PRIVATE fragsim_stagelib)
  endforeach()
endif()
