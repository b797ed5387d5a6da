#include "systems/integrate.hpp"

#include <algorithm>
#include <cmath>

#include "engine/parallel.hpp"
#include "kernels/contact_kernels.hpp"
#include "kernels/dispatch.hpp"

namespace av::sys {

void integrate_first_half(const IntegrateParams& prm, World& w) {
  ParticleStore& p = w.particles;
  const double dt = w.dt, h = 0.5 * w.dt;
  parallel_blocks(p.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      half_kick(p, k, h, prm.rotation);
      p.x[k] += dt * p.vx[k];
      p.y[k] += dt * p.vy[k];
    }
  });
}

double kick_drift_shear(const IntegrateParams& prm, World& w) {
  ParticleStore& p = w.particles;
  const NeighborState& ns = w.neighbor;
  const double strain = w.strain_at(w.box.step + 1); // affine_shear's: the clock's next step
  const bool measure = ns.valid && ns.x_ref.size() == p.size();
  kern::DriftColumns c;
  c.x = p.x.data();
  c.y = p.y.data();
  c.vx = p.vx.data();
  c.vy = p.vy.data();
  c.omega = p.omega.data();
  c.fx = p.fx.data();
  c.fy = p.fy.data();
  c.torque = p.torque.data();
  c.inv_mass = p.inv_mass.data();
  c.inv_inertia = p.inv_inertia.data();
  c.radius = p.radius.data();
  c.kick_spins = prm.rotation;
  if (measure) {
    c.x_ref = ns.x_ref.data();
    c.y_ref = ns.y_ref.data();
  }
  if (prm.records) { // the drifted state, still in registers; the forces are still this step's
    w.contacts.records.resize(p.size() * kern::record::stride);
    c.records = w.contacts.records.data();
    c.record_spins = prm.record_spins;
  }
  // dg_ref: neighbor_needs_rebuild's strain since the rebuild
  const kern::DriftConstants k{w.dt, 0.5 * w.dt, w.strain_step, strain - ns.strain_ref};
  const MaxValue m = deterministic_reduce<MaxValue>(p.size(), [&](std::size_t b, std::size_t e) {
    return MaxValue{kern::run_drift_pass(c, k, b, e)};
  });
  w.box.offset += w.strain_step * w.box.length;
  w.box.strain = strain;
  return measure ? m.v : -1.0;
}

void integrate_second_half(const IntegrateParams& prm, World& w) {
  ParticleStore& p = w.particles;
  const double h = 0.5 * w.dt;
  parallel_blocks(p.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k)
      half_kick(p, k, h, prm.rotation);
  });
}

void viscous_damping(double rate, World& w) {
  ParticleStore& p = w.particles;
  const double f = std::exp(-rate * w.dt);
  for (std::size_t k = 0; k < p.size(); ++k) {
    p.vx[k] *= f;
    p.vy[k] *= f;
    p.omega[k] *= f;
  }
}

} // namespace av::sys
