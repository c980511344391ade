# The impact scene and its continuum reference (SUNDIALS CVODE). No file I/O.
find_package(SUNDIALS REQUIRED)
add_library(fragsim_scene_impact impact.cpp hertz_reference.cpp)
target_include_directories(fragsim_scene_impact PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(fragsim_scene_impact PUBLIC fragsim_engine
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared)
