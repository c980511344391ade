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

# Artifact I/O and parameters (pipeline issue); only this layer includes HDF5 and toml++.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fragsim/io/CMakeLists.txt)
  add_subdirectory(fragsim/io)
endif()
