#pragma once
/// \file
/// Stress accumulation: the contact stress tensor and its normal/tangential split, contact and
/// sliding counts, kinetic energy (SPEC "Stress").
#include "engine/world.hpp"

namespace av::sys {

struct StressParams {
  bool frictional = true; ///< include tangential forces and rotational kinetic energy
};

/// sigma_ab = -(1/L^2) sum f_ij,a r_ij,b with f_ij the force on i and r_ij = r_i - r_j (the
/// paper's sign: positive shear stress in steady shear at positive strain rate, positive
/// pressure P = -(sxx + syy)/2 under compression). sigma = (sxy + syx)/2 = sigma_n + sigma_t.
/// Block-ordered reduction: bitwise identical for any thread count.
/// Reads geometry, normal_force, tangential_force, velocities, spins, static props, box.
/// Writes observables.
void stress(const StressParams& prm, World& w);

} // namespace av::sys
