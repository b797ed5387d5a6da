find_package(doctest REQUIRED)

# One executable per layer; each test file drives one system alone on a tiny scene.
add_executable(test_engine
  main.cpp
  engine/test_h5.cpp
  engine/test_scene.cpp
  engine/test_scene_fuzz.cpp
  engine/test_schedule.cpp
  kernels/test_simd_kernels.cpp
  systems/test_collision.cpp
  systems/test_contact_force.cpp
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
target_link_libraries(test_engine PRIVATE avalanche_app doctest::doctest avalanche_warnings)
target_include_directories(test_engine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_engine PRIVATE AVALANCHE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME engine COMMAND test_engine --test-suite-exclude=fuzz)
# The seeded mutation fuzzer of the scene parser (bounded: a few thousand mutants, seconds).
add_test(NAME scene_fuzz COMMAND test_engine --test-suite=fuzz)

add_subdirectory(analysis)

# Hard cases and bad input (issue 5): whole runs, the CLI included.
add_executable(test_hard main.cpp hard/test_hard_cases.cpp hard/test_bad_input.cpp
                         hard/test_accuracy.cpp)
target_link_libraries(test_hard PRIVATE avalanche_app avalanche_analysis doctest::doctest
                                        avalanche_warnings)
target_include_directories(test_hard PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_hard PRIVATE AVALANCHE_BIN="$<TARGET_FILE:avalanche>")
add_dependencies(test_hard avalanche)
add_test(NAME hard COMMAND test_hard)
set_tests_properties(hard PROPERTIES TIMEOUT 600)

# The run loop through the library and the built CLI (checkpoint, restart, signals; issue 6).
find_package(HDF5 REQUIRED COMPONENTS C)
# Full disks, damaged checkpoints, exit statuses and resource checks (issue 12) too.
add_executable(test_app main.cpp app/test_restart.cpp app/test_io_failure.cpp
                        app/test_exit_codes.cpp app/test_resources.cpp)
target_link_libraries(test_app PRIVATE avalanche_app doctest::doctest avalanche_warnings)
target_include_directories(test_app PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_app PRIVATE AVALANCHE_BIN="$<TARGET_FILE:avalanche>")
add_dependencies(test_app avalanche)
add_test(NAME app COMMAND test_app --test-suite-exclude=tmpfs)
set_tests_properties(app PROPERTIES TIMEOUT 120)
# A real file system that fills: needs the right to mount a tmpfs, and says "Skipped" without it.
add_test(NAME app.full_disk_tmpfs COMMAND test_app --test-suite=tmpfs)
set_tests_properties(app.full_disk_tmpfs PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77)

# The campaign workflow end to end on campaigns/tiny (Snakemake; skipped when it is missing).
add_test(NAME campaign COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/campaign_smoke.sh
                               $<TARGET_FILE:avalanche> ${PROJECT_SOURCE_DIR})
set_tests_properties(campaign PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77)

# The convention study's workflow and report on campaigns/conventions/tiny.yaml.
add_test(NAME conventions COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/conventions_smoke.sh
                                  $<TARGET_FILE:avalanche> ${PROJECT_SOURCE_DIR})
set_tests_properties(conventions PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)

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
  add_test(NAME scene_libfuzzer
           COMMAND fuzz_scene -runs=20000 -seed=1 -dict=${CMAKE_CURRENT_SOURCE_DIR}/fuzz/scene.dict
                   ${PROJECT_SOURCE_DIR}/scenes)
endif()
