# Pure arithmetic: contact formulas over double or xsimd batches, the contact passes and their
# run-time dispatch. Includes nothing of the project.
# Only the files in isa/ get instruction-set flags, each its own; the rest of the project is
# built for the baseline target (no -march=native), and dispatch.cpp picks the widest
# instruction set the CPU has at run time. -ffp-contract=off keeps the vector passes
# bit-identical to the scalar reference (no fused multiply-adds the scalar build lacks).
add_library(avalanche_kernels STATIC contact_kernels.cpp dispatch.cpp
  isa/kernels_avx512.cpp isa/kernels_avx2.cpp isa/kernels_sse4_2.cpp)
target_include_directories(avalanche_kernels PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(avalanche_kernels PUBLIC xsimd PRIVATE avalanche_warnings)
# GCC 12's avx512fintrin.h initialises _mm512_undefined_pd() from itself, which -Wall reports
# as -Wuninitialized at every inlined use (GCC bug 105593); silenced for this unit only.
set_source_files_properties(isa/kernels_avx512.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx512f;-mavx512cd;-mavx512dq;-mavx512bw;-ffp-contract=off;-Wno-uninitialized")
set_source_files_properties(isa/kernels_avx2.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=off")
set_source_files_properties(isa/kernels_sse4_2.cpp PROPERTIES
  COMPILE_OPTIONS "-msse4.2;-ffp-contract=off")
set_source_files_properties(contact_kernels.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
