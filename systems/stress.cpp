#include "systems/stress.hpp"

#include <vector>

#include "engine/parallel.hpp"

namespace av::sys {
namespace {

struct Sums {
  double sxx = 0, sxy = 0, syx = 0, syy = 0, sn = 0, st = 0;
  std::int64_t contacts = 0, sliding = 0;
  Sums& operator+=(const Sums& o) {
    sxx += o.sxx, sxy += o.sxy, syx += o.syx, syy += o.syy, sn += o.sn, st += o.st;
    contacts += o.contacts, sliding += o.sliding;
    return *this;
  }
};
struct Energy {
  double v = 0;
  Energy& operator+=(const Energy& o) {
    v += o.v;
    return *this;
  }
};

// A column of zeros as long as the contact store, for frictionless plans (ft is not kept).
const double* zeros_for(const ContactStore& c) {
  thread_local std::vector<double> z;
  if (z.size() < c.size())
    z.assign(c.size(), 0.0);
  return z.data();
}

} // namespace

void stress(const StressParams& prm, World& w) {
  const ContactStore& c = w.contacts;
  const ParticleStore& p = w.particles;
  const Sums s = deterministic_reduce<Sums>(c.size(), [&](std::size_t b, std::size_t e) {
    Sums r;
    // Branch-free: pairs apart carry fn = ft = 0 exactly, so they add exact zeros to the sums
    // and only the counts need the overlap test. The simd reduction reorders the additions
    // within a block (round-off only); blocks still combine in a fixed order.
    const double* ft_col = prm.frictional ? c.ft.data() : zeros_for(c);
    const double *nxc = c.nx.data(), *nyc = c.ny.data(), *dc = c.dist.data(), *fnc = c.fn.data();
    const double* ov = c.overlap.data();
    const std::uint8_t* sl = c.sliding.data();
    // Counts kept in doubles (exact below 2^53) so the whole loop vectorizes.
    double sxx = 0, sxy = 0, syx = 0, syy = 0, sn = 0, st = 0, contacts = 0, sliding = 0;
#pragma omp simd reduction(+ : sxx, sxy, syx, syy, sn, st, contacts, sliding)
    for (std::size_t k = b; k < e; ++k) {
      const double nx = nxc[k], ny = nyc[k], d = dc[k], fn = fnc[k], ft = ft_col[k];
      // f = fn n + ft t, t = (-ny, nx); r = d n.
      const double fx = fn * nx - ft * ny, fy = fn * ny + ft * nx;
      sxx += fx * d * nx;
      sxy += fx * d * ny;
      syx += fy * d * nx;
      syy += fy * d * ny;
      sn += fn * d * nx * ny;                   // (n_x r_y + n_y r_x)/2 = d nx ny
      st += ft * d * 0.5 * (nx * nx - ny * ny); // (t_x r_y + t_y r_x)/2
      contacts += ov[k] > 0.0 ? 1.0 : 0.0;
      sliding += static_cast<double>(sl[k]);
    }
    r.sxx = sxx, r.sxy = sxy, r.syx = syx, r.syy = syy, r.sn = sn, r.st = st;
    r.contacts = static_cast<std::int64_t>(contacts);
    r.sliding = static_cast<std::int64_t>(sliding);
    return r;
  });
  const double a = -1.0 / (w.box.length * w.box.length);
  Observables& o = w.obs;
  o.sxx = a * s.sxx;
  o.sxy = a * s.sxy;
  o.syx = a * s.syx;
  o.syy = a * s.syy;
  o.sigma = 0.5 * (o.sxy + o.syx);
  o.sigma_n = a * s.sn;
  o.sigma_t = prm.frictional ? a * s.st : 0.0;
  o.pressure = -0.5 * (o.sxx + o.syy);
  o.contacts = s.contacts;
  o.sliding = s.sliding;
  o.kinetic_energy = deterministic_reduce<Energy>(p.size(), [&](std::size_t b, std::size_t e) {
                       Energy r;
                       for (std::size_t k = b; k < e; ++k) {
                         r.v += 0.5 * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]) / p.inv_mass[k];
                         if (prm.frictional)
                           r.v += 0.5 * p.omega[k] * p.omega[k] / p.inv_inertia[k];
                       }
                       return r;
                     }).v;
  o.at_step = w.box.step;
}

} // namespace av::sys
