#pragma once
/// \file
/// Packing generator: a dilute random non-overlapping state (random sequential addition at
/// packing.phi_start), then diameters grow to their final size over packing.grow_steps of
/// damped frictionless dynamics, then damped relaxation at the final area fraction. Growth is
/// slow against the collision time, so overlaps stay a few percent of a diameter and no pair
/// passes through another. Seeded by particles.seed; reproducible bit for bit.
#include "engine/scene.hpp"
#include "engine/world.hpp"

namespace av::sys {

struct PackingReport {
  double max_overlap_ratio = 0;   ///< largest overlap / smaller diameter seen while packing
  double final_overlap_ratio = 0; ///< same, in the final state
  std::int64_t steps = 0;         ///< dynamics steps taken
  double kinetic_energy = 0;      ///< before velocities are zeroed
};

/// Fills `w` (particles, box, neighbor list) with a packing of the scene. Velocities and spins
/// end at zero; the box offset and strain at zero. Throws std::runtime_error if the random start
/// cannot be placed.
PackingReport make_packing(const SceneConfig& scene, const Derived& d, World& w);

/// Places particles without overlap at radii scale `scale` (random sequential addition).
void random_start(const SceneConfig& scene, const Derived& d, double scale, World& w);

/// The scene's disk masses (particles.mass): m = 1, or m = (d/d0)^2 for "area"; I = m d^2/8.
/// make_packing packs with equal masses and calls this at the end, so that both mass
/// conventions start from the same packing.
void assign_masses(const SceneConfig& scene, World& w);

} // namespace av::sys
