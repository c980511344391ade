# Tests of the artifact and parameter layer. They use the HDF5 C API directly to make foreign,
# damaged and tampered files, so they link HDF5 themselves.
find_package(HDF5 REQUIRED COMPONENTS C)

add_executable(test_io
  test_params.cpp
  test_artifact.cpp
  test_xdmf.cpp
  test_text_escape.cpp
)
target_link_libraries(test_io PRIVATE fragsim_io hdf5::hdf5 GTest::gtest_main)
gtest_discover_tests(test_io DISCOVERY_TIMEOUT 60)
