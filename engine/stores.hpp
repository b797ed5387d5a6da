#pragma once
/// \file
/// Structure-of-arrays stores: particles and contacts as plain columns.
/// Units: mass m, length d0 (mean diameter), time t0 = eta_n / k_n.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <xsimd/memory/xsimd_aligned_allocator.hpp>

namespace av {

/// Column type: contiguous, 64-byte aligned so SIMD kernels can use aligned loads.
template <class T> using Column = std::vector<T, xsimd::aligned_allocator<T, 64>>;

/// Frees a column's memory (clear() keeps the capacity).
template <class T> void release(Column<T>& c) {
  if (c.capacity())
    Column<T>().swap(c);
}
/// Sizes a column to n, growing its capacity by a 32nd beyond n when it must grow (the slow
/// growth of the pair list under shear would otherwise double the memory, as std::vector's
/// growth does).
template <class T> void resize_column(Column<T>& c, std::size_t n) {
  if (n > c.capacity())
    c.reserve(n + n / 32);
  c.resize(n, T{});
}
/// Bytes a column holds (its capacity, not its size).
template <class T> std::size_t bytes_of(const Column<T>& c) {
  return c.capacity() * sizeof(T);
}

/// Disks. Positions are absolute (unwrapped between neighbor rebuilds, wrapped into
/// [-L/2, L/2)^2 at rebuilds); velocities are peculiar (the streaming part gamma_dot * y is
/// not included).
struct ParticleStore {
  Column<double> x, y;          ///< position (d0)
  Column<double> vx, vy;        ///< peculiar velocity (d0/t0)
  Column<double> omega;         ///< spin about z (1/t0)
  Column<double> fx, fy;        ///< total contact force (m d0/t0^2)
  Column<double> torque;        ///< total contact torque (m d0^2/t0^2)
  Column<double> radius;        ///< (d0)
  Column<double> inv_mass;      ///< 1/m (1/m)
  Column<double> inv_inertia;   ///< 1/I with I = m d^2/8 (1/(m d0^2))
  Column<std::uint8_t> species; ///< 0 small, 1 large
  Column<std::uint32_t> tag;    ///< stable identity, survives re-sorting

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
  /// Heap bytes held by the columns (capacities).
  std::size_t bytes() const;
};

/// Candidate pairs within interaction range plus skin; a slot is a contact when overlap > 0.
/// The pair list is rebuilt rarely; per-slot geometry is refreshed every step.
struct ContactStore {
  // ---- identity (written by neighbor rebuild) ----
  Column<std::uint32_t> i, j; ///< particle indices, i < j
  // r_ij = r_i - r_j + (image_x * L + image_y * offset, image_y * L): the image of j nearest to
  // i at the last rebuild, with offset the current Lees-Edwards offset (kern::separation).
  // Whole numbers of boxes, one byte each: a checkpoint stores them as the shifts in d0
  // (shift_x = image_x L, shift_y = image_y), as before they were bytes.
  Column<std::int8_t> image_x; ///< periodic x image of j, in box lengths
  Column<std::int8_t> image_y; ///< -1, 0 or +1: which y image of j
  // ---- geometry (written by contact update) ----
  // nx, ny and dist are kept only while a system reads them: the plan's fused pass, whose
  // forces go to the gather as pair_force records, releases them, and sys::store_geometry
  // makes them for a reader between steps. Like vn and vt, resize() keeps them sized only
  // while they are in use.
  Column<double> nx, ny;  ///< unit normal from j to i
  Column<double> overlap; ///< (d_i + d_j)/2 - |r_ij| (d0); > 0 means touching
  Column<double> dist;    ///< |r_ij| (d0), used for stress
  // vn and vt are intermediates of the separate systems (contact_update -> normal_force ->
  // tangential_force); the fused contact_force keeps vn in registers and vt only when the
  // friction projection runs as its own pass, and releases them otherwise. They are sized by
  // the system that writes them; resize() keeps them sized only while they are in use.
  Column<double> vn; ///< relative normal velocity (v_i - v_j).n, > 0 separating (d0/t0)
  Column<double> vt; ///< relative tangential velocity of the contact points along t (d0/t0)
  // ---- history and forces ----
  Column<double> xi_t;          ///< tangential spring history along t = (-n_y, n_x) (d0)
  Column<double> fn;            ///< normal force on i, along n (m d0/t0^2)
  Column<double> ft;            ///< tangential force on i, along t (m d0/t0^2)
  Column<std::uint8_t> sliding; ///< 1 when the Coulomb cap is active

  // ---- per-particle incidence (CSR), rebuilt with the pair list ----
  // Slots are in (i, j) order, so the slots where p is i are the contiguous range
  // [slot_first[p], slot_first[p+1]). The slots where p is j are incident[incident_first[p]] ..
  // incident[incident_first[p+1] - 1], ascending; they all precede p's own slots. Forces are
  // gathered per particle in slot order (j slots, then own slots), without atomics. Both offset
  // arrays have n + 1 entries once there is a pair list, none before.
  Column<std::uint32_t> slot_first;     ///< by particle: its first slot as i (per-slot index)
  Column<std::uint32_t> incident_first; ///< by particle: its first entry of `incident`
  Column<std::uint32_t> incident;       ///< slot indices, grouped by their particle j

  /// The contact pass's per-slot forces for the force gather (kern::pair_force layout, 4 doubles a
  /// slot), written when the plan asks for them (sys::ContactForceParams::pair_forces) and
  /// released otherwise; derived every step, not part of the state.
  Column<double> pair_force;

  /// Scratch of the contact pass: its per-particle records (kern::fill_records, 6 doubles a
  /// particle), rewritten every pass; not part of the state.
  Column<double> records;

  std::size_t size() const { return i.size(); }
  /// Sizes the per-slot columns to n slots (vn, vt only if in use). Grows the capacity by a
  /// 32nd beyond n when it must grow, so the pair list's slow growth under shear does not
  /// double the memory the way std::vector's growth would.
  void resize(std::size_t n);
  /// Heap bytes held by the columns (capacities), incidence included.
  std::size_t bytes() const;
};

} // namespace av
