#pragma once
/// \file
/// The periodic L x L box with Lees-Edwards images and the shear clock.
#include <cmath>
#include <cstdint>

namespace av {

/// Box geometry and the shear state. The image of a particle one box up is displaced by
/// +offset in x; offset grows by strain_step * L per step and is reduced modulo L at neighbor
/// rebuilds (pair image shifts are recomputed then), so it never grows with total strain.
struct Box {
  double length = 0; ///< L (d0)
  double offset = 0; ///< Lees-Edwards offset of the upper image (d0)
  double strain = 0; ///< accumulated shear strain gamma
  double time = 0;   ///< time since the start of shear (t0)
  std::int64_t step = 0;
  double shear_rate = 0; ///< gamma_dot = strain_step / dt (1/t0), used by streaming velocities

  /// Minimum-image separation r_i - r_j under Lees-Edwards images, for any positions.
  void minimum_image(double& dx, double& dy) const {
    const double ky = std::round(dy / length);
    dy -= ky * length;
    dx -= ky * offset;
    dx -= std::round(dx / length) * length;
  }
  /// Wraps a position into [-L/2, L/2)^2; crossing in y shifts x by the offset.
  void wrap(double& x, double& y) const {
    const double ky = std::floor(y / length + 0.5);
    y -= ky * length;
    x -= ky * offset;
    x -= std::floor(x / length + 0.5) * length;
  }
};

} // namespace av
