#pragma once
/// \file
/// The linear normal law (the paper's, SPEC "Contact law"): f_n = k_n xi - eta_n v_n.
/// Parameters: contact.k_n (m/t0^2) and contact.eta_n (m/t0), or contact.restitution, which
/// fixes k_n = eta_n with the time unit t0 = eta_n / k_n (engine/scene.cpp, derive).
/// Needs: nothing beyond the overlap and the normal velocity; its stiffness does not depend on
/// the overlap, so the slot loop uses the constants as they are (no factor, no extra operation:
/// the law's trajectories are those of the engine before the laws were parts).
#include "kernels/laws/law_part.hpp"

namespace av::kern {

/// Scene value contact.normal_law = "linear".
struct LinearNormal {
  /// The stiffness and the damping are constants: `scaled` returns them untouched.
  static constexpr bool constant = true;
  template <class T> static T factor(T, T, T) { return T(1.0); }
};

} // namespace av::kern
