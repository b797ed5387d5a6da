#pragma once
/// \file
/// Friction projection: tangential spring-dashpot with the Coulomb cap |f_t| <= mu |f_n|.
#include "engine/schedule.hpp"
#include "engine/world.hpp"
#include "kernels/contact_law.hpp"
#include "kernels/laws/law_part.hpp"

namespace av::sys {

struct TangentialForceParams {
  double k_t;   ///< (m/t0^2)
  double eta_t; ///< (m/t0)
  double mu;    ///< Coulomb coefficient
  /// The law's open conventions (contact.tangential_velocity, slip_test, cap, slide_direction,
  /// slide_history, slide_dashpot); the defaults are the standard law.
  kern::FrictionLaw law = {};
  double k_n = 0; ///< (m/t0^2), for the elastic cap mu k_n xi (FrictionLaw::Cap::elastic)
  /// Variant laws only: advance the history by vt dt here (a time step) or not (a force
  /// evaluation that is not a step). The standard law's history is advanced by contact_update
  /// or contact_force instead (the model's need_history_in_projection, engine/contact_model.hpp).
  bool advance_history = true;
  /// The law parts (kernels/laws/): a part whose constants depend on the contact (Hertz's k_n
  /// in the elastic cap, Mindlin's k_t and eta_t) makes the pass read the disks' radii.
  kern::NormalLaw normal = kern::NormalLaw::linear;
  kern::TangentialStiffness tangential_stiffness = kern::TangentialStiffness::constant;
};

/// Reads geometry, normal_force (and, with a variant law, vt and the history before the
/// step). Writes tangential_force, history (rescaled when sliding, or per the variant).
/// Standard law: idempotent, a second call finds |f_t| = mu |f_n| and changes nothing.
void tangential_force(const TangentialForceParams& prm, World& w);
/// With a law part whose constants depend on the contact, the radii (static_props) as well.
inline Access tangential_force_access(const TangentialForceParams& p) {
  using D = Data;
  const bool radii = p.normal != kern::NormalLaw::linear ||
                     p.tangential_stiffness != kern::TangentialStiffness::constant;
  return {D::geometry | D::normal_force | D::history | (radii ? bits(D::static_props) : 0u),
          D::tangential_force | D::history};
}

} // namespace av::sys
