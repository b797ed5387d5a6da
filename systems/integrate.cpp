#include "systems/integrate.hpp"

#include <cmath>

#include "engine/parallel.hpp"

namespace av::sys {

void integrate_first_half(const IntegrateParams& prm, World& w) {
  ParticleStore& p = w.particles;
  const double dt = w.dt, h = 0.5 * w.dt;
  parallel_blocks(p.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      p.vx[k] += h * p.fx[k] * p.inv_mass[k];
      p.vy[k] += h * p.fy[k] * p.inv_mass[k];
      p.x[k] += dt * p.vx[k];
      p.y[k] += dt * p.vy[k];
      if (prm.rotation)
        p.omega[k] += h * p.torque[k] * p.inv_inertia[k];
    }
  });
}

void integrate_second_half(const IntegrateParams& prm, World& w) {
  ParticleStore& p = w.particles;
  const double h = 0.5 * w.dt;
  parallel_blocks(p.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      p.vx[k] += h * p.fx[k] * p.inv_mass[k];
      p.vy[k] += h * p.fy[k] * p.inv_mass[k];
      if (prm.rotation)
        p.omega[k] += h * p.torque[k] * p.inv_inertia[k];
    }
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
