#pragma once
/// \file
/// Health check: detects a blow-up (non-finite state, overlaps near pass-through, particles
/// jumping a sizeable part of a diameter per step) and keeps a copy of the last good state.
#include "engine/blow_up.hpp"
#include "engine/schedule.hpp"
#include "engine/world.hpp"

namespace av::sys {

struct HealthParams {
  double max_overlap = 0.4; ///< largest overlap / smaller diameter accepted
  double max_jump = 0.25;   ///< largest |v| dt / smaller diameter accepted
};

/// The state at the last passing check.
struct LastGood {
  ParticleStore particles;
  Box box;
  bool valid = false;
};

/// Throws BlowUp naming the cause; on success copies particles and box into `good`.
/// Reads positions, velocities, spins, geometry, static props, box.
void health_check(const HealthParams& prm, const World& w, LastGood& good);
inline Access health_check_access() {
  using D = Data;
  return {D::positions | D::velocities | D::spins | D::geometry | D::normal_force |
              D::tangential_force | D::static_props | D::box,
          bits(D::last_good)};
}

/// Steps between checks (a blow-up at an unstable dt grows within a few dozen steps; the check
/// costs one pass over particles and contacts and a copy of the particles).
inline constexpr std::int64_t health_every = 500;

} // namespace av::sys
