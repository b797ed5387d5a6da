# The Python module `avalanche` (pybind11): the engine, its systems and its run files from
# Python, through the same libraries as the CLI. Built into <build>/python (PYTHONPATH).
pybind11_add_module(avalanche_python NO_EXTRAS module.cpp bind_scene.cpp bind_simulation.cpp
                                               bind_results.cpp)
set_target_properties(avalanche_python PROPERTIES OUTPUT_NAME avalanche
                                                  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(avalanche_python PRIVATE avalanche_app avalanche_analysis avalanche_warnings)
