cmake_minimum_required(VERSION 3.22)
# C is enabled because FindHDF5 needs it.
project(avalanche VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AVALANCHE_WERROR "Treat compiler warnings as errors" OFF)
option(AVALANCHE_BUILD_TESTS "Build the doctest suite" ON)
option(AVALANCHE_BUILD_BENCH "Build bench/ (avalanche-bench)" ON)
option(AVALANCHE_FUZZ "Build the libFuzzer harness of the scene parser (clang only; preset fuzz)" OFF)

# ---- dependencies (all from the distribution; nothing is downloaded) ----
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(xtl REQUIRED) # Debian's xsimd 8.1 config needs xtl first
find_package(xsimd 8 REQUIRED)
find_package(TBB 2021 REQUIRED COMPONENTS tbb)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CLI11 REQUIRED)
find_package(Boost 1.74 REQUIRED) # header-only: CRC-32 (checkpoints), Brent minimizer, t quantiles
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_package(Threads REQUIRED)

# Common warning set, applied to every project target through this interface library.
add_library(avalanche_warnings INTERFACE)
target_compile_options(avalanche_warnings INTERFACE -Wall -Wextra -Wpedantic
                                                    $<$<BOOL:${AVALANCHE_WERROR}>:-Werror>)

configure_file(engine/version.hpp.in ${CMAKE_BINARY_DIR}/generated/avalanche/version.hpp @ONLY)

add_subdirectory(kernels)
add_subdirectory(engine)
add_subdirectory(systems)
add_subdirectory(analysis)
add_subdirectory(app)
if(AVALANCHE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(AVALANCHE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
