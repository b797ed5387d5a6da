#pragma once
// Tiny hand-built worlds for driving one system alone.
#include <vector>

#include "engine/scene.hpp"
#include "engine/world.hpp"
#include "systems/contact_update.hpp"
#include "systems/force_accumulate.hpp"
#include "systems/friction_projection.hpp"
#include "systems/integrate.hpp"
#include "systems/neighbor_rebuild.hpp"
#include "systems/normal_force.hpp"

namespace av::test {

struct Disk {
  double x, y, r;
  double vx = 0, vy = 0, omega = 0;
};

/// A periodic L x L box holding `disks` (m = 1, I = m d^2/8), neighbor list built.
inline World tiny_world(double L, const std::vector<Disk>& disks, double skin = 0.3,
                        double dt = 0.1) {
  World w;
  w.box.length = L;
  w.dt = dt;
  ParticleStore& p = w.particles;
  p.resize(disks.size());
  std::size_t k = 0;
  for (const Disk& d : disks) {
    p.x[k] = d.x;
    p.y[k] = d.y;
    p.radius[k] = d.r;
    p.vx[k] = d.vx;
    p.vy[k] = d.vy;
    p.omega[k] = d.omega;
    p.inv_mass[k] = 1.0;
    p.inv_inertia[k] = 8.0 / (4.0 * d.r * d.r);
    p.tag[k] = static_cast<std::uint32_t>(k);
    ++k;
  }
  sys::neighbor_configure(w, skin);
  sys::neighbor_rebuild(w);
  return w;
}

/// The paper's contact constants (restitution 0.7, k_t = k_n, eta_t = eta_n).
inline Derived paper_constants() {
  SceneConfig s;
  return derive(s);
}

/// One full velocity-Verlet step with every contact system, called directly in order.
struct Stepper {
  sys::NormalForceParams nf;
  sys::FrictionParams fp;
  bool frictional = true;
  /// The law's history is advanced by contact_update (standard projection) or by the friction
  /// projection (variants), as the plan does (sys::history_in_projection).
  void forces(World& w, bool advance) const {
    const bool deferred = sys::history_in_projection(fp.law);
    sys::contact_update(
        {.frictional = frictional,
         .advance_history = advance && !deferred,
         .peculiar_tangential = fp.law.velocity == kern::FrictionLaw::Velocity::peculiar},
        w);
    sys::normal_force(nf, w);
    if (frictional) {
      sys::FrictionParams f = fp;
      f.advance_history = advance;
      sys::friction_projection(f, w);
    }
    sys::force_accumulate({.frictional = frictional}, w);
  }
  void step(World& w) const {
    sys::integrate_first_half({.rotation = frictional}, w);
    sys::neighbor_update(w);
    forces(w, true);
    sys::integrate_second_half({.rotation = frictional}, w);
    ++w.box.step;
    w.box.time += w.dt;
  }
};

inline Stepper stepper(const Derived& d, double mu, const kern::FrictionLaw& law = {}) {
  return Stepper{{.k_n = d.k_n, .eta_n = d.eta_n, .clamp_attractive = false},
                 {.k_t = d.k_t, .eta_t = d.eta_t, .mu = mu, .law = law, .k_n = d.k_n},
                 mu > 0};
}

} // namespace av::test
