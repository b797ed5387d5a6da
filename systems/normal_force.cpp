#include "systems/normal_force.hpp"

#include "engine/parallel.hpp"
#include "kernels/contact_law.hpp"

namespace av::sys {

void normal_force(const NormalForceParams& prm, World& w) {
  ContactStore& c = w.contacts;
  const double clamp = prm.clamp_attractive ? 1.0 : 0.0;
  parallel_blocks(c.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k)
      c.fn[k] = kern::normal_force(c.overlap[k], c.vn[k], prm.k_n, prm.eta_n, clamp);
  });
}

} // namespace av::sys
