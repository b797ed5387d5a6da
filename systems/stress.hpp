#pragma once
/// \file
/// Stress accumulation: the contact stress tensor and its normal/tangential split, contact and
/// sliding counts, kinetic energy (SPEC "Stress").
#include <cstdint>
#include <vector>

#include "engine/schedule.hpp"
#include "engine/world.hpp"
#include "kernels/contact_kernels.hpp"

namespace av::sys {

/// The stress sums of the contact slots, one kern::StressLanes per block of engine/parallel.hpp,
/// as the contact pass leaves them when its forces are final (modes none and capped: the plan's
/// fused pipeline), for the stress system of the same step.
struct StressPartials {
  std::vector<kern::StressLanes> blocks;
  std::int64_t rebuilds = -1; ///< NeighborState::rebuilds of the pair list they sum over
  std::size_t slots = 0;      ///< slots summed
};

/// The kinetic energy lanes of each particle block, as the plan's force gather leaves them right
/// after its second half kick (ForceAccumulateParams::kinetic), for the stress system of the same
/// step, which uses them once (`fresh` cleared).
struct KineticPartials {
  std::vector<kern::KineticLanes> blocks;
  bool fresh = false;
};

/// Fills kinetic energy lanes for particles [b, e) of block b / block_size (its lanes zeroed).
void kinetic_block(const World& w, bool spins, std::vector<kern::KineticLanes>& blocks,
                   std::size_t b, std::size_t e);

struct StressParams {
  bool frictional = true; ///< include tangential forces and rotational kinetic energy
  /// Sums left by this step's contact pass. Null, or left over another pair list: the stress
  /// system sums the stored slots itself (kern::stress_pass), with the same bits.
  const StressPartials* partials = nullptr;
  /// Kinetic energy lanes left by this step's force gather; null or not fresh: computed here,
  /// with the same bits.
  KineticPartials* kinetic = nullptr;
};

/// sigma_ab = -(1/L^2) sum f_ij,a r_ij,b with f_ij the force on i and r_ij = r_i - r_j (the
/// paper's sign: positive shear stress in steady shear at positive strain rate, positive
/// pressure P = -(sxx + syy)/2 under compression). sigma = (sxy + syx)/2 = sigma_n + sigma_t.
/// Each block's sums in kern::StressLanes lanes, the lanes and then the blocks added in a fixed
/// order: bitwise identical for any thread count and instruction set, fused or not.
/// Reads geometry, normal_force, tangential_force, velocities, spins, static props, box; and
/// positions and pairs, to form nx, ny and dist (slot_geometry) where the contact pass did not
/// store them and left no sums. Writes observables.
void stress(const StressParams& prm, World& w);
inline Access stress_access(const StressParams& p) {
  using D = Data;
  return {D::geometry | D::normal_force | D::velocities | D::static_props | D::box | D::positions |
              D::pairs | (p.frictional ? D::tangential_force | D::spins : 0u),
          bits(D::observables)};
}

} // namespace av::sys
