#include "systems/neighbor_rebuild.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "engine/blow_up.hpp"
#include "engine/parallel.hpp"

namespace av::sys {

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

// ---- the rebuild's steps, in the order neighbor_rebuild runs them ------------------------

/// A pair whose tangential history must survive the rebuild, by particle index.
struct OldContact {
  std::uint32_t i, j;
  double xi;
};

/// The pairs that touch or carry a history, one list per block of slots (in slot order).
using OldContacts = std::vector<std::vector<OldContact>>;

/// Reads the pair list (i, j), history (xi_t) and geometry (overlap); returns the pairs that
/// touch or carry a history, before the list changes: the blocks of slots in parallel, each
/// into its own list (a single list grown by doubling was copied some twenty times at N = 2^20,
/// a quarter of the rebuild there besides the pair search).
OldContacts capture_histories(const ContactStore& c) {
  OldContacts old(block_count(c.size()));
  parallel_blocks(c.size(), [&](std::size_t b, std::size_t e) {
    std::vector<OldContact>& out = old[b / block_size];
    out.reserve(e - b);
    for (std::size_t k = b; k < e; ++k)
      if (c.xi_t[k] != 0.0 || c.overlap[k] > 0.0)
        out.push_back({c.i[k], c.j[k], c.xi_t[k]});
  });
  return old;
}

/// The first particle (lowest index) with a non-finite position, as a reduction partial.
struct FirstBad {
  std::size_t k = std::numeric_limits<std::size_t>::max();
  FirstBad& operator+=(const FirstBad& o) {
    k = std::min(k, o.k);
    return *this;
  }
};

/// Reads and writes positions (wrapped into the primary box) and box (the Lees-Edwards offset
/// reduced modulo L). Binning needs finite positions: throws BlowUp on a non-finite one (the
/// lowest index, whatever the threads), which means the state has already blown up.
void wrap_into_box(ParticleStore& p, Box& box) {
  const std::size_t n = p.size();
  const double L = box.length;
  const FirstBad bad = deterministic_reduce<FirstBad>(n, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k)
      if (!std::isfinite(p.x[k]) || !std::isfinite(p.y[k]))
        return FirstBad{k};
    return FirstBad{};
  });
  if (bad.k < n)
    throw BlowUp("particle " + std::to_string(bad.k) + " has a non-finite position", box.step);
  box.offset -= std::floor(box.offset / L) * L;
  parallel_blocks(n, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k)
      box.wrap(p.x[k], p.y[k]);
  });
}

/// Writes the pair list's identity columns (i, j, image_x, image_y): empties them for the new
/// list, which is written straight into them, keeping their capacity from one rebuild to the
/// next (reserved for a 32nd more than the `previous_pairs`, or 3 a particle at first).
void start_pair_list(ContactStore& c, std::size_t previous_pairs, std::size_t n) {
  c.i.clear();
  c.j.clear();
  c.image_x.clear();
  c.image_y.clear();
  const std::size_t expect = previous_pairs ? previous_pairs + previous_pairs / 32 : 3 * n;
  if (c.i.capacity() < expect) {
    c.i.reserve(expect);
    c.j.reserve(expect);
    c.image_x.reserve(expect);
    c.image_y.reserve(expect);
  }
}

/// Candidate pairs (i, j) with j's images: r_ij = r_i - r_j + (sx L + sy offset, sy L).
struct Pairs {
  std::vector<std::uint32_t> i, j;
  std::vector<std::int8_t> sx, sy;
};

/// std::round(q) (halves away from zero, the sign of a zero kept), by comparisons for |q| < 2.5:
/// the same value without the libm call, which the build's base ISA does not inline.
inline double round_small(double q) {
  if (q >= 0)
    return q < 0.5 ? std::copysign(0.0, q) : q < 1.5 ? 1.0 : q < 2.5 ? 2.0 : std::round(q);
  return q > -0.5 ? -0.0 : q > -1.5 ? -1.0 : q > -2.5 ? -2.0 : std::round(q);
}

