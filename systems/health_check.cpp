#include "systems/health_check.hpp"

#include <cmath>
#include <sstream>

#include "engine/parallel.hpp"

namespace av::sys {
namespace {

struct Worst {
  double overlap = 0, jump = 0;
  std::int64_t non_finite = 0;
  Worst& operator+=(const Worst& o) {
    overlap = std::max(overlap, o.overlap);
    jump = std::max(jump, o.jump);
    non_finite += o.non_finite;
    return *this;
  }
};

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

} // namespace

void health_check(const HealthParams& prm, const World& w, LastGood& good) {
  const ParticleStore& p = w.particles;
  const ContactStore& c = w.contacts;
  const Worst wp = deterministic_reduce<Worst>(p.size(), [&](std::size_t b, std::size_t e) {
    Worst r;
    for (std::size_t k = b; k < e; ++k) {
      const bool finite = std::isfinite(p.x[k]) && std::isfinite(p.y[k]) &&
                          std::isfinite(p.vx[k]) && std::isfinite(p.vy[k]) &&
                          std::isfinite(p.omega[k]);
      r.non_finite += !finite;
      const double v = std::sqrt(p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]);
      r.jump = std::max(r.jump, v * w.dt / (2.0 * p.radius[k]));
    }
    return r;
  });
  if (wp.non_finite > 0)
    throw BlowUp(std::to_string(wp.non_finite) +
                     " particles with non-finite position or velocity (time step too large?)",
                 w.box.step);
  if (wp.jump > prm.max_jump)
    throw BlowUp("a particle moves " + fmt(wp.jump) +
                     " of its diameter per step (time step too large for the contact stiffness)",
                 w.box.step);
  const Worst wc = deterministic_reduce<Worst>(c.size(), [&](std::size_t b, std::size_t e) {
    Worst r;
    for (std::size_t k = b; k < e; ++k) {
      if (!std::isfinite(c.fn[k]) || !std::isfinite(c.ft[k]))
        ++r.non_finite;
      if (c.overlap[k] > 0)
        r.overlap = std::max(r.overlap,
                             c.overlap[k] / (2.0 * std::min(p.radius[c.i[k]], p.radius[c.j[k]])));
    }
    return r;
  });
  if (wc.non_finite > 0)
    throw BlowUp(std::to_string(wc.non_finite) + " contacts with non-finite forces", w.box.step);
  if (wc.overlap > prm.max_overlap)
    throw BlowUp("overlap of " + fmt(wc.overlap) +
                     " diameters: disks are passing through each other (time step or driving "
                     "too strong for the contact stiffness)",
                 w.box.step);
  good.particles = p;
  good.box = w.box;
  good.valid = true;
}

} // namespace av::sys
