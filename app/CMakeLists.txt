# Top floor: the CLI and the run orchestration it calls.
add_library(avalanche_app STATIC simulation.cpp run_command.cpp accuracy_command.cpp resources.cpp
                              run_failure.cpp
                              verify_command.cpp)
target_link_libraries(avalanche_app PUBLIC avalanche_systems avalanche_analysis PRIVATE avalanche_warnings)

add_executable(avalanche main.cpp)
target_link_libraries(avalanche PRIVATE avalanche_app avalanche_analysis CLI11::CLI11 avalanche_warnings)
