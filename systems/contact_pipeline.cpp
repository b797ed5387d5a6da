#include "systems/contact_pipeline.hpp"

namespace av::sys {

ContactSteps contact_steps(const ContactModel& m, bool frictional, bool advance) {
  using kern::TangentialMode;
  ContactSteps s;
  const TangentialMode mode = m.tangential_mode(frictional);
  s.projection = mode == TangentialMode::history || mode == TangentialMode::history_peculiar;
  s.force =
      ContactForceParams{.k_n = m.k_n,
                         .eta_n = m.eta_n,
                         .clamp_attractive = m.clamp_attractive,
                         .tangential = mode,
                         .k_t = m.k_t,
                         .eta_t = m.eta_t,
                         .mu = m.mu,
                         .normal = m.normal,
                         .tangential_stiffness = m.tangential_stiffness,
                         .advance_history = advance && !m.needs_any(need_history_in_projection)};
  s.tangential = TangentialForceParams{.k_t = m.k_t,
                                       .eta_t = m.eta_t,
                                       .mu = m.mu,
                                       .law = m.friction,
                                       .k_n = m.k_n,
                                       .advance_history = advance,
                                       .normal = m.normal,
                                       .tangential_stiffness = m.tangential_stiffness};
  const std::string normal = m.normal == kern::NormalLaw::hertz ? "Hertz" : "linear";
  s.force_note =
      "geometry + " + normal + " normal spring-dashpot" +
      (mode == TangentialMode::none ? std::string()
       : mode == TangentialMode::capped
           ? " + tangential spring-dashpot + history + "
             "Coulomb cap"
           : " + vt (history advanced by " +
                 std::string(s.force.advance_history ? "this pass" : "tangential_force") + ")");
  s.projection_note = "tangential spring-dashpot + Coulomb cap, SIMD; law: " + m.describe();
  return s;
}

void run_contact_steps(const ContactSteps& s, World& w) {
  contact_force(s.force, w);
  if (s.projection)
    tangential_force(s.tangential, w);
}

} // namespace av::sys
