#include "systems/affine_shear.hpp"

#include "engine/parallel.hpp"

namespace av::sys {

void affine_shear(World& w) {
  ParticleStore& p = w.particles;
  const double dg = w.strain_step;
  parallel_blocks(p.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k)
      p.x[k] += dg * p.y[k];
  });
  w.box.offset += dg * w.box.length;
  w.box.strain = w.strain_at(w.box.step + 1); // the clock advances the step after this system
}

} // namespace av::sys
