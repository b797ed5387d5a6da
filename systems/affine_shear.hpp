#pragma once
/// \file
/// The affine shear step of the paper's protocol: x_i += dgamma y_i, the Lees-Edwards offset
/// advances by dgamma L, the strain by dgamma.
#include "engine/world.hpp"

namespace av::sys {

/// Reads positions (y). Writes positions (x), box. Uses w.strain_step.
void affine_shear(World& w);

} // namespace av::sys
