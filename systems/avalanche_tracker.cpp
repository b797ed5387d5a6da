#include "systems/avalanche_tracker.hpp"

#include <algorithm>
#include <limits>

namespace av::sys {

AvalancheTracker::AvalancheTracker(double area, double strain_step, double dt, double steady_from)
    : area_(area), strain_step_(strain_step), dt_(dt), steady_from_(steady_from) {}

void AvalancheTracker::push(double strain, double value) {
  if (!s_.have_prev) {
    s_.have_prev = true;
    s_.prev_value = value;
    s_.prev_strain = strain;
    s_.load_start = strain;
    return;
  }
  const double change = value - s_.prev_value;
  if (change < 0.0) {
    if (!s_.in_drop) {
      s_.in_drop = true;
      s_.start_strain = s_.prev_strain;
      s_.start_value = s_.prev_value;
      s_.drop_steps = 0;
      s_.max_rate = 0.0;
      s_.interval =
          s_.had_drop ? s_.prev_strain - s_.load_start : std::numeric_limits<double>::quiet_NaN();
    }
    ++s_.drop_steps;
    s_.max_rate = std::max(s_.max_rate, -change / dt_);
  } else if (s_.in_drop) {
    // The drop ended at the previous step; this step is loading.
    if (s_.start_strain > steady_from_)
      done_.push_back({s_.start_strain, area_ * (s_.start_value - s_.prev_value),
                       static_cast<double>(s_.drop_steps) * strain_step_, s_.max_rate,
                       s_.interval});
    s_.in_drop = false;
    s_.had_drop = true;
    s_.load_start = s_.prev_strain;
  }
  s_.prev_value = value;
  s_.prev_strain = strain;
}

std::vector<AvalancheRecord> AvalancheTracker::take() {
  std::vector<AvalancheRecord> out;
  out.swap(done_);
  return out;
}

void track_avalanches(AvalancheTrackers& t, const World& w) {
  t.total.push(w.box.strain, w.obs.sigma);
  t.normal.push(w.box.strain, w.obs.sigma_n);
  t.tangential.push(w.box.strain, w.obs.sigma_t);
}

} // namespace av::sys
