#include "systems/contact_update.hpp"

#include "engine/parallel.hpp"
#include "kernels/contact_law.hpp"
#include "systems/contact_force.hpp"

namespace av::sys {

void contact_update(const ContactUpdateParams& prm, World& w) {
  const ParticleStore& p = w.particles;
  ContactStore& c = w.contacts;
  const double rate = w.box.shear_rate;
  const double h = 0.5 * w.dt, dt = w.dt;
  for (Column<double>* col : {&c.nx, &c.ny, &c.dist, &c.vn, &c.vt})
    resize_column(*col, c.size());
  parallel_blocks(c.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const std::uint32_t i = c.i[k], j = c.j[k];
      const auto [dx, dy] = slot_separation(w, k);
      const double dvx =
          (p.vx[i] + h * p.fx[i] * p.inv_mass[i]) - (p.vx[j] + h * p.fx[j] * p.inv_mass[j]);
      const double dvy =
          (p.vy[i] + h * p.fy[i] * p.inv_mass[i]) - (p.vy[j] + h * p.fy[j] * p.inv_mass[j]);
      double wi = 0, wj = 0;
      if (prm.frictional) {
        wi = p.omega[i] + h * p.torque[i] * p.inv_inertia[i];
        wj = p.omega[j] + h * p.torque[j] * p.inv_inertia[j];
      }
      const auto g =
          prm.peculiar_tangential
              ? kern::pair_geometry<true>(dx, dy, p.radius[i], p.radius[j], dvx, dvy, wi, wj, rate)
              : kern::pair_geometry(dx, dy, p.radius[i], p.radius[j], dvx, dvy, wi, wj, rate);
      c.nx[k] = g.nx;
      c.ny[k] = g.ny;
      c.dist[k] = g.dist;
      c.overlap[k] = g.overlap;
      c.vn[k] = g.vn;
      if (prm.frictional) {
        c.vt[k] = g.vt;
        const double advanced = prm.advance_history ? c.xi_t[k] + g.vt * dt : c.xi_t[k];
        c.xi_t[k] = g.overlap > 0.0 ? advanced : 0.0;
      } else {
        c.vt[k] = 0.0;
      }
    }
  });
}

} // namespace av::sys
