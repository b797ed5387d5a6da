#include "engine/stores.hpp"

namespace av {

void ParticleStore::resize(std::size_t n) {
  for (auto* c : {&x, &y, &vx, &vy, &omega, &fx, &fy, &torque, &radius, &inv_mass, &inv_inertia})
    c->resize(n, 0.0);
  species.resize(n, 0);
  tag.resize(n, 0);
}

std::size_t ParticleStore::bytes() const {
  std::size_t b = bytes_of(species) + bytes_of(tag);
  for (const auto* c :
       {&x, &y, &vx, &vy, &omega, &fx, &fy, &torque, &radius, &inv_mass, &inv_inertia})
    b += bytes_of(*c);
  return b;
}

void ContactStore::resize(std::size_t n) {
  resize_column(i, n);
  resize_column(j, n);
  resize_column(image_x, n);
  resize_column(image_y, n);
  for (auto* c : {&overlap, &xi_t, &fn, &ft})
    resize_column(*c, n);
  for (auto* c : {&nx, &ny, &dist, &vn, &vt})
    if (!c->empty())
      resize_column(*c, n);
  resize_column(sliding, n);
}

std::size_t ContactStore::bytes() const {
  std::size_t b = bytes_of(i) + bytes_of(j) + bytes_of(image_x) + bytes_of(image_y) +
                  bytes_of(sliding) + bytes_of(slot_first) + bytes_of(incident_first) +
                  bytes_of(incident) + bytes_of(records) + bytes_of(pair_force);
  for (const auto* c : {&nx, &ny, &overlap, &dist, &vn, &vt, &xi_t, &fn, &ft})
    b += bytes_of(*c);
  return b;
}

} // namespace av
