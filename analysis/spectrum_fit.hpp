#pragma once
/// \file spectrum_fit.hpp
/// Slope and corner frequency of a Welch power spectrum F(omega).

#include <cstddef>
#include <span>
#include <vector>

namespace av::analysis {

/// The spectrum averaged in logarithmic bins of omega (omega = 0 dropped).
struct BinnedSpectrum {
  std::vector<double> omega; ///< geometric mean of the frequencies in the bin
  std::vector<double> power; ///< mean power in the bin
};

BinnedSpectrum bin_spectrum(std::span<const double> omega, std::span<const double> power,
                            int bins_per_decade = 20);

/// F(omega) ~ omega^-beta in [w_lo, w_hi]; corner frequency omega_c of a Lorentzian fit.
struct SpectrumFit {
  double beta = 0; ///< minus the log-log slope
  double se = 0, ci_lo = 0, ci_hi = 0;
  std::size_t points = 0;
  bool ok = false;
  /// omega_c minimizing sum [log10 F - log10 (A / (1 + (omega/omega_c)^2))]^2 over the binned
  /// spectrum with omega <= w_hi (A profiled out); corner_ok is false if it sits at the edge.
  double corner = 0, plateau = 0;
  bool corner_ok = false;
};

SpectrumFit fit_spectrum(const BinnedSpectrum& s, double w_lo, double w_hi);

} // namespace av::analysis
