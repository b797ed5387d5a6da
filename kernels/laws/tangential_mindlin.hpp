#pragma once
/// \file
/// Mindlin's tangential stiffness (R. D. Mindlin, J. Appl. Mech. 16, 259 (1949)): proportional to
/// the radius of the Hertz contact, k_t = kt_over_kn k_n sqrt(R_eff xi), with the tangential
/// dashpot scaled alike (eta_t sqrt(R_eff xi)), as LAMMPS's gran/hertz/history does. The history
/// xi_t stays a tangential displacement: the spring force is -k_t(xi) xi_t at the current
/// overlap (the simplification of Mindlin and Deresiewicz's incremental law DEM codes make).
/// Parameters: contact.kt_over_kn, contact.etat_over_etan. Needs: the radii of both disks, in
/// the friction pass as well. Only with normal_law = "hertz" (engine/contact_model.cpp refuses
/// it with the linear law, whose contact has no radius).
#include "kernels/laws/normal_hertz.hpp"

namespace av::kern {

/// Scene value contact.tangential_stiffness = "mindlin".
struct MindlinTangential {
  static constexpr bool constant = false;
  template <class T> static T factor(T overlap, T ri, T rj) {
    return hertz_contact_radius(overlap, ri, rj);
  }
};

} // namespace av::kern