/// Reads positions, radii and box; appends (i, j) with j's y image sy and the nearest x image
/// to `out` when the pair is closer than r_i + r_j + skin.
inline void consider(const ParticleStore& p, const Box& box, double skin, Pairs& out,
                     std::uint32_t i, std::uint32_t j, double sy) {
  const double L = box.length;
  double dx = p.x[i] - p.x[j] + sy * box.offset;
  const double dy = p.y[i] - p.y[j] + sy * L;
  // positions are in the box at a rebuild and |offset| < L: the image is -2 ... 2 boxes away
  const double sx = -round_small(dx / L);
  dx += sx * L;
  const double cut = p.radius[i] + p.radius[j] + skin;
  if (dx * dx + dy * dy < cut * cut) {
    out.i.push_back(i);
    out.j.push_back(j);
    out.sx.push_back(static_cast<std::int8_t>(sx));
    out.sy.push_back(static_cast<std::int8_t>(sy));
  }
}

/// Writes the identity columns: appends `b` to them.
void append_pairs(ContactStore& c, const Pairs& b) {
  c.i.insert(c.i.end(), b.i.begin(), b.i.end());
  c.j.insert(c.j.end(), b.j.begin(), b.j.end());
  c.image_x.insert(c.image_x.end(), b.sx.begin(), b.sx.end());
  c.image_y.insert(c.image_y.end(), b.sy.begin(), b.sy.end());
}

/// Reads positions, radii and box; writes the identity columns with every pair i < j within
/// reach, in (i, j) order, by trying them all: the search of a box too small for a grid of 3
/// cells a side.
void search_all_pairs(const ParticleStore& p, const Box& box, double skin, ContactStore& c) {
  const std::size_t n = p.size();
  const double L = box.length;
  Pairs all;
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = i + 1; j < n; ++j) {
      const double dy = p.y[i] - p.y[j];
      consider(p, box, skin, all, i, j, -std::round(dy / L));
    }
  append_pairs(c, all);
}

/// Writes `first` (groups + 1 entries): the starts of a counting sort of the indices 0 ..
/// key.size() - 1 by `key` (each below groups), the indices of key g going to [first[g],
/// first[g+1]).
template <class Offsets, class Keys>
void counting_offsets(Offsets& first, const Keys& key, std::size_t groups) {
  first.assign(groups + 1, 0);
  for (std::size_t k = 0; k < key.size(); ++k)
    ++first[key[k] + 1];
  for (std::size_t q = 0; q < groups; ++q)
    first[q + 1] += first[q];
}

/// The counting sort itself: writes `first` as counting_offsets does and `sorted` (sized
/// key.size()) with the indices grouped by key, ascending within a group.
template <class Offsets, class Keys, class Sorted>
void counting_sort(Offsets& first, Sorted& sorted, const Keys& key, std::size_t groups) {
  counting_offsets(first, key, groups);
  std::vector<std::uint32_t> fill(first.begin(), first.end() - 1);
  for (std::uint32_t k = 0; k < key.size(); ++k)
    sorted[fill[key[k]]++] = k;
}

/// The cell grid: nc x nc cells of side cw >= range + skin over the primary box, row-major;
/// cell q holds the particles members[start[q]] .. members[start[q+1] - 1], ascending.
struct CellGrid {
  int nc = 0;
  double cw = 0;
  std::vector<std::uint32_t> cell_of, start, members; ///< particle -> cell; the cells' lists
  /// members[s] == s (the particles re-sorted into cell order): cell q holds the particles
  /// start[q] .. start[q+1] - 1 themselves
  bool in_cell_order = false;
};

/// Reads the (wrapped) positions; returns their grid of nc cells a side (nc >= 3), filled by a
/// counting sort.
CellGrid bin_particles(const ParticleStore& p, double L, int nc) {
  const std::size_t n = p.size();
  const double half = 0.5 * L;
  CellGrid g;
  g.nc = nc;
  g.cw = L / nc;
  g.cell_of.resize(n);
  g.members.resize(n);
  auto cell_index = [&](double v) {
    int q = static_cast<int>(std::floor((v + half) / g.cw));
    return std::clamp(q, 0, nc - 1);
  };
  parallel_blocks(n, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k)
      g.cell_of[k] = static_cast<std::uint32_t>(cell_index(p.y[k]) * nc + cell_index(p.x[k]));
  });
  counting_sort(g.start, g.members, g.cell_of, static_cast<std::size_t>(nc) * nc);
  return g;
}

