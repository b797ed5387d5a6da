# The Python module `avalanche` (pybind11): the engine, its systems and its run files from
# Python, through the same libraries as the CLI. Built into <build>/python (PYTHONPATH).
pybind11_add_module(avalanche_python NO_EXTRAS module.cpp bind_scene.cpp bind_simulation.cpp
                                               bind_results.cpp signatures.cpp)
set_target_properties(avalanche_python PROPERTIES OUTPUT_NAME avalanche
                                                  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(avalanche_python PRIVATE avalanche_app avalanche_analysis avalanche_warnings)

# The type stubs next to the module (avalanche.pyi, what IDEs and type checkers read), written
# from the built module by make_stubs.py; tests/python/test_api.py checks them against it. A
# sanitized module needs the ASan runtime preloaded into the interpreter (AVALANCHE_ASAN_PRELOAD,
# the top-level CMakeLists.txt).
set(stub_env "PYTHONPATH=$<TARGET_FILE_DIR:avalanche_python>")
if(AVALANCHE_ASAN_PRELOAD)
  list(APPEND stub_env "LD_PRELOAD=${AVALANCHE_ASAN_PRELOAD}" "ASAN_OPTIONS=detect_leaks=0")
endif()
add_custom_command(
  TARGET avalanche_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E env ${stub_env} ${Python_EXECUTABLE}
          ${CMAKE_CURRENT_SOURCE_DIR}/make_stubs.py $<TARGET_FILE_DIR:avalanche_python>/avalanche.pyi
  COMMENT "Writing the stubs avalanche.pyi"
  VERBATIM)
