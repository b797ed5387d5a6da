#include "systems/spectrum_accumulator.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <mutex>
#include <numbers>
#include <numeric>
#include <stdexcept>

namespace av {

namespace {
// FFTW's planner is not thread-safe; plans are made and destroyed under this lock.
std::mutex& planner_mutex() {
  static std::mutex m;
  return m;
}
} // namespace

struct SpectrumAccumulator::Fft {
  double* in = nullptr;
  fftw_complex* out = nullptr;
  fftw_plan plan = nullptr;
  explicit Fft(std::size_t n) {
    std::lock_guard lock(planner_mutex());
    in = fftw_alloc_real(n);
    out = fftw_alloc_complex(n / 2 + 1);
    // FFTW_ESTIMATE: deterministic plan, no timing runs, input not overwritten by planning.
    plan = fftw_plan_dft_r2c_1d(static_cast<int>(n), in, out, FFTW_ESTIMATE);
  }
  ~Fft() {
    std::lock_guard lock(planner_mutex());
    fftw_destroy_plan(plan);
    fftw_free(in);
    fftw_free(out);
  }
  Fft(const Fft&) = delete;
  Fft& operator=(const Fft&) = delete;
};

SpectrumAccumulator::SpectrumAccumulator(std::size_t segment_length, double sample_dt)
    : segment_length_(segment_length), sample_dt_(sample_dt) {
  if (segment_length < 4 || segment_length % 2 != 0)
    throw std::invalid_argument("SpectrumAccumulator: segment_length must be even and >= 4");
  if (!(sample_dt > 0))
    throw std::invalid_argument("SpectrumAccumulator: sample_dt must be positive");
  buffer_.assign(segment_length_, 0.0);
  power_sum_.assign(segment_length_ / 2 + 1, 0.0);
  window_.resize(segment_length_);
  // Periodic Hann (the Welch convention), rescaled to unit mean square.
  const double n = static_cast<double>(segment_length_);
  for (std::size_t j = 0; j < segment_length_; ++j)
    window_[j] = 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * static_cast<double>(j) / n));
  const double ms = std::inner_product(window_.begin(), window_.end(), window_.begin(), 0.0) / n;
  for (double& w : window_)
    w /= std::sqrt(ms);
  fft_ = std::make_unique<Fft>(segment_length_);
}

SpectrumAccumulator::~SpectrumAccumulator() = default;
SpectrumAccumulator::SpectrumAccumulator(SpectrumAccumulator&&) noexcept = default;
SpectrumAccumulator& SpectrumAccumulator::operator=(SpectrumAccumulator&&) noexcept = default;

void SpectrumAccumulator::process_segment() {
  const std::size_t n = segment_length_;
  const double mean = std::accumulate(buffer_.begin(), buffer_.end(), 0.0) / static_cast<double>(n);
  for (std::size_t j = 0; j < n; ++j)
    fft_->in[j] = window_[j] * (buffer_[j] - mean);
  fftw_execute(fft_->plan);
  const double scale = sample_dt_ * sample_dt_;
  for (std::size_t k = 0; k <= n / 2; ++k) {
    const double re = fft_->out[k][0];
    const double im = fft_->out[k][1];
    power_sum_[k] += scale * (re * re + im * im);
  }
  ++segments_;
  // 50% overlap: the second half becomes the first half of the next segment.
  std::copy(buffer_.begin() + static_cast<std::ptrdiff_t>(n / 2), buffer_.end(), buffer_.begin());
  fill_ = n / 2;
}

std::vector<double> SpectrumAccumulator::omega() const {
  std::vector<double> w(segment_length_ / 2 + 1);
  const double d = 2.0 * std::numbers::pi / (static_cast<double>(segment_length_) * sample_dt_);
  for (std::size_t k = 0; k < w.size(); ++k)
    w[k] = d * static_cast<double>(k);
  return w;
}

std::vector<double> SpectrumAccumulator::power() const {
  std::vector<double> p(power_sum_.size(), 0.0);
  if (segments_ == 0)
    return p;
  for (std::size_t k = 0; k < p.size(); ++k)
    p[k] = power_sum_[k] / static_cast<double>(segments_);
  return p;
}

std::vector<double> SpectrumAccumulator::partial_buffer() const {
  return {buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(fill_)};
}

void SpectrumAccumulator::restore(const std::vector<double>& partial,
                                  const std::vector<double>& power_sum, std::size_t segments,
                                  std::uint64_t pushed) {
  if (partial.size() >= segment_length_ || power_sum.size() != power_sum_.size())
    throw std::invalid_argument("SpectrumAccumulator::restore: state does not match the size");
  std::copy(partial.begin(), partial.end(), buffer_.begin());
  std::fill(buffer_.begin() + static_cast<std::ptrdiff_t>(partial.size()), buffer_.end(), 0.0);
  fill_ = partial.size();
  power_sum_ = power_sum;
  segments_ = segments;
  pushed_ = pushed;
}

} // namespace av