/// Applies `order` (new index -> old index) to one particle column.
template <class T>
void permute(Column<T>& col, const std::vector<std::uint32_t>& order, Column<T>& scratch) {
  scratch.resize(col.size());
  parallel_blocks(order.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k)
      scratch[k] = col[order[k]];
  });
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

/// Writes every particle column (re-sorted in cell order) and the grid (renumbered to the new
/// indices); returns old index -> new index. Particles of a cell, and of neighbouring cells in a
/// row, become neighbours in memory, so the pair passes' gathers hit the same few cache lines.
std::vector<std::uint32_t> sort_into_cells(ParticleStore& p, CellGrid& g) {
  const std::size_t n = p.size();
  std::vector<std::uint32_t> new_of_old = reorder_particles(p, g.members);
  std::vector<std::uint32_t> cell_new(n);
  for (std::size_t q = 0; q + 1 < g.start.size(); ++q)
    for (std::uint32_t s = g.start[q]; s < g.start[q + 1]; ++s) {
      cell_new[s] = static_cast<std::uint32_t>(q);
      g.members[s] = s;
    }
  g.cell_of.swap(cell_new);
  g.in_cell_order = true;
  return new_of_old;
}

/// Reads positions, radii, box and the grid; appends to `out` particle i's pairs (i, j > i)
/// within reach in the 3 rows of cells around i's, in ascending j.
void pairs_of(const ParticleStore& p, const Box& box, const CellGrid& g, double skin,
              double cut_max, std::uint32_t i, Pairs& out) {
  const int nc = g.nc;
  const double half = 0.5 * box.length;
  const int cy = static_cast<int>(g.cell_of[i]) / nc;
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
    const int lo = static_cast<int>(std::floor((xc - cut_max + half) / g.cw));
    const int hi = static_cast<int>(std::floor((xc + cut_max + half) / g.cw));
    // lo and hi lie within two boxes of the grid (|x_i| <= L/2, |offset| < L): the column
    // wraps by adding or subtracting nc, not by two integer divisions per cell
    int col = lo;
    while (col < 0)
      col += nc;
    while (col >= nc)
      col -= nc;
    for (int q = lo; q <= hi; ++q, col = col + 1 == nc ? 0 : col + 1) {
      const std::uint32_t cell = static_cast<std::uint32_t>(row * nc + col);
      if (g.in_cell_order) {
        // the cell's particles are start[cell] ... in index order: those above i, and no
        // member load or j > i test per candidate (half the candidates, whole cells below i's
        // skipped; the same pairs in the same order)
        for (std::uint32_t j = std::max(g.start[cell], i + 1); j < g.start[cell + 1]; ++j)
          consider(p, box, skin, out, i, j, sy);
        continue;
      }
      for (std::uint32_t s = g.start[cell]; s < g.start[cell + 1]; ++s) {
        const std::uint32_t j = g.members[s];
        if (j > i)
          consider(p, box, skin, out, i, j, sy);
      }
    }
  }
  // Sort i's pairs by j (insertion sort: a handful each), so the list is ordered by (i, j) and
  // histories are found by search.
  for (std::size_t a = group + 1; a < out.i.size(); ++a)
    for (std::size_t b = a; b > group && out.j[b - 1] > out.j[b]; --b) {
      std::swap(out.j[b - 1], out.j[b]);
      std::swap(out.sx[b - 1], out.sx[b]);
      std::swap(out.sy[b - 1], out.sy[b]);
    }
}

/// Reads positions, radii, box and the grid; writes the identity columns with every pair i < j
/// within reach, in (i, j) order. The search is independent per particle i: blocks of i run in
/// parallel, each into its own list, and the lists are joined in block order (the same list for
/// any thread count).
void search_cells(const ParticleStore& p, const Box& box, const CellGrid& g, double skin,
                  double cut_max, std::size_t previous_pairs, ContactStore& c) {
  const std::size_t n = p.size();
  std::vector<Pairs> found(block_count(n));
  parallel_blocks(n, [&](std::size_t bb, std::size_t be) {
    Pairs& out = found[bb / block_size];
    out.i.reserve((be - bb) * (previous_pairs ? previous_pairs / n + 1 : 3));
    for (std::uint32_t i = static_cast<std::uint32_t>(bb); i < be; ++i)
      pairs_of(p, box, g, skin, cut_max, i, out);
  });
  for (const Pairs& f : found)
    append_pairs(c, f);
}

