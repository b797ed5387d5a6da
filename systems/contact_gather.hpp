#pragma once
/// \file
/// The contact pass and the force gather in one sweep over the particle blocks: for a block of
/// particles, the pass over their own slots (contact_force), then the gather and the second half
/// kick of each particle whose every slot is done (force_accumulate with `pair_forces`), while the
/// block's force records are still in cache, then its kinetic energy lanes. A slot (i, j) has
/// i < j and lies in i's list, so a particle's slots all lie in its own block or earlier ones:
/// taking blocks in order, every particle is ready when its block is. A particle that needs a
/// block another thread has not finished yet is gathered after the sweep. The forces,
/// velocities and kinetic lanes are those of contact_force then force_accumulate bit for bit,
/// for any thread count; the stress sums are per particle block (the slots of its particles),
/// not per slot block: the same sums in another fixed tree.
///
/// For the laws whose forces are final in the pass (modes none and capped) with its force
/// records; a law whose friction projection runs after the pass keeps the two systems.
#include <cstddef>
#include <vector>

#include "engine/schedule.hpp"
#include "engine/world.hpp"
#include "systems/contact_force.hpp"
#include "systems/force_accumulate.hpp"

namespace av::sys {

struct ContactGatherParams {
  /// The pass; `pair_forces` must be set and the mode none or capped.
  ContactForceParams force;
  /// The gather; `pair_forces` must be set. Its `kinetic` lanes are formed per block.
  ForceAccumulateParams gather;
};

/// What contact_force then force_accumulate read and write.
inline Access contact_gather_access(const ContactGatherParams& p) {
  const Access a = contact_force_access(p.force), b = force_accumulate_access(p.gather);
  return {a.reads | b.reads, a.writes | b.writes};
}

/// Throws std::invalid_argument unless the pass leaves final forces in records the gather
/// reads. Without a pair list (no rebuild yet) it runs contact_force and force_accumulate.
void contact_gather(const ContactGatherParams& prm, World& w);

/// contact_gather with its blocks run one by one on the calling thread in `order` (a
/// permutation of the particle blocks), for the tests: a block may come before the blocks it
/// needs, as on a busy thread team, and the results must not change.
void contact_gather_in_order(const ContactGatherParams& prm, World& w,
                             const std::vector<std::size_t>& order);

/// Particles the last contact_gather of this thread gathered after its sweep (a block they
/// needed was not finished when theirs was): 0 on one thread; for the tests and the bench.
std::size_t contact_gather_deferred();

} // namespace av::sys
