find_package(doctest REQUIRED)

# doctest's main, compiled once for every doctest executable of tests/ (it is a heavy unit: about
# 13 s of CPU at each compile under the asan preset).
add_library(avalanche_test_main OBJECT main.cpp)
target_link_libraries(avalanche_test_main PUBLIC doctest::doctest PRIVATE avalanche_warnings)

# One executable per layer; each test file drives one system alone on a tiny scene.
add_executable(test_engine
  engine/test_h5.cpp
  engine/test_parallel.cpp
  engine/test_scene.cpp
  engine/test_scene_fuzz.cpp
  engine/test_schedule.cpp
  systems/test_collision.cpp
  systems/test_contact_force.cpp
  systems/test_contact_laws.cpp
  systems/test_friction.cpp
  systems/test_friction_variants.cpp
  systems/test_lees_edwards.cpp
  systems/test_momentum.cpp
  systems/test_neighbor.cpp
  systems/test_packing.cpp
  systems/test_plan.cpp
  systems/test_stress.cpp
  systems/test_threads.cpp
  systems/test_tracker.cpp)
target_link_libraries(test_engine PRIVATE avalanche_app avalanche_test_main avalanche_warnings)
target_include_directories(test_engine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_engine PRIVATE AVALANCHE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME engine COMMAND test_engine --test-suite-exclude=fuzz)
# engine/parallel.cpp's BlockTeam (the one unit with hand-written synchronization) and its tests
# again under ThreadSanitizer: an executable of their own, since TSan cannot share a build with
# the asan preset's AddressSanitizer (so it runs in the release suite).
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  add_executable(test_parallel_tsan engine/test_parallel.cpp ${PROJECT_SOURCE_DIR}/engine/parallel.cpp)
  target_compile_options(test_parallel_tsan PRIVATE -fsanitize=thread -O1 -g)
  target_link_options(test_parallel_tsan PRIVATE -fsanitize=thread)
  target_link_libraries(test_parallel_tsan PRIVATE avalanche_test_main TBB::tbb Threads::Threads
                                                   avalanche_warnings)
  target_include_directories(test_parallel_tsan PRIVATE ${PROJECT_SOURCE_DIR})
  add_test(NAME parallel_tsan COMMAND test_parallel_tsan)
  set_tests_properties(parallel_tsan PROPERTIES ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1")
endif()
# The seeded mutation fuzzer of the scene parser (bounded: a few thousand mutants, seconds).
add_test(NAME scene_fuzz COMMAND test_engine --test-suite=fuzz)

# The vector contact passes against the scalar reference, one ctest entry per instruction set:
# an ISA this CPU cannot run is reported as skipped (exit 77), not passed.
add_executable(test_simd kernels/simd_main.cpp kernels/test_simd_kernels.cpp)
target_link_libraries(test_simd PRIVATE avalanche_kernels doctest::doctest avalanche_warnings)
foreach(isa avx512bw fma3+avx2 sse4.2)
  string(REGEX REPLACE "[^a-z0-9]+" "_" entry "${isa}")
  add_test(NAME kernels.simd.${entry}
           COMMAND test_simd --isa=${isa} "--test-case=*scalar reference: ${isa}")
  # A filter that matched no test case would pass with nothing checked: that fails too.
  set_tests_properties(kernels.simd.${entry} PROPERTIES SKIP_RETURN_CODE 77
                       FAIL_REGULAR_EXPRESSION "test cases: *0 \\|")
endforeach()
add_test(NAME kernels.dispatch COMMAND test_simd "--test-case=dispatch*")

add_subdirectory(analysis)

# Hard cases and bad input (issue 5): whole runs, the CLI included.
add_executable(test_hard hard/test_hard_cases.cpp hard/test_bad_input.cpp hard/test_accuracy.cpp)
target_link_libraries(test_hard PRIVATE avalanche_app avalanche_analysis avalanche_test_main
                                        avalanche_warnings)
target_include_directories(test_hard PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_hard PRIVATE AVALANCHE_BIN="$<TARGET_FILE:avalanche>")
add_dependencies(test_hard avalanche)
add_test(NAME hard COMMAND test_hard)
set_tests_properties(hard PROPERTIES TIMEOUT 600)

# The run loop through the library and the built CLI (checkpoint, restart, signals; issue 6).
find_package(HDF5 REQUIRED COMPONENTS C)
# Full disks, damaged checkpoints, exit statuses and resource checks (issue 12) too.
# Checksums, `avalanche verify` and old files (issue 21) too.
add_executable(test_app app/test_restart.cpp app/test_io_failure.cpp app/test_exit_codes.cpp
                        app/test_resources.cpp app/test_integrity.cpp app/test_events.cpp)
target_link_libraries(test_app PRIVATE avalanche_app avalanche_test_main avalanche_warnings)
target_include_directories(test_app PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_app PRIVATE AVALANCHE_BIN="$<TARGET_FILE:avalanche>"
                                            AVALANCHE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_app avalanche)
add_test(NAME app COMMAND test_app --test-suite-exclude=tmpfs)
# Under the sanitizers on a loaded two-core machine it ran 120 s and timed out: the timeout
# guards against a hang, not the speed.
set_tests_properties(app PROPERTIES TIMEOUT 300)
# A real file system that fills: needs the right to mount a tmpfs, and says "Skipped" without it.
add_test(NAME app.full_disk_tmpfs COMMAND test_app --test-suite=tmpfs)
set_tests_properties(app.full_disk_tmpfs PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77)

# avalanche-bench's JSON lines, --profile and --isolate on a tiny scene, 1 and 2 threads; and
# avalanche-machine-bench's on a small working set. Only where bench/ is built (not the asan
# preset).
if(AVALANCHE_BUILD_BENCH)
  add_test(NAME bench COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_smoke.sh
                              $<TARGET_FILE:avalanche-bench> $<TARGET_FILE:avalanche-machine-bench>)
  set_tests_properties(bench PROPERTIES TIMEOUT 120)
endif()

# The campaign workflow end to end on campaigns/tiny (Snakemake; skipped when it is missing).
add_test(NAME campaign COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/campaign_smoke.sh
                               $<TARGET_FILE:avalanche> ${PROJECT_SOURCE_DIR})
# It takes ~50 s on a busy 2-core machine (and timed out at 60 s there): the timeout guards
# against a hang, not the speed.
set_tests_properties(campaign PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77)
# The paper-full campaign's collection and page, rehearsed on campaigns/tiny-full.
add_test(NAME full_protocol_rehearsal
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/full_protocol_rehearsal.sh
                 $<TARGET_FILE:avalanche> ${PROJECT_SOURCE_DIR})
set_tests_properties(full_protocol_rehearsal PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)

# The convention study's workflow and report on campaigns/conventions/tiny.yaml.
add_test(NAME conventions COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/conventions_smoke.sh
                                  $<TARGET_FILE:avalanche> ${PROJECT_SOURCE_DIR})
set_tests_properties(conventions PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)

# docs/REPRODUCTION.md is what campaigns/report.py makes of campaigns/paper-8192/results.
add_test(NAME reproduction_page COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/reproduction_page.sh
                                       ${PROJECT_SOURCE_DIR})
set_tests_properties(reproduction_page PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77)

# docs/EVENTS.md is what campaigns/events/report.py makes of campaigns/events/results.
add_test(NAME events_page COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/events_page.sh
                                  ${PROJECT_SOURCE_DIR})
set_tests_properties(events_page PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77)

# docs/FIDELITY.md is what campaigns/conventions/report.py makes of campaigns/conventions/results.
add_test(NAME fidelity_page COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/fidelity_page.sh
                                    ${PROJECT_SOURCE_DIR})
set_tests_properties(fidelity_page PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)

# The Python tests (pytest, numpy, h5py): the module's suite (tests/python) and the numpy
# references (tests/reference). A missing test dependency fails the configure instead of
# leaving the tests unregistered; -DAVALANCHE_PYTHON_TESTS=OFF leaves them out on purpose.
option(AVALANCHE_PYTHON_TESTS "Register the Python tests (needs pytest, numpy and h5py)" ON)
if(AVALANCHE_PYTHON_TESTS)
  if(NOT Python_Interpreter_FOUND)
    find_package(Python 3.8 COMPONENTS Interpreter)
  endif()
  if(NOT Python_Interpreter_FOUND)
    message(FATAL_ERROR "AVALANCHE_PYTHON_TESTS needs a Python 3 interpreter "
                        "(-DPython_EXECUTABLE=...), or -DAVALANCHE_PYTHON_TESTS=OFF")
  endif()
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest, numpy, h5py"
                  RESULT_VARIABLE python_test_modules OUTPUT_QUIET ERROR_VARIABLE python_test_error)
  if(NOT python_test_modules EQUAL 0)
    string(STRIP "${python_test_error}" python_test_error)
    string(REGEX MATCH "[^\n]*$" python_test_error "${python_test_error}") # the exception
    message(FATAL_ERROR "the Python tests need pytest, numpy and h5py for ${Python_EXECUTABLE} "
                        "(Debian: python3-pytest python3-numpy python3-h5py): ${python_test_error}. "
                        "Configure with -DAVALANCHE_PYTHON_TESTS=OFF to build without them.")
  endif()
  set(python_test_env "AVALANCHE_BIN=$<TARGET_FILE:avalanche>"
                      "AVALANCHE_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "PYTHONDONTWRITEBYTECODE=1")
  # A sanitized build (AVALANCHE_ASAN_PRELOAD set) tells the Python tests so: a few long cases run
  # a shorter variant there (each says how and which case covers the rest).
  if(AVALANCHE_ASAN_PRELOAD)
    list(APPEND python_test_env "AVALANCHE_SANITIZED=1")
  endif()
  set(reference_tests ${CMAKE_CURRENT_SOURCE_DIR}/reference/test_run_recompute.py)
  set(reference_env ${python_test_env})
  if(TARGET avalanche_python)
    # The tests that import the module (python/, issue 14) run with the interpreter it was
    # built for; a sanitized module with the ASan runtime preloaded (AVALANCHE_ASAN_PRELOAD, the
    # top-level CMakeLists.txt). The interpreter's own allocations live until exit, so leak
    # detection is off for these tests (the C++ suites check leaks); every other ASan and UBSan
    # check stays on.
    list(APPEND python_test_env "PYTHONPATH=$<TARGET_FILE_DIR:avalanche_python>")
    if(AVALANCHE_ASAN_PRELOAD)
      list(APPEND python_test_env "LD_PRELOAD=${AVALANCHE_ASAN_PRELOAD}"
           "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
    endif()
    add_test(NAME python COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                                 ${CMAKE_CURRENT_SOURCE_DIR}/python)
    # Under the sanitizers on a loaded two-core machine it ran past 300 s: the timeout guards
    # against a hang, not the speed.
    set_tests_properties(python PROPERTIES ENVIRONMENT "${python_test_env}" TIMEOUT 900)
    # The independent integrator drives the engine through the module.
    list(APPEND reference_tests ${CMAKE_CURRENT_SOURCE_DIR}/reference/test_trajectory.py)
    set(reference_env ${python_test_env})
  else()
    message(STATUS "AVALANCHE_BUILD_PYTHON is off: tests/python and "
                   "tests/reference/test_trajectory.py are not run")
  endif()
  # The engine checked against references it did not write (issue 23): numpy recomputations of
  # what a CLI run wrote, and an independent integrator of a few disks.
  add_test(NAME reference COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                                  ${reference_tests})
  set_tests_properties(reference PROPERTIES ENVIRONMENT "${reference_env}" TIMEOUT 300)
  # Every contact-law option's run file on the quick scene, bit for bit (tests/data/law-pins.json).
  add_test(NAME law_pins COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                                 ${CMAKE_CURRENT_SOURCE_DIR}/reference/test_law_pins.py)
  set_tests_properties(law_pins PROPERTIES ENVIRONMENT "${python_test_env}" TIMEOUT 600)
endif()

# libFuzzer harness of the scene parser (clang only: `cmake --preset fuzz`); ctest runs it on the
# shipped scenes for a bounded number of inputs. The seeded mutation test above (scene_fuzz)
# checks the same property with any compiler.
if(AVALANCHE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "AVALANCHE_FUZZ needs clang (libFuzzer)")
  endif()
  add_executable(fuzz_scene fuzz/fuzz_scene.cpp ${PROJECT_SOURCE_DIR}/engine/scene.cpp)
  target_include_directories(fuzz_scene PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fuzz_scene PRIVATE tomlplusplus::tomlplusplus avalanche_warnings)
  target_compile_options(fuzz_scene PRIVATE -fsanitize=fuzzer,address,undefined -g)
  target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer,address,undefined)
  # libFuzzer adds the inputs it finds to its first corpus directory: a scratch one in the
  # build tree, so that the shipped scenes (the second, read-only here) stay as they are.
  set(fuzz_corpus ${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus)
  file(MAKE_DIRECTORY ${fuzz_corpus})
  add_test(NAME scene_libfuzzer
           COMMAND fuzz_scene -runs=20000 -seed=1 -dict=${CMAKE_CURRENT_SOURCE_DIR}/fuzz/scene.dict
                   ${fuzz_corpus} ${PROJECT_SOURCE_DIR}/scenes)
endif()

# Resident memory stays flat over a run once its first checkpoints are written (issue 21): N =
# 256, 2e5 steps, a series row every 10 steps and a checkpoint every 2e4 (ten of them). The
# allowance: after the baseline this case grew by 0.2 MiB (HDF5's metadata cache taking the
# B-tree nodes of the growing datasets); 1 MiB is five times that, and a tenth of what one
# dataset's default chunk cache alone would keep.
if(AVALANCHE_BUILD_BENCH)
  add_test(NAME memory_flat COMMAND avalanche-memory-bench --n 256 --steps 200000 --every 10000
                                    --set output.series_every=10 --set output.checkpoint_every=20000
                                    --settle 0.25 --check --max-growth 1048576)
  set_tests_properties(memory_flat PROPERTIES TIMEOUT 60)
endif()

# ctest runs the costliest tests first (COST; a build directory's own Testing/Temporary/
# CTestCostData.txt overrides it once there is one). A clean clone has none, and in declaration
# order the long Python tests started last and ran alone at the end of the asan suite. The costs
# are the seconds each took in an asan run of the whole suite on a loaded two-core machine
# (python and app hit their timeouts there: 300 and 120); only their order matters.
foreach(entry python:300 engine:173 app:120 hard:119 law_pins:109 campaign:34 reference:26
              app.full_disk_tmpfs:25 conventions:23)
  string(REPLACE ":" ";" entry "${entry}")
  list(GET entry 0 name)
  list(GET entry 1 cost)
  if(TEST ${name})
    set_tests_properties(${name} PROPERTIES COST ${cost})
  endif()
endforeach()
