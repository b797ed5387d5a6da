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

/// The separation r_ij = r_i - r_j + (image_x L + image_y offset, image_y L) of a slot: j's
/// image nearest to i at the last rebuild (ContactStore::image_x, image_y, whole numbers) under
/// the current Lees-Edwards offset. Every pass that forms it does so here, so that they all get
/// the same bits.
template <class T> struct Separation { T dx, dy; };
template <class T>
Separation<T> separation(T xi, T xj, T yi, T yj, T image_x, T image_y, T offset, T length) {
  return {xi - xj + image_x * length + image_y * offset, yi - yj + image_y * length};
}

/// dvx, dvy: peculiar relative velocity v_i - v_j; the streaming part shear_rate * dy is added
/// here so the affine shear loads the tangential spring (SPEC "Driving").
/// The contact point sits in the middle of the overlap, at lever arms l_i = R_i - xi/2 and
/// l_j = R_j - xi/2 from the centres (l_i + l_j = |r_ij|, which makes the tangential force
/// conserve angular momentum exactly; SPEC's R_i differs by xi/2, about 1% of R here).
/// Contact point velocity of i: v_i - l_i w_i t, of j: v_j + l_j w_j t.
/// `PeculiarTangential` (the law variant FrictionLaw::Velocity::peculiar) leaves the streaming
/// part out of vt only: the affine step then loads no tangential spring directly; vn keeps it.
template <bool PeculiarTangential = false, class T>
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
  const T utx = PeculiarTangential ? dvx : ux;
  g.vt = -utx * g.ny + dvy * g.nx - ((ri - half_overlap) * wi + (rj - half_overlap) * wj);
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

/// The conventions of the tangential law that the paper's text leaves open (SPEC "Conventions
/// under study"). The defaults are the standard law above (LAMMPS gran/hooke/history, Luding
/// 2008); every other value is a named variant, computed by `tangential_variant`.
struct FrictionLaw {
  /// What loads the tangential spring and drives the tangential dashpot: the full relative
  /// velocity of the contact points (peculiar + streaming gamma_dot y_ij), or the peculiar part.
  enum class Velocity : int { full, peculiar };
  /// What the slip test compares with the cap: the trial force with its dashpot, or the elastic
  /// spring force -k_t xi alone.
  enum class SlipTest : int { trial, elastic };
  /// The cap: mu |f_n| with f_n including its dashpot (and clamp), or mu k_n xi (elastic part).
  enum class Cap : int { full, elastic };
  /// Direction of the sliding force: that of the tested force, or against the sliding
  /// velocity (dynamic friction, -mu |f_n| sign(v_t); the tested force's where v_t = 0).
  enum class Direction : int { force, velocity };
  /// The history while sliding: rescaled to agree with the sliding force, frozen at its value
  /// before the step, or left to grow by v_t dt as if sticking.
  enum class History : int { rescale, freeze, grow };

  Velocity velocity = Velocity::full;
  SlipTest slip_test = SlipTest::trial;
  Cap cap = Cap::full;
  Direction direction = Direction::force;
  History history = History::rescale;
  /// With History::rescale, the history is rescaled so that the tested force equals the
  /// sliding force: with SlipTest::trial and slide_dashpot, spring and dashpot together
  /// (-k_t xi - eta_t v_t = f_t, the standard law); without slide_dashpot, or with
  /// SlipTest::elastic, the spring alone (-k_t xi = f_t).
  bool slide_dashpot = true;

  /// The Coulomb projection is the standard one (`coulomb_tangential`).
  bool standard_projection() const {
    return slip_test == SlipTest::trial && cap == Cap::full && direction == Direction::force &&
           history == History::rescale && slide_dashpot;
  }
  /// Every convention is the standard one.
  bool standard() const { return velocity == Velocity::full && standard_projection(); }
  bool operator==(const FrictionLaw&) const = default;
};

/// The variant flags as lane masks (uniform over the lanes), so the variant formula is
/// branch-free: every candidate is computed and the flags select.
template <class T> struct LawMasks {
  using Mask = decltype(T(0.0) > T(0.0));
  Mask slip_elastic, cap_elastic, dir_velocity, freeze, grow, rescale_dashpot, advance;
  LawMasks(const FrictionLaw& law, bool advance_history)
      : slip_elastic(flag(law.slip_test == FrictionLaw::SlipTest::elastic)),
        cap_elastic(flag(law.cap == FrictionLaw::Cap::elastic)),
        dir_velocity(flag(law.direction == FrictionLaw::Direction::velocity)),
        freeze(flag(law.history == FrictionLaw::History::freeze)),
        grow(flag(law.history == FrictionLaw::History::grow)),
        rescale_dashpot(flag(law.slide_dashpot && law.slip_test == FrictionLaw::SlipTest::trial)),
        advance(flag(advance_history)) {}

private:
  static Mask flag(bool b) { return T(b ? 1.0 : 0.0) > T(0.5); }
};

/// The tangential law with its open conventions (FrictionLaw). Unlike `coulomb_tangential` it
/// advances the history itself, because the frozen variant needs the history before the step:
/// `xi0` is the history after the previous step (0 on pairs that were apart), and on touching
/// pairs xi = xi0 + v_t dt when `m.advance`. With FrictionLaw's defaults it gives
/// `coulomb_tangential`'s results bit for bit.
///   elastic = -k_t xi, trial = elastic - eta_t v_t;
///   cap     = mu |f_n|, or mu k_n overlap (Cap::elastic);
///   slides when |trial| (or |elastic|, SlipTest::elastic) exceeds the cap;
///   sliding force = cap along the tested force, or along -v_t (Direction::velocity);
///   history when sliding: -(f_t + eta_t v_t)/k_t (rescale; -f_t/k_t without slide_dashpot or
///   with the elastic test), xi0 (freeze) or xi (grow).
template <class T>
Tangential<T> tangential_variant(T xi0, T vt, T fn, T overlap, T k_n, T k_t, T eta_t, T mu, T dt,
                                 const LawMasks<T>& m) {
  const auto touching = overlap > T(0.0);
  const T xi = choose(m.advance, xi0 + vt * dt, xi0);
  const T elastic = -k_t * xi;
  const T trial = elastic - eta_t * vt;
  const T cap = mu * choose(m.cap_elastic, k_n * overlap, vabs(fn));
  const T tested = choose(m.slip_elastic, elastic, trial);
  const auto slide = vabs(tested) > cap;
  const T sense = choose(m.dir_velocity, choose(vt != T(0.0), -vt, tested), tested);
  const T capped = vcopysign(cap, sense);
  const T rescaled = -(capped + choose(m.rescale_dashpot, eta_t * vt, T(0.0))) / k_t;
  const T slid = choose(m.freeze, xi0, choose(m.grow, xi, rescaled));
  Tangential<T> r;
  r.ft = choose(touching, choose(slide, capped, trial), T(0.0));
  r.xi = choose(touching, choose(slide, slid, xi), T(0.0));
  r.sliding = choose(touching, as_value(slide), T(0.0));
  return r;
}

} // namespace av::kern
