#pragma once
/// \file
/// Linear spring-dashpot contact with Coulomb friction and Cundall-Strack history, written once
/// as branch-free formulas over T = double or T = xsimd::batch<double, Arch>.
/// References: P. A. Cundall and O. D. L. Strack, Geotechnique 29, 47 (1979); S. Luding,
/// Granular Matter 10, 235 (2008), eqs. 2-3 and 17-19; SPEC "Contact law".
/// Conventions: n is the unit normal from j to i, t = (-n_y, n_x); forces are those on i.
#include "kernels/simd_ops.hpp"

namespace av::kern {

/// Geometry and relative motion of a pair at separation r_ij = (dx, dy).
template <class T> struct PairGeometry {
  T nx, ny;  ///< unit normal from j to i
  T dist;    ///< |r_ij| (d0)
  T overlap; ///< (d_i + d_j)/2 - |r_ij|; > 0 means touching (d0)
  T vn;      ///< (v_i - v_j).n, > 0 when separating (d0/t0)
  T vt;      ///< tangential velocity of i's contact point relative to j's, along t (d0/t0)
};

/// dvx, dvy: peculiar relative velocity v_i - v_j; the streaming part shear_rate * dy is added
/// here so the affine shear loads the tangential spring (SPEC "Driving").
/// The contact point sits in the middle of the overlap, at lever arms l_i = R_i - xi/2 and
/// l_j = R_j - xi/2 from the centres (l_i + l_j = |r_ij|, which makes the tangential force
/// conserve angular momentum exactly; SPEC's R_i differs by xi/2, about 1% of R here).
/// Contact point velocity of i: v_i - l_i w_i t, of j: v_j + l_j w_j t.
template <class T>
PairGeometry<T> pair_geometry(T dx, T dy, T ri, T rj, T dvx, T dvy, T wi, T wj, T shear_rate) {
  PairGeometry<T> g;
  // Coincident centres would give 0/0; the floor keeps n finite (such a pair is a hard case).
  g.dist = vmax(vsqrt(dx * dx + dy * dy), T(1e-300));
  const T inv = T(1.0) / g.dist;
  g.nx = dx * inv;
  g.ny = dy * inv;
  g.overlap = ri + rj - g.dist;
  const T ux = dvx + shear_rate * dy;
  g.vn = ux * g.nx + dvy * g.ny;
  const T half_overlap = T(0.5) * g.overlap;
  g.vt = -ux * g.ny + dvy * g.nx - ((ri - half_overlap) * wi + (rj - half_overlap) * wj);
  return g;
}

/// Normal force f_n = k_n xi - eta_n v_n on touching pairs, 0 otherwise (positive repulsive).
/// clamp >= 0 forbids attraction when `clamp` is 1 (pass 0 to keep the paper's linear law).
template <class T> T normal_force(T overlap, T vn, T k_n, T eta_n, T clamp) {
  const T f = k_n * overlap - eta_n * vn;
  const T clamped = choose(clamp > T(0.5), vmax(f, T(0.0)), f);
  return choose(overlap > T(0.0), clamped, T(0.0));
}

/// Result of the tangential law with the Coulomb cap.
template <class T> struct Tangential {
  T ft;      ///< tangential force on i along t
  T xi;      ///< history after the projection
  T sliding; ///< 1 where the cap was active, 0 elsewhere
};

/// Trial f_t = -k_t xi - eta_t v_t; if |f_t| > mu |f_n| the contact slides: f_t = mu |f_n| in the
/// trial direction and xi is rescaled so that -k_t xi - eta_t v_t equals the capped force
/// (LAMMPS gran_sub_mod_tangential.cpp does the same). Non-touching lanes give zeros.
template <class T>
Tangential<T> coulomb_tangential(T xi, T vt, T fn, T overlap, T k_t, T eta_t, T mu) {
  const T trial = -k_t * xi - eta_t * vt;
  const T cap = mu * vabs(fn);
  const auto slide = vabs(trial) > cap;
  const T capped = vcopysign(cap, trial);
  Tangential<T> r;
  const auto touching = overlap > T(0.0);
  r.ft = choose(touching, choose(slide, capped, trial), T(0.0));
  r.xi = choose(touching, choose(slide, -(capped + eta_t * vt) / k_t, xi), T(0.0));
  r.sliding = choose(touching, as_value(slide), T(0.0));
  return r;
}

} // namespace av::kern
