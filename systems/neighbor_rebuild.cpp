#include "systems/neighbor_rebuild.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/blow_up.hpp"
#include "engine/parallel.hpp"

namespace av::sys {
namespace {

// Key of a pair for carrying history across rebuilds.
struct OldContact {
  std::uint32_t i, j;
  double xi;
};

} // namespace

void neighbor_configure(World& w, double skin, ParticleOrder order) {
  w.neighbor.reorder = order == ParticleOrder::cells;
  double rmax = 0;
  for (double r : w.particles.radius)
    rmax = std::max(rmax, r);
  w.neighbor.range = 2.0 * rmax;
  w.neighbor.skin = skin;
  w.neighbor.valid = false;
}

namespace {

// The bound of neighbor_needs_rebuild from the largest squared displacement.
bool rebuild_due(const World& w, double max2) {
  const NeighborState& ns = w.neighbor;
  if (!ns.valid || ns.x_ref.size() != w.particles.size() || max2 < 0)
    return true;
  const double dg = w.box.strain - ns.strain_ref;
  return 2.0 * std::sqrt(max2) + std::abs(dg) * ns.range > ns.skin;
}

} // namespace

bool neighbor_needs_rebuild(const World& w) {
  const NeighborState& ns = w.neighbor;
  if (!ns.valid || ns.x_ref.size() != w.particles.size())
    return true;
  const ParticleStore& p = w.particles;
  const double dg = w.box.strain - ns.strain_ref;
  const MaxValue m = deterministic_reduce<MaxValue>(p.size(), [&](std::size_t b, std::size_t e) {
    MaxValue r;
    for (std::size_t k = b; k < e; ++k)
      r.v = std::max(r.v, ns.displacement2(p.x[k], p.y[k], k, dg));
    return r;
  });
  return rebuild_due(w, m.v);
}

namespace {

/// Applies `order` (new index -> old index) to one particle column.
template <class T>
void permute(Column<T>& col, const std::vector<std::uint32_t>& order, Column<T>& scratch) {
  scratch.resize(col.size());
  for (std::size_t k = 0; k < order.size(); ++k)
    scratch[k] = col[order[k]];
  col.swap(scratch);
}

/// Re-sorts every particle column into `order`; returns old index -> new index.
std::vector<std::uint32_t> reorder_particles(ParticleStore& p,
                                             const std::vector<std::uint32_t>& order) {
  Column<double> sd;
  for (auto* c : {&p.x, &p.y, &p.vx, &p.vy, &p.omega, &p.fx, &p.fy, &p.torque, &p.radius,
                  &p.inv_mass, &p.inv_inertia})
    permute(*c, order, sd);
  Column<std::uint8_t> s8;
  permute(p.species, order, s8);
  Column<std::uint32_t> s32;
  permute(p.tag, order, s32);
  std::vector<std::uint32_t> new_of_old(order.size());
  for (std::size_t k = 0; k < order.size(); ++k)
    new_of_old[order[k]] = static_cast<std::uint32_t>(k);
  return new_of_old;
}

} // namespace

void neighbor_rebuild(World& w) {
  ParticleStore& p = w.particles;
  ContactStore& c = w.contacts;
  Box& box = w.box;
  NeighborState& ns = w.neighbor;
  const std::size_t n = p.size();
  const double L = box.length;

  // Remember touching pairs (history) before the list changes, by particle index; if the
  // particles are re-sorted below, the indices are mapped through the permutation (the pair's
  // identity is its two particles, whose tags the permutation carries along).
  std::vector<OldContact> old;
  for (std::size_t k = 0; k < c.size(); ++k)
    if (c.xi_t[k] != 0.0 || c.overlap[k] > 0.0)
      old.push_back({c.i[k], c.j[k], c.xi_t[k]});
  const std::size_t previous_pairs = c.size();

  // Binning needs finite positions; a NaN here means the state has already blown up.
  for (std::size_t k = 0; k < n; ++k)
    if (!std::isfinite(p.x[k]) || !std::isfinite(p.y[k]))
      throw BlowUp("particle " + std::to_string(k) + " has a non-finite position", box.step);
  box.offset -= std::floor(box.offset / L) * L;
  for (std::size_t k = 0; k < n; ++k)
    box.wrap(p.x[k], p.y[k]);

  const double cut_max = ns.range + ns.skin;
  const int nc = static_cast<int>(std::floor(L / cut_max));
  const double half = 0.5 * L;

  // The new list is written straight into the store's identity columns (their capacity is
  // reused from one rebuild to the next).
  c.i.clear();
  c.j.clear();
  c.shift_x.clear();
  c.shift_y.clear();
  const std::size_t expect = previous_pairs ? previous_pairs + previous_pairs / 32 : 3 * n;
  if (c.i.capacity() < expect) {
    c.i.reserve(expect);
    c.j.reserve(expect);
    c.shift_x.reserve(expect);
    c.shift_y.reserve(expect);
  }
  // Candidate (i, j) with j's y image sy: r_ij = r_i - r_j + (sx + sy*offset, sy*L).
  struct Pairs {
    std::vector<std::uint32_t> i, j;
    std::vector<double> sx, sy;
  };
  auto consider = [&](Pairs& out, std::uint32_t i, std::uint32_t j, double sy) {
    double dx = p.x[i] - p.x[j] + sy * box.offset;
    const double dy = p.y[i] - p.y[j] + sy * L;
    const double sx = -std::round(dx / L) * L;
    dx += sx;
    const double cut = p.radius[i] + p.radius[j] + ns.skin;
    if (dx * dx + dy * dy < cut * cut) {
      out.i.push_back(i);
      out.j.push_back(j);
      out.sx.push_back(sx);
      out.sy.push_back(sy);
    }
  };
  auto append = [&](const Pairs& b) {
    c.i.insert(c.i.end(), b.i.begin(), b.i.end());
    c.j.insert(c.j.end(), b.j.begin(), b.j.end());
    c.shift_x.insert(c.shift_x.end(), b.sx.begin(), b.sx.end());
    c.shift_y.insert(c.shift_y.end(), b.sy.begin(), b.sy.end());
  };

  std::vector<std::uint32_t> new_of_old; // empty: particles keep their indices
  if (nc < 3) {
    Pairs all;
    for (std::uint32_t i = 0; i < n; ++i)
      for (std::uint32_t j = i + 1; j < n; ++j) {
        const double dy = p.y[i] - p.y[j];
        consider(all, i, j, -std::round(dy / L));
      }
    append(all);
  } else {
    const double cw = L / nc;
    // Counting sort of particles into cells (row-major).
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
    if (ns.reorder) {
      // Cell order: particles of a cell, and of neighbouring cells in a row, are neighbours in
      // memory, so the pair passes' gathers hit the same few cache lines.
      new_of_old = reorder_particles(p, members);
      std::vector<std::uint32_t> cell_new(n);
      for (std::size_t q = 0; q + 1 < start.size(); ++q)
        for (std::uint32_t s = start[q]; s < start[q + 1]; ++s) {
          cell_new[s] = static_cast<std::uint32_t>(q);
          members[s] = s;
        }
      cell_of.swap(cell_new);
    }
    // The search is independent per particle i: blocks of i run in parallel, each into its
    // own list, and the lists are joined in block order (the same list for any thread count).
    const std::size_t nblocks = (n + block_size - 1) / block_size;
    std::vector<Pairs> found(nblocks);
    parallel_blocks(n, [&](std::size_t bb, std::size_t be) {
      Pairs& out = found[bb / block_size];
      out.i.reserve((be - bb) * (previous_pairs ? previous_pairs / n + 1 : 3));
      for (std::uint32_t i = static_cast<std::uint32_t>(bb); i < be; ++i) {
        const int cy = static_cast<int>(cell_of[i]) / nc;
        const std::size_t group = out.i.size();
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
                consider(out, i, j, sy);
            }
          }
        }
        // Sort i's pairs by j (insertion sort: a handful each), so the list is ordered by
        // (i, j) and histories are found by search.
        for (std::size_t a = group + 1; a < out.i.size(); ++a)
          for (std::size_t b = a; b > group && out.j[b - 1] > out.j[b]; --b) {
            std::swap(out.j[b - 1], out.j[b]);
            std::swap(out.sx[b - 1], out.sx[b]);
            std::swap(out.sy[b - 1], out.sy[b]);
          }
      }
    });
    for (const Pairs& f : found)
      append(f);
  }

  const std::size_t m = c.i.size();
  c.resize(m);
  std::fill(c.xi_t.begin(), c.xi_t.end(), 0.0);
  std::fill(c.overlap.begin(), c.overlap.end(), 0.0);
  std::fill(c.fn.begin(), c.fn.end(), 0.0);
  std::fill(c.ft.begin(), c.ft.end(), 0.0);
  std::fill(c.sliding.begin(), c.sliding.end(), std::uint8_t{0});

  // Per-particle start of its (i, .) slots, for the history search and the force gather; the
  // incidence is the old list's until it is rebuilt below.
  c.slot_first.assign(n + 1, 0);
  for (std::size_t k = 0; k < m; ++k)
    ++c.slot_first[c.i[k] + 1];
  for (std::size_t q = 0; q < n; ++q)
    c.slot_first[q + 1] += c.slot_first[q];
  c.incident_first.clear();
  for (OldContact o : old) {
    if (!new_of_old.empty()) {
      o.i = new_of_old[o.i];
      o.j = new_of_old[o.j];
      if (o.i > o.j) // the history is symmetric: xi_t along t = (-n_y, n_x) keeps its value
        std::swap(o.i, o.j);
    }
    const auto lo = c.j.begin() + c.slot_first[o.i], hi = c.j.begin() + c.slot_first[o.i + 1];
    const auto it = std::lower_bound(lo, hi, o.j);
    if (it == hi || *it != o.j)
      throw BlowUp("a touching pair moved apart by more than the skin within one step "
                   "(time step too large, or the state is blowing up)",
                   box.step);
    c.xi_t[static_cast<std::size_t>(it - c.j.begin())] = o.xi;
  }

  // Incidence: the offsets of each particle's j slots (incident_first) and the slots, ascending,
  // in `incident`.
  c.incident_first.assign(n + 1, 0);
  for (std::size_t k = 0; k < m; ++k)
    ++c.incident_first[c.j[k] + 1];
  for (std::size_t q = 0; q < n; ++q)
    c.incident_first[q + 1] += c.incident_first[q];
  resize_column(c.incident, m);
  {
    std::vector<std::uint32_t> fill(c.incident_first.begin(), c.incident_first.end() - 1);
    for (std::uint32_t k = 0; k < m; ++k)
      c.incident[fill[c.j[k]]++] = k;
  }

  ns.x_ref.assign(p.x.begin(), p.x.end());
  ns.y_ref.assign(p.y.begin(), p.y.end());
  ns.strain_ref = box.strain;
  ns.offset_ref = box.offset;
  ns.valid = true;
  ++ns.rebuilds;
}

bool neighbor_update(World& w, double max_displacement2) {
  if (!rebuild_due(w, max_displacement2))
    return false;
  neighbor_rebuild(w);
  return true;
}

bool neighbor_update(World& w) {
  if (!neighbor_needs_rebuild(w))
    return false;
  neighbor_rebuild(w);
  return true;
}

} // namespace av::sys
