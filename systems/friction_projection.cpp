#include "systems/friction_projection.hpp"

#include "engine/parallel.hpp"
#include "kernels/contact_law.hpp"

namespace av::sys {

void friction_projection(const FrictionParams& prm, World& w) {
  ContactStore& c = w.contacts;
  parallel_blocks(c.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const auto t = kern::coulomb_tangential(c.xi_t[k], c.vt[k], c.fn[k], c.overlap[k], prm.k_t,
                                              prm.eta_t, prm.mu);
      c.ft[k] = t.ft;
      c.xi_t[k] = t.xi;
      c.sliding[k] = t.sliding > 0.5 ? 1 : 0;
    }
  });
}

} // namespace av::sys
