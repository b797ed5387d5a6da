#pragma once
/// \file
/// Contact update: per pair slot, the current separation (with its image shift), normal,
/// overlap and relative velocities; creates the tangential history at first touch, advances it
/// while the pair overlaps and erases it when the pair separates.
#include "engine/world.hpp"

namespace av::sys {

struct ContactUpdateParams {
  bool frictional = true;      ///< compute vt and the history (false: mu = 0 needs neither)
  bool advance_history = true; ///< false for a force evaluation that is not a time step
  /// vt without the streaming part (contact.tangential_velocity = "peculiar"); vn keeps it.
  bool peculiar_tangential = false;
};

/// Relative velocities use the velocity predicted at the end of the step, v + (dt/2) F/m
/// (v holds the half-step velocity of velocity Verlet, F the previous force), which makes the
/// dashpots second-order accurate. History: xi_t += vt dt on touching pairs, 0 elsewhere; as
/// xi_t is a scalar along the current tangent it is rotated with the contact automatically.
/// Reads positions, velocities, spins, forces, torques, static props, box, pairs.
/// Writes geometry, history.
void contact_update(const ContactUpdateParams& prm, World& w);

} // namespace av::sys
