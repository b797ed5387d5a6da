#pragma once
/// \file
/// Run-time choice of the instruction set for the contact passes. Systems call these handles
/// and never name an instruction set; the choice is made once per process from the CPU
/// (xsimd::dispatch over the compiled list, widest first) unless `set_simd(Simd::scalar)` asks
/// for the scalar reference.
#include <cstddef>
#include <string>
#include <vector>

#include "kernels/contact_kernels.hpp"

namespace av::kern {

enum class Simd { automatic, scalar };

/// Process-wide kernel choice (avalanche-bench --simd, tests). Default: automatic.
void set_simd(Simd s);
Simd simd();

/// The instruction set the passes use now: "avx512bw", "fma3+avx2", "sse4.2" or "scalar".
std::string simd_name();

/// The compiled instruction sets this CPU can run, widest first (names as in simd_name).
std::vector<std::string> runnable_isas();

/// Dispatched passes over slots [begin, end).
void run_contact_pass(const ContactColumns& c, const ContactConstants& k, std::size_t begin,
                      std::size_t end);
void run_tangential_pass(const ContactColumns& c, const ContactConstants& k, std::size_t begin,
                         std::size_t end);
void run_stress_pass(const StressColumns& c, std::size_t begin, std::size_t end);
void run_kinetic_pass(const KineticColumns& c, std::size_t begin, std::size_t end);
/// Dispatched drift_pass over particles [begin, end); returns its largest squared displacement.
double run_drift_pass(const DriftColumns& c, const DriftConstants& k, std::size_t begin,
                      std::size_t end);

} // namespace av::kern
