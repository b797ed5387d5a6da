# Pure arithmetic: contact formulas over double or xsimd batches. Includes nothing of the project.
add_library(avalanche_kernels INTERFACE)
target_include_directories(avalanche_kernels INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(avalanche_kernels INTERFACE xsimd)
