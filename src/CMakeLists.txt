add_library(fragsim_engine
  fragsim/engine/particles.cpp
  fragsim/engine/beams.cpp
  fragsim/engine/neighbors.cpp
  fragsim/engine/forces.cpp
  fragsim/engine/integrators.cpp
  fragsim/engine/timestep.cpp
  fragsim/engine/simulation.cpp
  fragsim/engine/weibull.cpp
  fragsim/engine/lattice.cpp
)
target_include_directories(fragsim_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fragsim_engine PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)

# Artifact I/O and parameters; only this layer includes HDF5 and toml++.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fragsim/io/CMakeLists.txt)
  add_subdirectory(fragsim/io)
endif()

# Progress reporting (terminal output only).
add_library(fragsim_util fragsim/util/progress.cpp)
target_include_directories(fragsim_util PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# Specimen construction (SPEC §2): packing, Delaunay bonding (CGAL), carving, figures. No I/O.
find_package(CGAL REQUIRED)
add_library(fragsim_specimen fragsim/specimen/packing.cpp fragsim/specimen/bonding.cpp)
target_link_libraries(fragsim_specimen PUBLIC fragsim_engine CGAL::CGAL)

# Stage library: parameters -> engine laws, artifact schemas, the shared stage main.
if(TARGET fragsim_io)
  find_package(CLI11 REQUIRED)
  add_library(fragsim_stagelib
    fragsim/stagelib/material.cpp
    fragsim/stagelib/specimen_artifacts.cpp
    fragsim/stagelib/calibration_artifact.cpp
    fragsim/stagelib/stage_main.cpp
    fragsim/stagelib/impact_artifacts.cpp
    fragsim/stagelib/bond_config.cpp
    fragsim/stagelib/impact_config.cpp
    fragsim/stagelib/pack_config.cpp
    fragsim/stagelib/fragments_artifact.cpp
    fragsim/stagelib/fit_artifact.cpp
    fragsim/stagelib/schema_tables.cpp
    fragsim/stagelib/survey_artifact.cpp
    fragsim/stagelib/tradeoff_artifact.cpp
    fragsim/stagelib/tensile_settings.cpp
    fragsim/stagelib/analysis_params.cpp)
  target_link_libraries(fragsim_stagelib PUBLIC fragsim_io fragsim_specimen fragsim_util fragsim_scene_impact
                        fragsim_analysis CLI11::CLI11)
endif()

# Scenes (tensile test, impact): engine set-ups and their measurements, no I/O. Each folder owns
# its CMakeLists.txt.
foreach(scene tensile impact)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fragsim/scenes/${scene}/CMakeLists.txt)
    add_subdirectory(fragsim/scenes/${scene})
  endif()
endforeach()

# Analysis (fragments, statistics, fits with GSL): post-processing of impacts, no file I/O.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fragsim/analysis/CMakeLists.txt)
  add_subdirectory(fragsim/analysis)
endif()
