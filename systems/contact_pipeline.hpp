#pragma once
/// \file
/// The contact steps of a model, in one place: the fused contact pass (systems/contact_force)
/// and, when a chosen option needs it, the friction projection after it
/// (systems/tangential_force), with their parameters taken from the ContactModel. The plan,
/// the initial force evaluation, the packing, the bench (through the plan) and the tests'
/// stepper all get their contact steps here.
#include <string>

#include "engine/contact_model.hpp"
#include "engine/world.hpp"
#include "systems/contact_force.hpp"
#include "systems/tangential_force.hpp"

namespace av::sys {

struct ContactSteps {
  ContactForceParams force;
  bool projection = false; ///< the friction projection runs after the pass
  TangentialForceParams tangential;
  /// What the steps compute, for `avalanche plan`.
  std::string force_note, projection_note;
};

/// The steps of `m` for a time step (advance = true) or for a force evaluation that does not
/// advance the history (advance = false); `frictional` is Effects::friction (mu > 0, or every
/// system forced). The plan adds its hand-overs (stress sums, force records, particle records)
/// to `force`.
ContactSteps contact_steps(const ContactModel& m, bool frictional, bool advance = true);

/// Runs the steps on w: contact_force, then tangential_force when `s.projection`.
void run_contact_steps(const ContactSteps& s, World& w);

} // namespace av::sys
