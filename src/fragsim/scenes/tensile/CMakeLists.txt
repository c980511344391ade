# The tensile test (SPEC §4, §5.1) and the calibration loop of the beam parameters. No file I/O.
add_library(fragsim_scene_tensile tensile_run.cpp tensile_analysis.cpp tensile_calibration.cpp)
target_include_directories(fragsim_scene_tensile PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(fragsim_scene_tensile PUBLIC fragsim_engine)
