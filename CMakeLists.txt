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

# The Python module (python/), on by default where pybind11 and the headers of Debian's
# interpreter /usr/bin/python3 (which has numpy and pytest) are found. Another interpreter:
# -DPython_EXECUTABLE=/path/to/python3.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the module is built for")
endif()
find_package(Python 3.8 QUIET COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(Python_FOUND AND pybind11_FOUND)
  set(avalanche_python_default ON)
else()
  set(avalanche_python_default OFF)
endif()
option(AVALANCHE_BUILD_PYTHON "Build the Python module (python/, needs pybind11)"
       ${avalanche_python_default})
if(AVALANCHE_BUILD_PYTHON)
  if(NOT (Python_FOUND AND pybind11_FOUND))
    message(FATAL_ERROR "AVALANCHE_BUILD_PYTHON needs pybind11 and the Python headers "
                        "(Debian: pybind11-dev python3-dev)")
  endif()
  # The static libraries are linked into the module, a shared object. Nothing interposes
  # their functions, so PIC need not forbid inlining them (as the executables' PIE does not).
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
elseif(avalanche_python_default STREQUAL "OFF")
  message(STATUS "pybind11 or the Python headers not found: the Python module is not built")
endif()

# Common warning set, applied to every project target through this interface library.
add_library(avalanche_warnings INTERFACE)
target_compile_options(avalanche_warnings INTERFACE -Wall -Wextra -Wpedantic
                                                    $<$<BOOL:${AVALANCHE_WERROR}>:-Werror>)

# An AddressSanitizer build's Python module needs the ASan runtime loaded before the interpreter
# starts, which a Python not built with it does not do: AVALANCHE_ASAN_PRELOAD is the LD_PRELOAD
# value for it (libasan and libstdc++, whose C++ throw ASan intercepts when it starts; the
# interpreter does not link libstdc++), empty in an unsanitized build. Used by the stub generator
# (python/) and the Python tests (tests/).
set(AVALANCHE_ASAN_PRELOAD "")
string(FIND "${CMAKE_CXX_FLAGS}" "-fsanitize=address" avalanche_asan_at)
if(NOT avalanche_asan_at EQUAL -1)
  foreach(lib libasan.so libstdc++.so)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=${lib}
                    OUTPUT_VARIABLE path OUTPUT_STRIP_TRAILING_WHITESPACE)
    get_filename_component(path "${path}" REALPATH)
    list(APPEND AVALANCHE_ASAN_PRELOAD "${path}")
  endforeach()
  list(JOIN AVALANCHE_ASAN_PRELOAD " " AVALANCHE_ASAN_PRELOAD)
endif()

configure_file(engine/version.hpp.in ${CMAKE_BINARY_DIR}/generated/avalanche/version.hpp @ONLY)

add_subdirectory(kernels)
add_subdirectory(engine)
add_subdirectory(systems)
add_subdirectory(analysis)
add_subdirectory(app)
if(AVALANCHE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(AVALANCHE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(AVALANCHE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
