#include "systems/integrate.hpp"

#include <algorithm>
#include <cmath>

#include "engine/parallel.hpp"
#include "kernels/contact_kernels.hpp"
#include "systems/contact_force.hpp"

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
  const double dt = w.dt, h = 0.5 * w.dt, dg = w.strain_step;
  const double strain = w.strain_at(w.box.step + 1); // affine_shear's: the clock's next step
  const bool measure = ns.valid && ns.x_ref.size() == p.size();
  const double dgr = strain - ns.strain_ref; // neighbor_needs_rebuild's strain since the rebuild
  kern::ParticleColumns pc;
  double* rec = nullptr;
  if (prm.records) {
    pc = particle_columns(p, prm.record_spins);
    w.contacts.records.resize(p.size() * kern::record::stride);
    rec = w.contacts.records.data();
  }
  const MaxValue m = deterministic_reduce<MaxValue>(p.size(), [&](std::size_t b, std::size_t e) {
    MaxValue r;
    for (std::size_t k = b; k < e; ++k) {
      half_kick(p, k, h, prm.rotation);
      p.x[k] += dt * p.vx[k];
      p.y[k] += dt * p.vy[k];
      p.x[k] += dg * p.y[k];
      if (measure)
        r.v = std::max(r.v, ns.displacement2(p.x[k], p.y[k], k, dgr));
    }
    if (rec) // the block's drifted state, still in cache; the forces are still this step's
      kern::fill_records(rec, pc, h, b, e);
    return r;
  });
  w.box.offset += dg * w.box.length;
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
