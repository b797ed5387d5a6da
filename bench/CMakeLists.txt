add_executable(avalanche-bench avalanche_bench.cpp)
target_link_libraries(avalanche-bench PRIVATE avalanche_systems CLI11::CLI11
                                      nlohmann_json::nlohmann_json avalanche_warnings)

# Bytes and write cost of the run file's storage filters, dataset by dataset (issue 21).
add_executable(avalanche-storage-bench storage_bench.cpp)
target_link_libraries(avalanche-storage-bench PRIVATE avalanche_engine CLI11::CLI11
                                              nlohmann_json::nlohmann_json avalanche_warnings)

# Resident memory and disk of a long run (issue 21); ctest runs a short case with --check.
add_executable(avalanche-memory-bench memory_bench.cpp)
target_link_libraries(avalanche-memory-bench PRIVATE avalanche_app CLI11::CLI11
                                             nlohmann_json::nlohmann_json avalanche_warnings)

# The arithmetic and cache/DRAM bandwidth one and two threads get: the ceiling for the step's
# 2-thread scaling (issue 22).
add_executable(avalanche-machine-bench machine_bench.cpp)
target_link_libraries(avalanche-machine-bench PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json
                                              Threads::Threads avalanche_warnings)
target_include_directories(avalanche-machine-bench PRIVATE ${PROJECT_SOURCE_DIR})
