#include "systems/force_accumulate.hpp"

#include <algorithm>
#include <stdexcept>

#include "engine/parallel.hpp"
#include "kernels/contact_kernels.hpp"
#include "systems/contact_force.hpp"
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

// One particle's sums from the pass's records: f = (fn nx - ft ny, fn ny + ft nx) and l f_t
// formed there with these operations, so each += and -= adds the same values in the same order.
struct RecordSums {
  double fx = 0, fy = 0, tq = 0;
  template <bool Frictional> void sub_j(const double* f) { // a slot where the particle is j
    fx -= f[kern::pair_force::fx];
    fy -= f[kern::pair_force::fy];
    if constexpr (Frictional)
      tq -= f[kern::pair_force::torque_j];
  }
  template <bool Frictional> void add_own(const double* f) { // a slot where it is i
    fx += f[kern::pair_force::fx];
    fy += f[kern::pair_force::fy];
    if constexpr (Frictional)
      tq -= f[kern::pair_force::torque_i];
  }
  // Stores them as particle q's and, with Kick, integrate_second_half's update of q from them.
  template <bool Kick, bool Rotation> void finish(ParticleStore& p, std::size_t q, double h) const {
    p.fx[q] = fx;
    p.fy[q] = fy;
    p.torque[q] = tq;
    // half_kick's operations, on the sums still in registers: half_kick itself reloads p.fx[q]
    // just stored, which cost force_accumulate 6.0 - 6.6 -> 6.8 - 7.3 ns per particle-step on
    // one thread and 4.0 - 4.2 -> 4.7 - 5.4 on two (5 interleaved runs each, N = 8192, mu = 0.1).
    if constexpr (Kick) {
      p.vx[q] += h * fx * p.inv_mass[q];
      p.vy[q] += h * fy * p.inv_mass[q];
      if constexpr (Rotation)
        p.omega[q] += h * tq * p.inv_inertia[q];
    }
  }
};

// The records' sums two particles at a time: q's and q + 1's slots side by side for as many as
// both have, then the rest of the longer list, so each particle still adds its own slots in
// order (the same bits) while two independent chains of additions overlap instead of one.
template <bool Frictional, bool Kick, bool Rotation>
void gather_records(const ContactStore& c, ParticleStore& p, double h, std::size_t b,
                    std::size_t e) {
  constexpr std::size_t W = kern::pair_force_stride;
  const std::uint32_t* own = c.slot_first.data();
  const std::uint32_t* jfirst = c.incident_first.data();
  const std::uint32_t* inc = c.incident.data();
  const double* rec = c.pair_force.data();
  std::size_t q = b;
  for (; q + 2 <= e; q += 2) {
    RecordSums a, z; // particles q and q + 1
    const std::uint32_t ja = jfirst[q], jz = jfirst[q + 1], jend = jfirst[q + 2];
    const std::uint32_t nj = std::min(jz - ja, jend - jz);
    for (std::uint32_t s = 0; s < nj; ++s) {
      a.sub_j<Frictional>(rec + W * inc[ja + s]);
      z.sub_j<Frictional>(rec + W * inc[jz + s]);
    }
    for (std::uint32_t s = ja + nj; s < jz; ++s)
      a.sub_j<Frictional>(rec + W * inc[s]);
    for (std::uint32_t s = jz + nj; s < jend; ++s)
      z.sub_j<Frictional>(rec + W * inc[s]);
    const std::uint32_t ka = own[q], kz = own[q + 1], kend = own[q + 2];
    const std::uint32_t nk = std::min(kz - ka, kend - kz);
    for (std::uint32_t s = 0; s < nk; ++s) {
      a.add_own<Frictional>(rec + W * (ka + s));
      z.add_own<Frictional>(rec + W * (kz + s));
    }
    for (std::uint32_t k = ka + nk; k < kz; ++k)
      a.add_own<Frictional>(rec + W * k);
    for (std::uint32_t k = kz + nk; k < kend; ++k)
      z.add_own<Frictional>(rec + W * k);
    a.finish<Kick, Rotation>(p, q, h);
    z.finish<Kick, Rotation>(p, q + 1, h);
  }
  for (; q < e; ++q) {
    RecordSums a;
    for (std::uint32_t s = jfirst[q]; s < jfirst[q + 1]; ++s)
      a.sub_j<Frictional>(rec + W * inc[s]);
    for (std::uint32_t k = own[q]; k < own[q + 1]; ++k)
      a.add_own<Frictional>(rec + W * k);
    a.finish<Kick, Rotation>(p, q, h);
  }
}

template <bool Frictional, bool Records, bool Kick, bool Rotation>
void gather_from(const ContactStore& c, ParticleStore& p, double h, std::size_t b, std::size_t e) {
  if constexpr (Records)
    gather_records<Frictional, Kick, Rotation>(c, p, h, b, e);
  else
    gather<Frictional, Kick, Rotation>(c, p, h, b, e);
}

template <bool Frictional, bool Records>
void gather_kick(const ForceAccumulateParams& prm, const ContactStore& c, ParticleStore& p,
                 double h, std::size_t b, std::size_t e) {
  if (!prm.kick)
    gather_from<Frictional, Records, false, false>(c, p, h, b, e);
  else if (prm.rotation)
    gather_from<Frictional, Records, true, true>(c, p, h, b, e);
  else
    gather_from<Frictional, Records, true, false>(c, p, h, b, e);
}

void gather_block(const ForceAccumulateParams& prm, const ContactStore& c, ParticleStore& p,
                  double h, bool records, std::size_t b, std::size_t e) {
  if (prm.frictional)
    records ? gather_kick<true, true>(prm, c, p, h, b, e)
            : gather_kick<true, false>(prm, c, p, h, b, e);
  else
    records ? gather_kick<false, true>(prm, c, p, h, b, e)
            : gather_kick<false, false>(prm, c, p, h, b, e);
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
  const bool records = prm.pair_forces && c.pair_force.size() == kern::pair_force_stride * c.size();
  // The gather over the columns reads n: the contact pass stores it unless its forces went to
  // pair_force records (contact_force), which this gather was then asked not to read.
  if (!records && !geometry_stored(c))
    throw std::logic_error("force_accumulate: the contact pass left pair_force records, not nx, "
                           "ny, dist; gather with pair_forces set (as the plan does)");
  KineticPartials* ke = prm.kick ? prm.kinetic : nullptr;
  if (ke)
    ke->blocks.resize(block_count(p.size()));
  parallel_blocks(p.size(), [&](std::size_t b, std::size_t e) {
    gather_block(prm, c, p, h, records, b, e);
    if (ke) // the block's final velocities, still in cache
      kinetic_block(w, prm.frictional, ke->blocks, b, e);
  });
  if (ke)
    ke->fresh = true;
}

} // namespace av::sys
