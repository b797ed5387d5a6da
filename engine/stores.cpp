#include "engine/stores.hpp"

#include <algorithm>

#include "kernels/contact_kernels.hpp"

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
  for (auto* c : {&shift_x, &shift_y, &nx, &ny, &overlap, &dist, &xi_t, &fn, &ft})
    resize_column(*c, n);
  for (auto* c : {&vn, &vt})
    if (!c->empty())
      resize_column(*c, n);
  resize_column(sliding, n);
}

std::size_t ContactStore::bytes() const {
  std::size_t b = bytes_of(i) + bytes_of(j) + bytes_of(sliding) + bytes_of(slot_first) +
                  bytes_of(incident_first) + bytes_of(incident) + bytes_of(gather_first) +
                  bytes_of(gather) + bytes_of(records) + bytes_of(pair_force);
  for (const auto* c : {&shift_x, &shift_y, &nx, &ny, &overlap, &dist, &vn, &vt, &xi_t, &fn, &ft})
    b += bytes_of(*c);
  return b;
}

void build_gather_table(ContactStore& c, std::size_t n) {
  constexpr std::size_t G = kern::gather_lanes;
  if (c.slot_first.size() != n + 1 || c.incident_first.size() != n + 1) {
    c.gather_first.clear();
    c.gather.clear();
    return;
  }
  const std::size_t groups = (n + G - 1) / G;
  auto slots_of = [&](std::size_t p) {
    return (c.incident_first[p + 1] - c.incident_first[p]) +
           (c.slot_first[p + 1] - c.slot_first[p]);
  };
  resize_column(c.gather_first, groups + 1);
  c.gather_first[0] = 0;
  for (std::size_t g = 0; g < groups; ++g) {
    std::size_t rows = 0;
    for (std::size_t p = g * G; p < std::min(n, (g + 1) * G); ++p)
      rows = std::max<std::size_t>(rows, slots_of(p));
    c.gather_first[g + 1] = static_cast<std::uint32_t>(c.gather_first[g] + rows);
  }
  const std::uint32_t padding = kern::gather_entry(static_cast<std::uint32_t>(c.size()), true);
  resize_column(c.gather, std::size_t{c.gather_first[groups]} * G);
  std::fill(c.gather.begin(), c.gather.end(), padding);
  for (std::size_t p = 0; p < n; ++p) {
    std::uint32_t* col = c.gather.data() + std::size_t{c.gather_first[p / G]} * G + p % G;
    for (std::uint32_t e = c.incident_first[p]; e < c.incident_first[p + 1]; ++e, col += G)
      *col = kern::gather_entry(c.incident[e], true);
    for (std::uint32_t s = c.slot_first[p]; s < c.slot_first[p + 1]; ++s, col += G)
      *col = kern::gather_entry(s, false);
  }
}

} // namespace av
