#pragma once
// Tiny hand-built worlds for driving one system alone.
#include <vector>

#include "engine/contact_model.hpp"
#include "engine/scene.hpp"
#include "engine/world.hpp"
#include "systems/contact_pipeline.hpp"
#include "systems/contact_update.hpp"
#include "systems/force_accumulate.hpp"
#include "systems/integrate.hpp"
#include "systems/neighbor_rebuild.hpp"
#include "systems/normal_force.hpp"
#include "systems/tangential_force.hpp"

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

/// One full velocity-Verlet step with the contact steps of a model (sys::contact_steps, the
/// pipeline the plan uses), the force gather and the integrator, called directly in order.
struct Stepper {
  ContactModel model;
  bool frictional = true;
  void forces(World& w, bool advance) const {
    sys::run_contact_steps(sys::contact_steps(model, frictional, advance), w);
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

/// A model with the constants d, friction mu and the tangential conventions `law`, under the
/// normal law and tangential stiffness given (needs as the registry declares them).
inline ContactModel model(const Derived& d, double mu, const kern::FrictionLaw& law = {},
                          kern::NormalLaw normal = kern::NormalLaw::linear,
                          kern::TangentialStiffness ts = kern::TangentialStiffness::constant) {
  ContactModel m;
  m.k_n = d.k_n;
  m.eta_n = d.eta_n;
  m.k_t = d.k_t;
  m.eta_t = d.eta_t;
  m.mu = mu;
  m.friction = law;
  m.normal = normal;
  m.tangential_stiffness = ts;
  m.identify();
  return m;
}

inline Stepper stepper(const Derived& d, double mu, const kern::FrictionLaw& law = {}) {
  return Stepper{model(d, mu, law), mu > 0};
}

} // namespace av::test