/// Sizes every per-slot column to the new list and zeroes history (xi_t), geometry (overlap),
/// forces (fn, ft) and the sliding flags. Those five are emptied first, so that a list grown
/// past their capacity does not copy the old list's values into the new allocation only to
/// overwrite them (a third of the rebuilds at N = 2^20 spent 0.1 - 0.3 s there).
void reset_slots(ContactStore& c) {
  c.xi_t.clear();
  c.overlap.clear();
  c.fn.clear();
  c.ft.clear();
  c.sliding.clear();
  c.resize(c.i.size()); // fills the emptied columns with zeros
}

/// Reads i; writes slot_first, each particle's first own slot (the history search and the
/// force gather use it), and empties incident_first: the incidence is the old list's until
/// build_incidence.
void build_slot_first(ContactStore& c, std::size_t n) {
  counting_offsets(c.slot_first, c.i, n); // the slots are in i order already
  c.incident_first.clear();
}

/// Reads `old` (through the re-sort `new_of_old`, empty when the particles kept their indices),
/// j and slot_first; writes each old pair's history into its new slot (a different slot for
/// every old pair: the lists' blocks in parallel). Throws BlowUp when a touching pair is not in
/// the new list.
void restore_histories(ContactStore& c, const OldContacts& old,
                       const std::vector<std::uint32_t>& new_of_old, std::int64_t step) {
  parallel_blocks(old.size() * block_size, [&](std::size_t b, std::size_t e) {
    (void)e; // one list per block
    for (OldContact o : old[b / block_size]) {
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
                     step);
      c.xi_t[static_cast<std::size_t>(it - c.j.begin())] = o.xi;
    }
  });
}

/// Reads j; writes incident_first and incident: the slots where each particle is j, ascending.
void build_incidence(ContactStore& c, std::size_t n) {
  resize_column(c.incident, c.size());
  counting_sort(c.incident_first, c.incident, c.j, n);
}

/// Reads positions and box; writes the neighbor bookkeeping: the reference the next
/// neighbor_needs_rebuild measures from, and the rebuild count.
void set_reference(NeighborState& ns, const ParticleStore& p, const Box& box) {
  ns.x_ref.assign(p.x.begin(), p.x.end());
  ns.y_ref.assign(p.y.begin(), p.y.end());
  ns.strain_ref = box.strain;
  ns.offset_ref = box.offset;
  ns.valid = true;
  ++ns.rebuilds;
}

} // namespace

void neighbor_rebuild(World& w) {
  ParticleStore& p = w.particles;
  ContactStore& c = w.contacts;
  NeighborState& ns = w.neighbor;
  const std::size_t n = p.size();

  // Touching pairs are remembered by particle index before the list changes; if the particles
  // are re-sorted, the indices are mapped through the permutation (the pair's identity is its
  // two particles, whose tags the permutation carries along).
  const OldContacts old = capture_histories(c);
  const std::size_t previous_pairs = c.size();
  wrap_into_box(p, w.box);

  const double cut_max = ns.range + ns.skin;
  const int nc = static_cast<int>(std::floor(w.box.length / cut_max));
  start_pair_list(c, previous_pairs, n);
  std::vector<std::uint32_t> new_of_old; // empty: particles keep their indices
  if (nc < 3) {
    search_all_pairs(p, w.box, ns.skin, c);
  } else {
    CellGrid grid = bin_particles(p, w.box.length, nc);
    if (ns.reorder)
      new_of_old = sort_into_cells(p, grid);
    search_cells(p, w.box, grid, ns.skin, cut_max, previous_pairs, c);
  }

  reset_slots(c);
  build_slot_first(c, n);
  restore_histories(c, old, new_of_old, w.box.step);
  build_incidence(c, n);
  set_reference(ns, p, w.box);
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
