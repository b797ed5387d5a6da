# Analysis test suite (issue 3). Registered as analysis.<name>.
find_package(doctest REQUIRED)

add_library(avalanche_analysis_testsupport STATIC synthetic_run.cpp)
target_include_directories(avalanche_analysis_testsupport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(avalanche_analysis_testsupport
  PUBLIC avalanche_analysis avalanche_spectrum PRIVATE avalanche_warnings)

foreach(name power_law spectrum scaling block_average end_to_end fss events result_fields)
  add_executable(test_analysis_${name} test_${name}.cpp)
  target_link_libraries(test_analysis_${name}
    PRIVATE avalanche_analysis_testsupport avalanche_test_main avalanche_warnings)
  add_test(NAME analysis.${name} COMMAND test_analysis_${name})
endforeach()
# COST: its seconds in an asan run (tests/CMakeLists.txt, the end, says why ctest needs it).
set_tests_properties(analysis.end_to_end PROPERTIES TIMEOUT 120 COST 34)
