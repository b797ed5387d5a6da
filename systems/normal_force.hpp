#pragma once
/// \file
/// Normal force: linear spring-dashpot f_n = k_n xi - eta_n v_n on touching pairs.
#include "engine/world.hpp"

namespace av::sys {

struct NormalForceParams {
  double k_n;                    ///< (m/t0^2)
  double eta_n;                  ///< (m/t0)
  bool clamp_attractive = false; ///< f_n >= 0 when true
};

/// Reads geometry. Writes normal_force. Pure: safe to call twice.
void normal_force(const NormalForceParams& prm, World& w);

} // namespace av::sys
