#include "systems/force_accumulate.hpp"

#include "engine/parallel.hpp"

namespace av::sys {

void force_accumulate(const ForceAccumulateParams& prm, World& w) {
  ParticleStore& p = w.particles;
  const ContactStore& c = w.contacts;
  if (c.first.size() != p.size() + 1) { // no pair list yet: no contact forces
    std::fill(p.fx.begin(), p.fx.end(), 0.0);
    std::fill(p.fy.begin(), p.fy.end(), 0.0);
    std::fill(p.torque.begin(), p.torque.end(), 0.0);
    return;
  }
  parallel_blocks(p.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t q = b; q < e; ++q) {
      double fx = 0, fy = 0, tq = 0;
      for (std::uint32_t s = c.first[q]; s < c.first[q + 1]; ++s) {
        const std::uint32_t code = c.incident[s];
        const std::uint32_t k = code >> 1;
        const double sign = (code & 1u) ? -1.0 : 1.0;
        const double nx = c.nx[k], ny = c.ny[k], fn = c.fn[k];
        if (prm.frictional) {
          const double ft = c.ft[k];
          fx += sign * (fn * nx - ft * ny);
          fy += sign * (fn * ny + ft * nx);
          tq -= ft * (p.radius[q] - 0.5 * c.overlap[k]);
        } else {
          fx += sign * fn * nx;
          fy += sign * fn * ny;
        }
      }
      p.fx[q] = fx;
      p.fy[q] = fy;
      p.torque[q] = tq;
    }
  });
}

} // namespace av::sys
