#pragma once
/// \file
/// Neighbor rebuild: cell grid + Verlet pair list with a skin, Lees-Edwards aware. Contact
/// histories are carried over to the new list, so a contact survives rebuilds and wraps.
#include <cstddef>

#include "engine/schedule.hpp"
#include "engine/world.hpp"

namespace av::sys {

/// True when some pair may have come `skin` closer since the last rebuild. The bound is exact
/// for sheared boxes: with the co-moving displacement d_i = Dr_i - Dgamma y_i x^, a pair's
/// separation changes by at most |d_i| + |d_j| + |Dgamma| * range (range = largest contact
/// distance), because the affine and Lees-Edwards drift of a pair is Dgamma times its y
/// separation. Reads positions, box, pairs. Safe to call any number of times.
bool neighbor_needs_rebuild(const World& w);

/// Rebuilds the pair list: reduces the Lees-Edwards offset modulo L, wraps positions into the
/// primary box, bins particles in cells of side >= range + skin, re-sorts the particles in cell
/// order when `neighbor.reorder` is set (every particle column is permuted, `tag` keeps each
/// particle's identity), lists every pair closer than r_i + r_j + skin (i < j) in (i, j) order
/// with its image shift, carries the history of touching pairs through the permutation, and
/// rebuilds the per-particle incidence lists. Falls back to an O(N^2) search (and no re-sort)
/// when the grid has fewer than 3 cells a side. Writes positions (wrapping; with the re-sort
/// every particle column), box (offset), pairs, history.
void neighbor_rebuild(World& w);

/// Rebuild only if neighbor_needs_rebuild (or the list is invalid). Returns whether it did.
bool neighbor_update(World& w);
/// The same with the displacement measure already taken this step (kick_drift_shear's: the
/// largest squared co-moving displacement since the last rebuild, -1 to rebuild).
bool neighbor_update(World& w, double max_displacement2);
/// A rebuild re-sorts every particle column into cell order, so it writes them all.
inline Access neighbor_update_access() {
  using D = Data;
  return {D::positions | D::box | D::static_props, D::pairs | D::positions | D::velocities |
                                                       D::spins | D::forces | D::torques |
                                                       D::static_props | D::box | D::history};
}

/// Particle order across rebuilds.
enum class ParticleOrder {
  keep,  ///< indices never change (the packing generator and tests index particles)
  cells, ///< re-sorted in cell order at every rebuild (shear runs: locality of the pair passes)
};

/// Sets the neighbor range from the largest radius and the skin (call after radii change) and
/// the particle order.
void neighbor_configure(World& w, double skin, ParticleOrder order = ParticleOrder::keep);

} // namespace av::sys
