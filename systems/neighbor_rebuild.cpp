#include "systems/neighbor_rebuild.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/blow_up.hpp"
#include "engine/parallel.hpp"

namespace av::sys {
namespace {

struct MaxD2 {
  double v = 0;
  MaxD2& operator+=(const MaxD2& o) {
    v = std::max(v, o.v);
    return *this;
  }
};

// Key of a pair for carrying history across rebuilds.
struct OldContact {
  std::uint32_t i, j;
  double xi;
};

} // namespace

void neighbor_configure(World& w, double skin) {
  double rmax = 0;
  for (double r : w.particles.radius)
    rmax = std::max(rmax, r);
  w.neighbor.range = 2.0 * rmax;
  w.neighbor.skin = skin;
  w.neighbor.valid = false;
}

bool neighbor_needs_rebuild(const World& w) {
  const NeighborState& ns = w.neighbor;
  if (!ns.valid || ns.x_ref.size() != w.particles.size())
    return true;
  const ParticleStore& p = w.particles;
  const double dg = w.box.strain - ns.strain_ref;
  const MaxD2 m = deterministic_reduce<MaxD2>(p.size(), [&](std::size_t b, std::size_t e) {
    MaxD2 r;
    for (std::size_t k = b; k < e; ++k) {
      const double dx = p.x[k] - ns.x_ref[k] - dg * p.y[k];
      const double dy = p.y[k] - ns.y_ref[k];
      r.v = std::max(r.v, dx * dx + dy * dy);
    }
    return r;
  });
  return 2.0 * std::sqrt(m.v) + std::abs(dg) * ns.range > ns.skin;
}

void neighbor_rebuild(World& w) {
  ParticleStore& p = w.particles;
  ContactStore& c = w.contacts;
  Box& box = w.box;
  NeighborState& ns = w.neighbor;
  const std::size_t n = p.size();
  const double L = box.length;

  // Remember touching pairs (history) before the list changes.
  std::vector<OldContact> old;
  for (std::size_t k = 0; k < c.size(); ++k)
    if (c.xi_t[k] != 0.0 || c.overlap[k] > 0.0)
      old.push_back({c.i[k], c.j[k], c.xi_t[k]});

  for (std::size_t k = 0; k < n; ++k)
    if (!std::isfinite(p.x[k]) || !std::isfinite(p.y[k]))
      throw BlowUp("particle " + std::to_string(k) + " has a non-finite position", box.step);
  box.offset -= std::floor(box.offset / L) * L;
  for (std::size_t k = 0; k < n; ++k)
    box.wrap(p.x[k], p.y[k]);

  const double cut_max = ns.range + ns.skin;
  const int nc = static_cast<int>(std::floor(L / cut_max));
  const double half = 0.5 * L;

  std::vector<std::uint32_t> pi, pj;
  std::vector<double> psx, psy;
  pi.reserve(4 * n);
  pj.reserve(4 * n);
  psx.reserve(4 * n);
  psy.reserve(4 * n);
  // Candidate (i, j) with j's y image sy: r_ij = r_i - r_j + (sx + sy*offset, sy*L).
  auto consider = [&](std::uint32_t i, std::uint32_t j, double sy) {
    double dx = p.x[i] - p.x[j] + sy * box.offset;
    const double dy = p.y[i] - p.y[j] + sy * L;
    const double sx = -std::round(dx / L) * L;
    dx += sx;
    const double cut = p.radius[i] + p.radius[j] + ns.skin;
    if (dx * dx + dy * dy < cut * cut) {
      pi.push_back(i);
      pj.push_back(j);
      psx.push_back(sx);
      psy.push_back(sy);
    }
  };

  if (nc < 3) {
    for (std::uint32_t i = 0; i < n; ++i)
      for (std::uint32_t j = i + 1; j < n; ++j) {
        const double dy = p.y[i] - p.y[j];
        consider(i, j, -std::round(dy / L));
      }
  } else {
    const double cw = L / nc;
    // Counting sort of particles into cells.
    std::vector<std::uint32_t> cell_of(n), start(static_cast<std::size_t>(nc) * nc + 1, 0),
        members(n);
    auto cell_index = [&](double v) {
      int q = static_cast<int>(std::floor((v + half) / cw));
      return std::clamp(q, 0, nc - 1);
    };
    for (std::size_t k = 0; k < n; ++k) {
      cell_of[k] = static_cast<std::uint32_t>(cell_index(p.y[k]) * nc + cell_index(p.x[k]));
      ++start[cell_of[k] + 1];
    }
    for (std::size_t q = 0; q < start.size() - 1; ++q)
      start[q + 1] += start[q];
    {
      std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
      for (std::uint32_t k = 0; k < n; ++k)
        members[fill[cell_of[k]]++] = k;
    }
    std::vector<std::uint32_t> cand;
    for (std::uint32_t i = 0; i < n; ++i) {
      const int cy = static_cast<int>(cell_of[i]) / nc;
      cand.clear();
      for (int dyc = -1; dyc <= 1; ++dyc) {
        int row = cy + dyc;
        double sy = 0;
        if (row < 0) {
          row += nc;
          sy = 1; // j seen one box below: its image is at (x_j - offset, y_j - L)
        } else if (row >= nc) {
          row -= nc;
          sy = -1;
        }
        // x window of j's image: x_j - sy*offset within cut_max of x_i.
        const double xc = p.x[i] + sy * box.offset;
        const int lo = static_cast<int>(std::floor((xc - cut_max + half) / cw));
        const int hi = static_cast<int>(std::floor((xc + cut_max + half) / cw));
        for (int q = lo; q <= hi; ++q) {
          const int col = ((q % nc) + nc) % nc;
          const std::uint32_t cell = static_cast<std::uint32_t>(row * nc + col);
          for (std::uint32_t s = start[cell]; s < start[cell + 1]; ++s) {
            const std::uint32_t j = members[s];
            if (j > i)
              consider(i, j, sy);
          }
        }
      }
    }
  }

  // Sort pairs by (i, j) so histories can be found by binary search and the order is fixed.
  const std::size_t m = pi.size();
  std::vector<std::uint32_t> order(m);
  for (std::size_t k = 0; k < m; ++k)
    order[k] = static_cast<std::uint32_t>(k);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return pi[a] != pi[b] ? pi[a] < pi[b] : pj[a] < pj[b];
  });
  c.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    c.i[k] = pi[order[k]];
    c.j[k] = pj[order[k]];
    c.shift_x[k] = psx[order[k]];
    c.shift_y[k] = psy[order[k]];
    c.xi_t[k] = 0.0;
    c.overlap[k] = 0.0;
    c.fn[k] = c.ft[k] = 0.0;
    c.sliding[k] = 0;
  }
  for (const OldContact& o : old) {
    auto lo = std::lower_bound(c.i.begin(), c.i.end(), o.i);
    auto hi = std::upper_bound(lo, c.i.end(), o.i);
    auto it = std::lower_bound(c.j.begin() + (lo - c.i.begin()), c.j.begin() + (hi - c.i.begin()),
                               o.j);
    const std::size_t k = static_cast<std::size_t>(it - c.j.begin());
    if (it == c.j.begin() + (hi - c.i.begin()) || c.j[k] != o.j)
      throw BlowUp("a touching pair moved apart by more than the skin within one step "
                   "(time step too large, or the state is blowing up)",
                   box.step);
    c.xi_t[k] = o.xi;
  }

  // Per-particle incidence in slot order.
  c.first.assign(n + 1, 0);
  for (std::size_t k = 0; k < m; ++k) {
    ++c.first[c.i[k] + 1];
    ++c.first[c.j[k] + 1];
  }
  for (std::size_t q = 0; q < n; ++q)
    c.first[q + 1] += c.first[q];
  c.incident.resize(2 * m);
  {
    std::vector<std::uint32_t> fill(c.first.begin(), c.first.end() - 1);
    for (std::uint32_t k = 0; k < m; ++k) {
      c.incident[fill[c.i[k]]++] = 2 * k;
      c.incident[fill[c.j[k]]++] = 2 * k + 1;
    }
  }

  ns.x_ref.assign(p.x.begin(), p.x.end());
  ns.y_ref.assign(p.y.begin(), p.y.end());
  ns.strain_ref = box.strain;
  ns.offset_ref = box.offset;
  ns.valid = true;
  ++ns.rebuilds;
}

bool neighbor_update(World& w) {
  if (!neighbor_needs_rebuild(w))
    return false;
  neighbor_rebuild(w);
  return true;
}

} // namespace av::sys
