#include "systems/stress.hpp"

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

} // namespace

void stress(const StressParams& prm, World& w) {
  const ContactStore& c = w.contacts;
  const ParticleStore& p = w.particles;
  const Sums s = deterministic_reduce<Sums>(c.size(), [&](std::size_t b, std::size_t e) {
    Sums r;
    for (std::size_t k = b; k < e; ++k) {
      if (!(c.overlap[k] > 0.0))
        continue;
      const double nx = c.nx[k], ny = c.ny[k], d = c.dist[k], fn = c.fn[k];
      const double ft = prm.frictional ? c.ft[k] : 0.0;
      // f = fn n + ft t, t = (-ny, nx); r = d n.
      const double fx = fn * nx - ft * ny, fy = fn * ny + ft * nx;
      r.sxx += fx * d * nx;
      r.sxy += fx * d * ny;
      r.syx += fy * d * nx;
      r.syy += fy * d * ny;
      r.sn += fn * d * nx * ny;                       // (n_x r_y + n_y r_x)/2 = d nx ny
      r.st += ft * d * 0.5 * (nx * nx - ny * ny);     // (t_x r_y + t_y r_x)/2
      ++r.contacts;
      r.sliding += c.sliding[k];
    }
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
  o.kinetic_energy =
      deterministic_reduce<Energy>(p.size(), [&](std::size_t b, std::size_t e) {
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
