#include "systems/force_accumulate.hpp"

#include "engine/parallel.hpp"
#include "kernels/contact_kernels.hpp"
#include "kernels/dispatch.hpp"
#include "systems/integrate.hpp"

namespace av::sys {
namespace {

// Particle q's sums in slot order: the slots where it is j (force -f), then its own (+f); with
// Kick, then integrate_second_half's update of q (v += (dt/2) F/m, w += (dt/2) T/I).
template <bool Frictional, bool Kick, bool Rotation>
void gather(const ContactStore& c, ParticleStore& p, double h, std::size_t b, std::size_t e) {
  const std::uint32_t* own = c.slot_first.data();
  const std::uint32_t* jfirst = c.incident_first.data();
  const std::uint32_t* inc = c.incident.data();
  const double *nx = c.nx.data(), *ny = c.ny.data(), *fn = c.fn.data(), *ft = c.ft.data(),
               *ov = c.overlap.data();
  for (std::size_t q = b; q < e; ++q) {
    double fx = 0, fy = 0, tq = 0;
    const double r = p.radius[q];
    for (std::uint32_t s = jfirst[q]; s < jfirst[q + 1]; ++s) {
      const std::uint32_t k = inc[s];
      if constexpr (Frictional) {
        fx -= fn[k] * nx[k] - ft[k] * ny[k];
        fy -= fn[k] * ny[k] + ft[k] * nx[k];
        tq -= ft[k] * (r - 0.5 * ov[k]);
      } else {
        fx -= fn[k] * nx[k];
        fy -= fn[k] * ny[k];
      }
    }
    for (std::uint32_t k = own[q]; k < own[q + 1]; ++k) {
      if constexpr (Frictional) {
        fx += fn[k] * nx[k] - ft[k] * ny[k];
        fy += fn[k] * ny[k] + ft[k] * nx[k];
        tq -= ft[k] * (r - 0.5 * ov[k]);
      } else {
        fx += fn[k] * nx[k];
        fy += fn[k] * ny[k];
      }
    }
    p.fx[q] = fx;
    p.fy[q] = fy;
    p.torque[q] = tq;
    if constexpr (Kick)
      half_kick(p, q, h, Rotation);
  }
}

template <bool Frictional>
void gather_kick(const ForceAccumulateParams& prm, const ContactStore& c, ParticleStore& p,
                 double h, std::size_t b, std::size_t e) {
  if (!prm.kick)
    gather<Frictional, false, false>(c, p, h, b, e);
  else if (prm.rotation)
    gather<Frictional, true, true>(c, p, h, b, e);
  else
    gather<Frictional, true, false>(c, p, h, b, e);
}

// The same sums from the contact pass's records through the gather table (kern::
// force_gather_pass): f = (fn nx - ft ny, fn ny + ft nx) and l f_t formed in the pass with
// these operations, added per particle in the same order, so the same bits.
kern::GatherColumns gather_columns(const ForceAccumulateParams& prm, const ContactStore& c,
                                   ParticleStore& p, double h) {
  kern::GatherColumns g;
  g.group_first = c.gather_first.data();
  g.entries = c.gather.data();
  g.pair_force = c.pair_force.data();
  g.frictional = prm.frictional;
  g.fx = p.fx.data();
  g.fy = p.fy.data();
  g.torque = p.torque.data();
  if (prm.kick) {
    g.h = h;
    g.vx = p.vx.data();
    g.vy = p.vy.data();
    g.inv_mass = p.inv_mass.data();
    if (prm.rotation) {
      g.omega = p.omega.data();
      g.inv_inertia = p.inv_inertia.data();
    }
  }
  return g;
}

} // namespace

void force_accumulate(const ForceAccumulateParams& prm, World& w) {
  ParticleStore& p = w.particles;
  const ContactStore& c = w.contacts;
  if (c.slot_first.size() != p.size() + 1 ||
      c.incident_first.size() != p.size() + 1) { // no pair list yet: no contact forces
    std::fill(p.fx.begin(), p.fx.end(), 0.0);
    std::fill(p.fy.begin(), p.fy.end(), 0.0);
    std::fill(p.torque.begin(), p.torque.end(), 0.0);
    return; // with zero forces the kick leaves every velocity as it is
  }
  const double h = 0.5 * w.dt;
  // fx -= a is fx += (-1) * a exactly, so these are the sums s (f_n n + f_t t), s = -1 for
  // the slots where the particle is j, in the same order as a single signed loop.
  constexpr std::size_t G = kern::gather_lanes;
  const bool records = prm.pair_forces &&
                       c.pair_force.size() == kern::pair_force_stride * (c.size() + 1) &&
                       c.gather_first.size() == (p.size() + G - 1) / G + 1;
  KineticPartials* ke = prm.kick ? prm.kinetic : nullptr;
  if (ke)
    ke->blocks.resize(block_count(p.size()));
  const kern::GatherColumns g = gather_columns(prm, c, p, h);
  parallel_blocks(p.size(), [&](std::size_t b, std::size_t e) {
    if (records)
      kern::run_force_gather_pass(g, b, e);
    else if (prm.frictional)
      gather_kick<true>(prm, c, p, h, b, e);
    else
      gather_kick<false>(prm, c, p, h, b, e);
    if (ke) // the block's final velocities, still in cache
      kinetic_block(w, prm.frictional, ke->blocks, b, e);
  });
  if (ke)
    ke->fresh = true;
}

} // namespace av::sys
