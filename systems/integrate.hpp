#pragma once
/// \file
/// Integration of translation and rotation by velocity Verlet (kick-drift-kick).
/// Why: second order, time reversible and symplectic for the conservative part, one force
/// evaluation per step; with the dashpots fed the predicted end-of-step velocity (see
/// contact_update) the damping is second order too. The paper's affine step is applied
/// separately (affine_shear); velocities are peculiar and, as in the paper's protocol, carry no
/// SLLOD-like -gamma_dot v_y term.
#include "engine/schedule.hpp"
#include "engine/world.hpp"

namespace av::sys {

struct IntegrateParams {
  bool rotation = true; ///< integrate spins (mu = 0 needs none)
  /// kick_drift_shear: also write the contact pass's particle records (kern::drift_pass, into
  /// ContactStore::records) particle by particle after its drift, with the spins' part when
  /// `record_spins`, so the contact pass of the step need not sweep the particles again unless a
  /// rebuild moves them (ContactForceParams::records_filled).
  bool records = false;
  bool record_spins = false;
};

/// Velocity Verlet's half kick of the particle at index k, h = dt/2: v += h F/m, and with
/// `rotation` w += h T/I. Every kick of the step is this one (the integrate systems,
/// force_accumulate's sweep, and kern::drift_pass for kick_drift_shear, with the same operations
/// in the same order), so the fused sweeps give the same bits.
inline void half_kick(ParticleStore& p, std::size_t k, double h, bool rotation) {
  p.vx[k] += h * p.fx[k] * p.inv_mass[k];
  p.vy[k] += h * p.fy[k] * p.inv_mass[k];
  if (rotation)
    p.omega[k] += h * p.torque[k] * p.inv_inertia[k];
}

/// First half: v += (dt/2) F/m, x += dt v; and w += (dt/2) T/I.
/// Reads forces, torques, static props. Writes velocities, spins, positions.
void integrate_first_half(const IntegrateParams& prm, World& w);
inline Access integrate_first_half_access(const IntegrateParams& p) {
  using D = Data;
  return {D::forces | D::static_props | (p.rotation ? D::spins | D::torques : 0u),
          D::velocities | D::positions | (p.rotation ? bits(D::spins) : 0u)};
}
/// The plan's first sweep of a sheared step: integrate_first_half, affine_shear and the
/// neighbor list's displacement measure in one pass over the particles, with per particle the
/// same operations in the same order as the separate systems (so the same bits). Returns the
/// largest squared co-moving displacement since the last rebuild (neighbor_needs_rebuild's
/// measure, for neighbor_update(w, measure)), or -1 when the list must be rebuilt anyway.
/// Reads forces, torques, static props, the neighbor reference. Writes velocities, spins,
/// positions, box.
double kick_drift_shear(const IntegrateParams& prm, World& w);
/// integrate_first_half's, and the positions and pairs for the displacement measure.
inline Access kick_drift_shear_access(const IntegrateParams& p) {
  using D = Data;
  const Access a = integrate_first_half_access(p);
  return {a.reads | D::positions | D::pairs, a.writes | D::box};
}
/// Second half: v += (dt/2) F/m; w += (dt/2) T/I. Reads forces, torques. Writes velocities, spins.
void integrate_second_half(const IntegrateParams& prm, World& w);

/// Background viscous damping v *= exp(-rate dt) (packing only; not part of the paper's model).
void viscous_damping(double rate, World& w);

} // namespace av::sys
