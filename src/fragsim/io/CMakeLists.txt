# Artifact I/O and parameters: the only layer that includes HDF5, toml++ and OpenSSL.
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus 3.3 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)

# Code version for provenance: recomputed from git on every build (see code_version.cmake).
set(fragsim_io_generated_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(fragsim_io_version_header ${fragsim_io_generated_dir}/fragsim_io_code_version_generated.hpp)
add_custom_target(fragsim_io_code_version
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DTEMPLATE=${CMAKE_CURRENT_SOURCE_DIR}/code_version.hpp.in
    -DOUTPUT=${fragsim_io_version_header}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/code_version.cmake
  BYPRODUCTS ${fragsim_io_version_header}
  COMMENT "Recording git describe for artifact provenance"
  VERBATIM)

add_library(fragsim_io STATIC
  params_canonical.cpp
  params_set.cpp
  params_reader.cpp
  artifact_provenance.cpp
  artifact_content_hash.cpp
  artifact_writer.cpp
  artifact_reader.cpp
  xdmf.cpp
  text_escape.cpp
  hash.cpp
  hdf5_handles.cpp
  code_version.cpp
)
add_dependencies(fragsim_io fragsim_io_code_version)
target_include_directories(fragsim_io
  PUBLIC ${PROJECT_SOURCE_DIR}/src
  PRIVATE ${fragsim_io_generated_dir})
target_link_libraries(fragsim_io
  PUBLIC fragsim_engine
  PRIVATE hdf5::hdf5 tomlplusplus::tomlplusplus OpenSSL::Crypto)
