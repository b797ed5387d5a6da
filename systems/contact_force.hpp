#pragma once
/// \file
/// Fused contact pass: in one sweep over the pair slots, the geometry and relative velocities
/// (as contact_update), the normal spring-dashpot (as normal_force) and, per mode, the history
/// and the Coulomb-capped tangential force (as tangential_force), vectorized with the widest
/// instruction set the CPU has (kernels/dispatch.hpp). The separate systems stay the reference:
/// this one gives their results, operation for operation, without the intermediate columns
/// (vn is never stored; vt only when the friction projection runs as its own pass).
#include "engine/schedule.hpp"
#include "engine/world.hpp"
#include "kernels/contact_kernels.hpp"
#include "kernels/contact_law.hpp"
#include "systems/stress.hpp"

namespace av::sys {

struct ContactForceParams {
  double k_n;   ///< (m/t0^2)
  double eta_n; ///< (m/t0)
  bool clamp_attractive = false;
  /// none (mu = 0: no spins, no history), history (advance the history and store vt for a
  /// following tangential_force; history_peculiar: vt without the streaming part) or
  /// capped (the Coulomb cap in this pass too).
  kern::TangentialMode tangential = kern::TangentialMode::none;
  double k_t = 0, eta_t = 0, mu = 0; ///< used by `capped` only
  /// The law parts (kernels/laws/); the linear law with the constant stiffness by default.
  kern::NormalLaw normal = kern::NormalLaw::linear;
  kern::TangentialStiffness tangential_stiffness = kern::TangentialStiffness::constant;
  /// false for a force evaluation that is not a time step, and with a variant law, whose
  /// tangential_force advances the history itself (need_history_in_projection)
  bool advance_history = true;
  /// Where to leave the stress sums of the slots (modes none and capped, whose forces are final
  /// here; the stress system then only adds them up). Null: no sums.
  StressPartials* stress = nullptr;
  /// Modes none and capped: also leave each slot's force and torques in ContactStore::pair_force
  /// for force_accumulate's `pair_forces` gather (the plan's pipeline); released otherwise.
  bool pair_forces = false;
  /// The particle records (ContactStore::records) are already this step's: the plan's
  /// kick_drift_shear wrote them after the drift and no rebuild has moved the particles since.
  /// False: the pass fills them itself.
  bool records_filled = false;
};

/// Reads positions, velocities, forces, static props, box, pairs; spins and torques unless
/// `none`. Writes geometry (overlap; nx, ny and dist unless the forces are final and go to
/// `pair_forces`, where no later system of the step reads them; vt with the history modes),
/// normal_force; history unless `none`; tangential_force with `capped`. Releases the columns it
/// does not refresh (vn always, vt but in the history modes, nx, ny and dist when not stored)
/// so that nothing reads stale values: store_geometry recomputes them for a reader outside the
/// step.
void contact_force(const ContactForceParams& prm, World& w);
inline Access contact_force_access(const ContactForceParams& p) {
  using D = Data;
  using M = kern::TangentialMode;
  const bool frictional = p.tangential != M::none;
  const bool final_forces = p.tangential == M::none || p.tangential == M::capped;
  const std::uint32_t history = frictional ? bits(D::history) : 0u;
  return {D::positions | D::velocities | D::forces | D::static_props | D::box | D::pairs |
              (frictional ? D::spins | D::torques : 0u) | history,
          D::geometry | D::normal_force | history |
              (p.tangential == M::capped ? bits(D::tangential_force) : 0u) |
              (final_forces && p.pair_forces ? bits(D::pair_forces) : 0u)};
}

/// Slot k's separation r_ij from the particles' positions, its images and the box
/// (kern::separation, as the contact pass forms it).
inline kern::Separation<double> slot_separation(const World& w, std::size_t k) {
  const ParticleStore& p = w.particles;
  const ContactStore& c = w.contacts;
  const std::uint32_t i = c.i[k], j = c.j[k];
  return kern::separation(p.x[i], p.x[j], p.y[i], p.y[j], static_cast<double>(c.image_x[k]),
                          static_cast<double>(c.image_y[k]), w.box.offset, w.box.length);
}

/// Whether ContactStore::nx, ny and dist hold every slot's current geometry.
inline bool geometry_stored(const ContactStore& c) {
  return c.nx.size() == c.size() && c.ny.size() == c.size() && c.dist.size() == c.size();
}
/// Every slot's nx, ny and dist from the positions and the box, with the contact pass's
/// operations: the same bits as a pass at these positions. Reads positions, static props, box,
/// pairs.
void slot_geometry(const World& w, Column<double>& nx, Column<double>& ny, Column<double>& dist);
/// ContactStore::nx, ny and dist made by slot_geometry unless they are stored already, for a
/// reader of the geometry between steps (the Python view). Writes geometry.
void store_geometry(World& w);

/// The particle columns the records are filled from (kern::fill_records); the spin columns only
/// with `spins`.
kern::ParticleColumns particle_columns(const ParticleStore& p, bool spins);

} // namespace av::sys
