#pragma once
/// \file
/// The world: the stores, the box and the per-step observables, as plain data.
#include <cstdint>

#include "engine/box.hpp"
#include "engine/stores.hpp"

namespace av {

/// Per-step observables written by the stress system (2D stress in m/t0^2).
/// sigma_ab = -(1/L^2) sum_{i<j} f_ij,a r_ij,b (SPEC "Stress"); pressure = -(sxx + syy)/2.
struct Observables {
  double sxx = 0, sxy = 0, syx = 0, syy = 0;
  double sigma = 0, sigma_n = 0, sigma_t = 0, pressure = 0;
  std::int64_t contacts = 0, sliding = 0;
  double kinetic_energy = 0; ///< peculiar translational + rotational (m d0^2/t0^2)
  std::int64_t at_step = -1; ///< step these values belong to
};

/// Neighbor-list bookkeeping: reference state at the last rebuild.
struct NeighborState {
  Column<double> x_ref, y_ref; ///< positions at the last rebuild
  double strain_ref = 0;       ///< box strain at the last rebuild
  double offset_ref = 0;       ///< Lees-Edwards offset right after the last rebuild
  double range = 0;            ///< largest contact distance d_i + d_j over 2 (d0)
  double skin = 0.3;           ///< (d0)
  std::int64_t rebuilds = 0;
  bool valid = false; ///< false forces a rebuild
  /// Re-sort the particles in cell order at every rebuild (memory locality of the pair passes;
  /// `tag` keeps identities). Off by default: callers that index particles across rebuilds
  /// (the packing generator, hand-built test worlds) must not see them move.
  bool reorder = false;
  /// Squared co-moving displacement of the particle at index k (now at x, y) since the last
  /// rebuild, dg the strain since then: the measure neighbor_needs_rebuild bounds.
  double displacement2(double x, double y, std::size_t k, double dg) const {
    const double dx = x - x_ref[k] - dg * y;
    const double dy = y - y_ref[k];
    return dx * dx + dy * dy;
  }
};

struct World {
  ParticleStore particles;
  ContactStore contacts;
  Box box;
  NeighborState neighbor;
  Observables obs;
  double dt = 0.1;          ///< time step (t0)
  double strain_step = 0.0; ///< strain per step
  /// The clock: strain and time are never summed step by step. After `step` steps they are
  /// strain_origin + (step - step_origin) * strain_step and time_origin + (step - step_origin)
  /// * dt (one product, one sum), from the step at which the current rate took effect: 0 or the
  /// end of a fast start on a scene's own clock (sys::set_shear_rate), so a strain target and
  /// shear.strain_end meet the same step and a restart continues the same clock.
  std::int64_t step_origin = 0;
  double strain_origin = 0.0, time_origin = 0.0;
  double strain_at(std::int64_t step) const {
    return strain_origin + static_cast<double>(step - step_origin) * strain_step;
  }
  double time_at(std::int64_t step) const {
    return time_origin + static_cast<double>(step - step_origin) * dt;
  }
};

} // namespace av
