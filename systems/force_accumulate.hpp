#pragma once
/// \file
/// Force accumulation: per particle, the sum of its contact forces and torques, gathered over
/// its incidence list in slot order (no atomics; identical for any thread count).
#include "engine/schedule.hpp"
#include "engine/world.hpp"
#include "systems/stress.hpp"

namespace av::sys {

struct ForceAccumulateParams {
  bool frictional = true; ///< include tangential forces and torques
  /// Also the second half kick of velocity Verlet, particle by particle right after its sums
  /// (the plan's form: one sweep over the particles instead of two; the same operations as
  /// integrate_second_half, so the same bits). `rotation` kicks the spins too.
  bool kick = false;
  bool rotation = true;
  /// Read the contact pass's per-slot records (ContactStore::pair_force, written when its
  /// `pair_forces` is set) instead of n, f_n, f_t and the overlap: one record a slot instead of
  /// five columns, the same sums bit for bit. The plan sets both; without the records (a law
  /// whose friction projection runs after the pass) the columns are read.
  bool pair_forces = false;
  /// With `kick`: also each block's kinetic energy lanes right after its kick, while the block
  /// is in cache, for the stress system of the step (StressParams::kinetic); with the spins'
  /// part when `frictional`, as StressParams::frictional adds it there.
  KineticPartials* kinetic = nullptr;
};

/// F_i = sum_c s (f_n n + f_t t) with s = +1 if i is the pair's first particle, -1 otherwise;
/// torque = -l f_t on both particles of a pair, l = R - xi/2 the lever to the contact point
/// (the tangential force on i is +f_t t at -l_i n, on j it is -f_t t at +l_j n; n x t = 1).
/// Since l_i + l_j = |r_ij| the pair exerts no net torque: angular momentum is conserved.
/// Reads geometry, normal_force, tangential_force, pairs, static props. Writes forces, torques;
/// with `kick` also velocities and spins.
void force_accumulate(const ForceAccumulateParams& prm, World& w);
/// The force records or the slot columns they replace; with `kick`, the velocities (and spins).
inline Access force_accumulate_access(const ForceAccumulateParams& p) {
  using D = Data;
  const std::uint32_t spins = p.rotation ? bits(D::spins) : 0u;
  return {(p.pair_forces
               ? bits(D::pair_forces)
               : D::geometry | D::normal_force | (p.frictional ? bits(D::tangential_force) : 0u)) |
              D::pairs | D::static_props | (p.kick ? D::velocities | spins : 0u),
          D::forces | (p.frictional ? bits(D::torques) : 0u) |
              (p.kick ? D::velocities | spins : 0u)};
}

} // namespace av::sys
