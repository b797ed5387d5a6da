#include "kernels/dispatch.hpp"

#include <atomic>

namespace av::kern {
namespace {

std::atomic<Simd> g_simd{Simd::automatic};

/// Whether the CPU runs the instruction set the `Arch` translation unit was compiled for. The
/// AVX-512 unit is built with F, CD, DQ and BW; the AVX2 unit with FMA.
template <class Arch> bool cpu_runs() {
  const auto a = xsimd::available_architectures();
  if constexpr (std::is_same_v<Arch, isa_avx512>)
    return a.avx512f && a.avx512cd && a.avx512dq && a.avx512bw;
  else if constexpr (std::is_same_v<Arch, isa_avx2>)
    return a.avx2 && a.fma3_avx2;
  else
    return a.sse4_2;
}

struct arch_name {
  template <class Arch> const char* operator()(Arch) const { return Arch::name(); }
};

// xsimd::dispatch walks the list widest first and takes the first one no newer than the CPU's
// best; `any_runnable` guards the case where the CPU has none of them.
bool any_runnable() {
  return cpu_runs<isa_sse4_2>();
}

} // namespace

void set_simd(Simd s) {
  g_simd.store(s);
}
Simd simd() {
  return g_simd.load();
}

std::string simd_name() {
  if (simd() == Simd::scalar || !any_runnable())
    return "scalar";
  return xsimd::dispatch<compiled_isas>(arch_name{})();
}

std::vector<std::string> runnable_isas() {
  std::vector<std::string> out;
  if (cpu_runs<isa_avx512>())
    out.push_back(isa_avx512::name());
  if (cpu_runs<isa_avx2>())
    out.push_back(isa_avx2::name());
  if (cpu_runs<isa_sse4_2>())
    out.push_back(isa_sse4_2::name());
  return out;
}

void run_contact_pass(const ContactColumns& c, const ContactConstants& k, std::size_t begin,
                      std::size_t end) {
  if (simd() == Simd::scalar || !any_runnable())
    return contact_pass_scalar(c, k, begin, end);
  static auto pass = xsimd::dispatch<compiled_isas>(contact_pass{});
  pass(c, k, begin, end);
}

void run_tangential_pass(const ContactColumns& c, const ContactConstants& k, std::size_t begin,
                         std::size_t end) {
  if (simd() == Simd::scalar || !any_runnable())
    return tangential_pass_scalar(c, k, begin, end);
  static auto pass = xsimd::dispatch<compiled_isas>(tangential_pass{});
  pass(c, k, begin, end);
}

void run_kinetic_pass(const KineticColumns& c, std::size_t begin, std::size_t end) {
  if (simd() == Simd::scalar || !any_runnable())
    return kinetic_pass_scalar(c, begin, end);
  static auto pass = xsimd::dispatch<compiled_isas>(kinetic_pass{});
  pass(c, begin, end);
}

double run_drift_pass(const DriftColumns& c, const DriftConstants& k, std::size_t begin,
                      std::size_t end) {
  if (simd() == Simd::scalar || !any_runnable())
    return drift_pass_scalar(c, k, begin, end);
  static auto pass = xsimd::dispatch<compiled_isas>(drift_pass{});
  return pass(c, k, begin, end);
}

void run_stress_pass(const StressColumns& c, std::size_t begin, std::size_t end) {
  if (simd() == Simd::scalar || !any_runnable())
    return stress_pass_scalar(c, begin, end);
  static auto pass = xsimd::dispatch<compiled_isas>(stress_pass{});
  pass(c, begin, end);
}

} // namespace av::kern
