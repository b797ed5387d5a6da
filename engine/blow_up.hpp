#pragma once
/// \file
/// The error a run stops with when its state stops making physical sense.
#include <cstdint>
#include <stdexcept>
#include <string>

namespace av {

/// Thrown by the health check (or any system that meets non-finite data): `cause` says what
/// broke, `step` where it was seen.
class BlowUp : public std::runtime_error {
public:
  BlowUp(const std::string& cause, std::int64_t step)
      : std::runtime_error("numerical blow-up at step " + std::to_string(step) + ": " + cause),
        cause_(cause), step_(step) {}
  const std::string& cause() const { return cause_; }
  std::int64_t step() const { return step_; }

private:
  std::string cause_;
  std::int64_t step_;
};

} // namespace av
