#pragma once
/// \file spectrum_accumulator.hpp
/// Online Welch estimate of the power spectrum of the stress-drop rate f(t) = -d sigma/dt.
///
/// Normalization (documented in docs/ANALYSIS.md): a segment of n samples spaced dt apart gives
///   f_hat(omega_k) = dt * sum_j w_j (f_j - fbar) exp(-i omega_k t_j),  omega_k = 2 pi k / (n dt),
/// the Riemann sum of the paper's continuous transform over the segment, with the Hann window w_j
/// rescaled to unit mean square (so that the window does not change the power). power()[k] is
/// |f_hat(omega_k)|^2 averaged over the segments, in (units of f)^2 t0^2. White noise of variance
/// s^2 therefore gives the flat level s^2 n dt^2 (= s^2 dt T_seg, T_seg = n dt). fbar is the mean
/// of the segment (constant detrend), which removes the DC leakage of a non-zero mean drift.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace av {

/// Welch accumulator: Hann window, 50% overlap, FFTW r2c; one FFT per segment_length/2 pushes.
class SpectrumAccumulator {
public:
  /// `segment_length` must be even and >= 4; `sample_dt` > 0 (t0 between pushes).
  SpectrumAccumulator(std::size_t segment_length, double sample_dt);
  ~SpectrumAccumulator();
  SpectrumAccumulator(SpectrumAccumulator&&) noexcept;
  SpectrumAccumulator& operator=(SpectrumAccumulator&&) noexcept;
  SpectrumAccumulator(const SpectrumAccumulator&) = delete;
  SpectrumAccumulator& operator=(const SpectrumAccumulator&) = delete;

  /// Appends one sample; O(1) amortized, never allocates.
  void push(double drop_rate) {
    buffer_[fill_++] = drop_rate;
    ++pushed_;
    if (fill_ == segment_length_)
      process_segment();
  }

  std::size_t segment_length() const { return segment_length_; }
  double sample_dt() const { return sample_dt_; }
  /// Number of segments averaged so far.
  std::size_t segments() const { return segments_; }
  /// Angular frequencies omega_k = 2 pi k / (n dt), k = 0..n/2 (1/t0).
  std::vector<double> omega() const;
  /// Segment-averaged |f_hat|^2 at omega(); all zeros before the first segment.
  std::vector<double> power() const;

  // ---- raw state, for bitwise checkpoint/restore ----
  /// Samples of the current partial segment (the first `fill` entries of the buffer).
  std::vector<double> partial_buffer() const;
  /// Sum over segments of |f_hat|^2 (not yet divided by segments()).
  const std::vector<double>& power_sum() const { return power_sum_; }
  /// Total number of pushes since construction.
  std::uint64_t pushed() const { return pushed_; }
  /// Restores a state saved with partial_buffer(), power_sum(), segments(), pushed().
  /// Throws std::invalid_argument if the sizes do not match this accumulator.
  void restore(const std::vector<double>& partial, const std::vector<double>& power_sum,
               std::size_t segments, std::uint64_t pushed);

private:
  void process_segment();

  struct Fft; // FFTW plan and aligned buffers
  std::size_t segment_length_;
  double sample_dt_;
  std::vector<double> buffer_;    // the last samples, length n
  std::size_t fill_ = 0;          // valid entries of buffer_
  std::vector<double> window_;    // Hann, unit mean square
  std::vector<double> power_sum_; // n/2+1 bins
  std::size_t segments_ = 0;
  std::uint64_t pushed_ = 0;
  std::unique_ptr<Fft> fft_;
};

} // namespace av
