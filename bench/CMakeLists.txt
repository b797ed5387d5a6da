add_executable(avalanche-bench avalanche_bench.cpp)
target_link_libraries(avalanche-bench PRIVATE avalanche_systems CLI11::CLI11
                                      nlohmann_json::nlohmann_json avalanche_warnings)
