#include "engine/stores.hpp"

namespace av {

void ParticleStore::resize(std::size_t n) {
  for (auto* c : {&x, &y, &vx, &vy, &omega, &fx, &fy, &torque, &radius, &inv_mass, &inv_inertia})
    c->resize(n, 0.0);
  species.resize(n, 0);
  tag.resize(n, 0);
}

void ContactStore::resize(std::size_t n) {
  i.resize(n);
  j.resize(n);
  shift_x.resize(n);
  shift_y.resize(n);
  for (auto* c : {&nx, &ny, &overlap, &dist, &vn, &vt, &xi_t, &fn, &ft})
    c->resize(n, 0.0);
  sliding.resize(n, 0);
}

} // namespace av
