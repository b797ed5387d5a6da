#pragma once
// Runs a scene in memory (no run file): packing, then the scene's plan for a number of steps.
#include <functional>

#include "engine/schedule.hpp"
#include "systems/neighbor_rebuild.hpp"
#include "systems/packing.hpp"
#include "systems/plan.hpp"

namespace av::test {

/// Packs the scene into a world ready to shear (forces evaluated, neighbor list built).
inline World packed(const SceneConfig& s) {
  const Derived d = derive(s);
  World w;
  sys::make_packing(s, d, w);
  sys::prepare_shear(s, w);
  return w;
}

/// Advances `w` by `steps` with the scene's plan; `each` (optional) sees the world after every
/// step. Returns the plan, whose state (trackers, spectrum) the caller may inspect.
inline sys::Plan advance(const SceneConfig& s, World& w, std::int64_t steps,
                         const std::function<void(const World&)>& each = {}) {
  sys::Plan plan = sys::make_plan(s, derive(s), nullptr);
  Schedule sched(plan.systems);
  for (std::int64_t k = 0; k < steps; ++k) {
    sched.run_step(w);
    if (each)
      each(w);
  }
  return plan;
}

/// A small valid scene: N disks, sheared at strain_step, steady from 0.
inline SceneConfig small_scene(std::int64_t n, double mu, double strain_step = 1e-4) {
  SceneConfig s;
  s.particles.n = n;
  s.contact.mu = mu;
  s.packing.grow_steps = 1000;
  s.packing.relax_steps = 500;
  s.shear.strain_step = strain_step;
  s.shear.strain_end = 1.0;
  s.shear.steady_from = 0.0;
  return s;
}

} // namespace av::test
