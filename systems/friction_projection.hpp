#pragma once
/// \file
/// Friction projection: tangential spring-dashpot with the Coulomb cap |f_t| <= mu |f_n|.
#include "engine/world.hpp"

namespace av::sys {

struct FrictionParams {
  double k_t;   ///< (m/t0^2)
  double eta_t; ///< (m/t0)
  double mu;    ///< Coulomb coefficient
};

/// Reads geometry, normal_force. Writes tangential_force, history (rescaled when sliding).
/// Idempotent: a second call finds |f_t| = mu |f_n| and changes nothing.
void friction_projection(const FrictionParams& prm, World& w);

} // namespace av::sys
