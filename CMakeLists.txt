cmake_minimum_required(VERSION 3.25)
project(fragsim VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Portable, reproducible floating point by default: no FMA contraction, no -march=native,
# so artifacts are bit-identical across x86-64 machines. FRAGSIM_NATIVE=ON trades that for speed.
option(FRAGSIM_NATIVE "Compile for the build machine's CPU (-march=native)" OFF)
# -fno-math-errno: sqrt never sets errno, so loops with it vectorise; no value changes.
add_compile_options(-Wall -Wextra -Wpedantic -ffp-contract=off -fno-math-errno)
if(FRAGSIM_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)

# Before the subdirectories: some packages' CMake configs (found there) set BUILD_TESTING OFF in
# the cache when it does not exist yet; CTest's option must come first.
include(CTest)

add_subdirectory(src)
add_subdirectory(stages)

if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_subdirectory(bench)
endif()
