#pragma once
/// \file
/// The Hertz normal law with viscoelastic damping (Kuwabara and Kono 1987; N. V. Brilliantov,
/// F. Spahn, J.-M. Hertzsch and T. Poeschel, Phys. Rev. E 53, 5382 (1996)), the form of LAMMPS's
/// gran/hertz/history: the linear law's spring and dashpot both multiplied by sqrt(R_eff xi),
///   f_n = sqrt(R_eff xi) (k_n xi - eta_n v_n),   R_eff = R_i R_j / (R_i + R_j).
/// Parameters: contact.k_n (m/(d0 t0^2)) and contact.eta_n (m/(d0 t0)), both required: the
/// restitution of this damping depends on the impact velocity, 1 - e ~ v^(1/5) (Brilliantov et
/// al.), so no single e can fix them. The time unit t0 is the one k_n and eta_n are given in.
/// Undamped two-body collision time: t_c = 3.2180 (m_eff / (k_n sqrt(R_eff)))^(2/5) v^(-1/5)
/// (engine/contact_model.cpp, hertz_collision_time). Needs: the radii of both disks.
/// Elastic stiffness at overlap xi: d f_n / d xi = (3/2) k_n sqrt(R_eff xi), which sets the
/// stability limit of the time step (engine/contact_model.cpp).
#include "kernels/laws/law_part.hpp"

namespace av::kern {

/// sqrt(R_eff max(xi, 0)): the contact's radius a = sqrt(R_eff xi) in d0, the factor of the
/// Hertz stiffness and of Mindlin's (0 for pairs apart).
template <class T> T hertz_contact_radius(T overlap, T ri, T rj) {
  return vsqrt(vmax(overlap, T(0.0)) * (ri * rj / (ri + rj)));
}

/// Scene value contact.normal_law = "hertz".
struct HertzNormal {
  static constexpr bool constant = false;
  template <class T> static T factor(T overlap, T ri, T rj) {
    return hertz_contact_radius(overlap, ri, rj);
  }
};

} // namespace av::kern
