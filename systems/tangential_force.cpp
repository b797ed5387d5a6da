#include "systems/tangential_force.hpp"

#include "engine/parallel.hpp"
#include "kernels/dispatch.hpp"

namespace av::sys {

// coulomb_tangential over the slots, vectorized (kernels/dispatch.hpp); the scalar pass is the
// same formula with T = double, and both give the same bits.
void tangential_force(const TangentialForceParams& prm, World& w) {
  ContactStore& c = w.contacts;
  kern::ContactColumns cols;
  cols.xi_t = c.xi_t.data();
  cols.vt = c.vt.data();
  cols.fn = c.fn.data();
  cols.overlap = c.overlap.data();
  cols.ft = c.ft.data();
  cols.sliding = c.sliding.data();
  kern::ContactConstants k;
  k.k_t = prm.k_t;
  k.eta_t = prm.eta_t;
  k.mu = prm.mu;
  k.k_n = prm.k_n;
  k.dt = w.dt;
  k.law = prm.law;
  k.advance_history = prm.advance_history;
  k.normal = prm.normal;
  k.tangential_stiffness = prm.tangential_stiffness;
  if (prm.normal != kern::NormalLaw::linear ||
      prm.tangential_stiffness != kern::TangentialStiffness::constant) {
    cols.i = c.i.data();
    cols.j = c.j.data();
    cols.radius = w.particles.radius.data();
  }
  parallel_blocks(c.size(),
                  [&](std::size_t b, std::size_t e) { kern::run_tangential_pass(cols, k, b, e); });
}

} // namespace av::sys
