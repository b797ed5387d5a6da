// The vector contact passes equal the scalar reference on random contacts (touching and not,
// sticking and sliding lanes mixed), and the drift pass its definition, for every compiled
// instruction set; one this CPU cannot run
// is reported as skipped (simd_main.cpp), not passed.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "kernels/contact_kernels.hpp"
#include "kernels/dispatch.hpp"

using namespace av::kern;

namespace {

/// Random particles and pairs with every column a pass can touch; copies compare field by field.
struct Lab {
  std::size_t n = 0, m = 0;
  std::vector<std::uint32_t> i, j;
  std::vector<std::int8_t> sx, sy; ///< the images of j (box lengths)
  std::vector<double> x, y, vx, vy, fx, fy, im, r, om, tq, ii;
  std::vector<double> rec; ///< the particles' records (fill_records)
  std::vector<double> pf;  ///< per-slot force records (modes none and capped)
  std::vector<double> nx, ny, dist, ov, fn, vt, xi, ft;
  std::vector<std::uint8_t> sl;

  Lab(std::size_t pairs, unsigned seed) : n(2 * pairs), m(pairs) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0), rad(0.4, 0.6);
    for (auto* v : {&x, &y, &vx, &vy, &fx, &fy, &im, &r, &om, &tq, &ii})
      v->resize(n);
    for (std::size_t q = 0; q < n; ++q) {
      x[q] = 5 * u(rng), y[q] = 5 * u(rng);
      vx[q] = 1e-2 * u(rng), vy[q] = 1e-2 * u(rng), om[q] = 1e-2 * u(rng);
      fx[q] = 1e-3 * u(rng), fy[q] = 1e-3 * u(rng), tq[q] = 1e-4 * u(rng);
      r[q] = rad(rng), im[q] = 1.0 + 0.1 * u(rng), ii[q] = 8.0 / (4 * r[q] * r[q]);
    }
    // Pair k joins two particles of its own, at random places in memory (the gathers).
    std::vector<std::uint32_t> perm(n);
    for (std::size_t q = 0; q < n; ++q)
      perm[q] = static_cast<std::uint32_t>(q);
    std::shuffle(perm.begin(), perm.end(), rng);
    for (std::size_t k = 0; k < m; ++k) {
      const std::uint32_t a = perm[2 * k], b = perm[2 * k + 1];
      i.push_back(std::min(a, b));
      j.push_back(std::max(a, b));
      // Place j's image at a distance around contact, so that about half of the pairs overlap.
      const double gap = 0.95 + 0.15 * u(rng);
      const double ang = 3.14159 * u(rng);
      sy.push_back(static_cast<std::int8_t>(static_cast<int>(3 * u(rng)) % 2)); // -1, 0, +1
      sx.push_back(static_cast<std::int8_t>(2 * u(rng)));                       // -1, 0, +1
      // r_ij = r_i - r_j + (sx L + sy offset, sy L) = gap (cos, sin), L = 12, offset = 3.7.
      x[j.back()] = x[i.back()] - gap * std::cos(ang) + sx.back() * 12.0 + sy.back() * 3.7;
      y[j.back()] = y[i.back()] - gap * std::sin(ang) + sy.back() * 12.0;
    }
    for (auto* v : {&nx, &ny, &dist, &ov, &fn, &vt, &ft})
      v->assign(m, -7.0);
    pf.assign(pair_force_stride * m, -7.0);
    xi.resize(m);
    for (std::size_t k = 0; k < m; ++k) // sticking (small) and sliding (large) histories
      xi[k] = (k % 3 == 0 ? 0.5 : 1e-3) * u(rng);
    sl.assign(m, 9);
  }

  /// The columns, with the records filled for the constants' time step (dt = 0.1).
  ContactColumns cols() {
    ParticleColumns p;
    p.x = x.data(), p.y = y.data(), p.vx = vx.data(), p.vy = vy.data(), p.fx = fx.data();
    p.fy = fy.data(), p.inv_mass = im.data(), p.radius = r.data(), p.omega = om.data();
    p.torque = tq.data(), p.inv_inertia = ii.data();
    rec.assign(n * record::stride, 0.0);
    fill_records(rec.data(), p, 0.5 * 0.1, 0, n);
    ContactColumns c;
    c.i = i.data(), c.j = j.data(), c.image_x = sx.data(), c.image_y = sy.data();
    c.particles = rec.data();
    c.nx = nx.data(), c.ny = ny.data(), c.dist = dist.data(), c.overlap = ov.data();
    c.fn = fn.data(), c.vt = vt.data(), c.xi_t = xi.data(), c.ft = ft.data();
    c.sliding = sl.data();
    c.pair_force = pf.data();
    c.radius = r.data(); // read by the friction pass under Hertz or Mindlin
    return c;
  }
};

ContactConstants constants(TangentialMode mode, bool clamp) {
  ContactConstants k;
  k.offset = 3.7;
  k.length = 12.0;
  k.shear_rate = 1e-3;
  k.dt = 0.1;
  k.k_n = 0.0254515;
  k.eta_n = 0.0254515;
  k.clamp = clamp ? 1.0 : 0.0;
  k.k_t = 0.0254515;
  k.eta_t = 0.0254515;
  k.mu = 0.1;
  k.advance_history = true;
  k.tangential = mode;
  return k;
}

void check_same(const Lab& a, const Lab& b) {
  std::size_t touching = 0, sliding = 0;
  for (std::size_t k = 0; k < a.m; ++k) {
    CAPTURE(k);
    for (auto pr : {std::pair{&a.nx, &b.nx}, std::pair{&a.ny, &b.ny}, std::pair{&a.dist, &b.dist},
                    std::pair{&a.ov, &b.ov}, std::pair{&a.fn, &b.fn}, std::pair{&a.vt, &b.vt},
                    std::pair{&a.xi, &b.xi}, std::pair{&a.ft, &b.ft}})
      REQUIRE((*pr.second)[k] == doctest::Approx((*pr.first)[k]).epsilon(1e-14).scale(1e-300));
    REQUIRE(a.sl[k] == b.sl[k]);
    for (std::size_t q = 0; q < pair_force_stride; ++q) // written by none and capped only
      REQUIRE(a.pf[pair_force_stride * k + q] == b.pf[pair_force_stride * k + q]);
    touching += a.ov[k] > 0;
    sliding += a.sl[k] == 1;
  }
  // The lanes really mix the three kinds of contact.
  CHECK(touching > a.m / 5);
  CHECK(touching < a.m - a.m / 5);
  if (a.ft[0] != -7.0 || a.sl[0] != 9) {
    CHECK(sliding > a.m / 20);
    CHECK(sliding < touching);
  }
}

/// The standard law and variants that exercise every mask of tangential_variant.
std::vector<FrictionLaw> test_laws() {
  std::vector<FrictionLaw> v(4);
  v[1].slip_test = FrictionLaw::SlipTest::elastic;
  v[1].cap = FrictionLaw::Cap::elastic;
  v[1].direction = FrictionLaw::Direction::velocity;
  v[2].history = FrictionLaw::History::freeze;
  v[2].direction = FrictionLaw::Direction::velocity;
  v[3].history = FrictionLaw::History::grow;
  v.push_back(FrictionLaw{});
  v.back().slide_dashpot = false;
  return v;
}

template <class Arch> bool can_run() {
  const auto have = runnable_isas();
  return std::find(have.begin(), have.end(), std::string(Arch::name())) != have.end();
}

template <class Arch> void compare_isa() {
  // ctest runs each instruction set as its own entry (kernels.simd.*), which reports "skipped"
  // through simd_main.cpp when the CPU lacks it; run directly, a missing ISA is a failure.
  REQUIRE_MESSAGE(can_run<Arch>(), "this CPU cannot run " << Arch::name());
  // Every combination of law parts (kernels/laws/) a scene can choose.
  const std::pair<NormalLaw, TangentialStiffness> parts[] = {
      {NormalLaw::linear, TangentialStiffness::constant},
      {NormalLaw::hertz, TangentialStiffness::constant},
      {NormalLaw::hertz, TangentialStiffness::mindlin}};
  for (const auto& [normal, stiffness] : parts)
    for (TangentialMode mode : {TangentialMode::none, TangentialMode::history,
                                TangentialMode::history_peculiar, TangentialMode::capped})
      for (bool clamp : {false, true}) {
        CAPTURE(static_cast<int>(normal));
        CAPTURE(static_cast<int>(stiffness));
        CAPTURE(static_cast<int>(mode));
        CAPTURE(clamp);
        // 1003 pairs: vector body plus a scalar remainder, over a range not starting at 0.
        Lab ref(1003, 11), vec(1003, 11);
        ContactConstants k = constants(mode, clamp);
        k.normal = normal;
        k.tangential_stiffness = stiffness;
        contact_pass_scalar(ref.cols(), k, 0, 1);
        contact_pass_scalar(ref.cols(), k, 1, ref.m);
        contact_pass_scalar(vec.cols(), k, 0, 1);
        contact_pass{}(Arch{}, vec.cols(), k, 1, vec.m);
        check_same(ref, vec);
        // The force record holds what force_accumulate would form from the columns, bit for bit.
        if (mode == TangentialMode::none || mode == TangentialMode::capped)
          for (std::size_t s = 0; s < ref.m; ++s) {
            CAPTURE(s);
            const double* f = &vec.pf[pair_force_stride * s];
            const double fn = vec.fn[s], nx = vec.nx[s], ny = vec.ny[s], ov = vec.ov[s];
            const double ft = mode == TangentialMode::capped ? vec.ft[s] : 0.0;
            CHECK(f[pair_force::fx] ==
                  (mode == TangentialMode::capped ? fn * nx - ft * ny : fn * nx));
            CHECK(f[pair_force::fy] ==
                  (mode == TangentialMode::capped ? fn * ny + ft * nx : fn * ny));
            CHECK(f[pair_force::torque_i] == ft * (vec.r[vec.i[s]] - 0.5 * ov));
            CHECK(f[pair_force::torque_j] == ft * (vec.r[vec.j[s]] - 0.5 * ov));
          }
        else
          CHECK(vec.pf[0] == -7.0); // the history modes leave it alone
        // Then the separate friction pass on the history lanes, standard and variant laws.
        if (mode == TangentialMode::history || mode == TangentialMode::history_peculiar)
          for (const FrictionLaw& law : test_laws()) {
            Lab r2 = ref, v2 = vec;
            ContactConstants kl = k;
            kl.law = law;
            tangential_pass_scalar(r2.cols(), kl, 0, r2.m);
            tangential_pass{}(Arch{}, v2.cols(), kl, 0, v2.m);
            check_same(r2, v2);
          }
      }
}

/// The kinetic energy lanes: the vector pass equals the scalar reference bit for bit (lane q % 8
/// holds particle q whatever the width), and the lanes add up to the direct sum within round-off.
template <class Arch> void compare_kinetic() {
  Lab lab(500, 5); // 1000 particles
  for (const bool spins : {false, true})
    for (const std::size_t begin : {std::size_t{0}, std::size_t{3}}) {
      CAPTURE(spins);
      CAPTURE(begin);
      KineticColumns c;
      c.vx = lab.vx.data(), c.vy = lab.vy.data(), c.inv_mass = lab.im.data();
      if (spins)
        c.omega = lab.om.data(), c.inv_inertia = lab.ii.data();
      alignas(64) double ref[stress_lanes] = {}, vec[stress_lanes] = {};
      c.lanes = ref;
      kinetic_pass_scalar(c, begin, lab.n);
      c.lanes = vec;
      kinetic_pass{}(Arch{}, c, begin, lab.n);
      double direct = 0.0, total = 0.0;
      for (std::size_t q = begin; q < lab.n; ++q) {
        direct += 0.5 * (lab.vx[q] * lab.vx[q] + lab.vy[q] * lab.vy[q]) / lab.im[q];
        if (spins)
          direct += 0.5 * lab.om[q] * lab.om[q] / lab.ii[q];
      }
      for (std::size_t l = 0; l < stress_lanes; ++l) {
        CHECK(vec[l] == ref[l]);
        total += ref[l];
      }
      // 1000 positive terms: the two orders differ by a few ulp of the sum, 1e-13 relative.
      CHECK(total == doctest::Approx(direct).epsilon(1e-13));
      CHECK(total > 0.0);
    }
}

/// The drift pass's definition, sys::kick_drift_shear's loop as it was written before the pass:
/// the half kick, drift and affine step particle by particle, std::max of the squared
/// displacements, then the records as fill_records wrote them.
double drift_definition(Lab& l, const std::vector<double>& xr, const std::vector<double>& yr,
                        const DriftConstants& k, bool kick, bool spins, bool measure, bool records,
                        std::size_t b, std::size_t e) {
  double m = 0.0;
  for (std::size_t q = b; q < e; ++q) {
    l.vx[q] += k.h * l.fx[q] * l.im[q];
    l.vy[q] += k.h * l.fy[q] * l.im[q];
    if (kick)
      l.om[q] += k.h * l.tq[q] * l.ii[q];
    l.x[q] += k.dt * l.vx[q];
    l.y[q] += k.dt * l.vy[q];
    l.x[q] += k.dg * l.y[q];
    if (measure) {
      const double dx = l.x[q] - xr[q] - k.dg_ref * l.y[q], dy = l.y[q] - yr[q];
      m = std::max(m, dx * dx + dy * dy);
    }
  }
  if (records) // fill_records' fields, written out (fill_records shares the pass's code)
    for (std::size_t q = b; q < e; ++q) {
      double* r = l.rec.data() + q * record::stride;
      r[record::x] = l.x[q];
      r[record::y] = l.y[q];
      r[record::vx] = l.vx[q] + k.h * l.fx[q] * l.im[q];
      r[record::vy] = l.vy[q] + k.h * l.fy[q] * l.im[q];
      r[record::omega] = spins ? l.om[q] + k.h * l.tq[q] * l.ii[q] : 0.0;
      r[record::radius] = l.r[q];
    }
  return m;
}

DriftColumns drift_columns(Lab& l, const std::vector<double>& xr, const std::vector<double>& yr,
                           bool kick, bool spins, bool measure, bool records) {
  DriftColumns c;
  c.x = l.x.data(), c.y = l.y.data(), c.vx = l.vx.data(), c.vy = l.vy.data();
  c.omega = l.om.data(), c.fx = l.fx.data(), c.fy = l.fy.data(), c.torque = l.tq.data();
  c.inv_mass = l.im.data(), c.inv_inertia = l.ii.data(), c.radius = l.r.data();
  if (measure)
    c.x_ref = xr.data(), c.y_ref = yr.data();
  c.records = records ? l.rec.data() : nullptr;
  c.kick_spins = kick;
  c.record_spins = spins;
  return c;
}

/// drift_pass, scalar and vector, equals its definition bit for bit: every column, every record
/// and the largest displacement, for every combination of its options, over a range that starts
/// off a lane boundary and ends with a scalar remainder. Two particles' forces are NaN, so their
/// displacements are: std::max passes over them, and so must the pass (the health check, not the
/// rebuild bound, reports a NaN). Particle 995 shares its lane (q mod 2, 4 and 8) with 611, which
/// has the largest displacement, and comes after it: a lane that took the NaN would lose it.
template <class Arch> void compare_drift() {
  REQUIRE_MESSAGE(can_run<Arch>(), "this CPU cannot run " << Arch::name());
  Lab base(500, 7); // 1000 particles
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::vector<double> xr(base.n), yr(base.n);
  for (std::size_t q = 0; q < base.n; ++q)
    xr[q] = base.x[q] + u(rng), yr[q] = base.y[q] + u(rng);
  base.fx[517] = std::nan("");
  base.fy[995] = std::nan("");
  xr[611] = base.x[611] + 2.0; // the largest displacement, in a vector lane
  base.rec.assign(base.n * record::stride, -3.0);
  const DriftConstants k{0.1, 0.05, 1e-5, 3e-4};
  for (int mask = 0; mask < 16; ++mask)
    for (const std::size_t begin : {std::size_t{0}, std::size_t{3}}) {
      const bool kick = mask & 1, spins = mask & 2, measure = mask & 4, records = mask & 8;
      CAPTURE(mask);
      CAPTURE(begin);
      Lab def = base, sca = base, vec = base;
      const double md =
          drift_definition(def, xr, yr, k, kick, spins, measure, records, begin, base.n);
      const double ms = drift_pass_scalar(drift_columns(sca, xr, yr, kick, spins, measure, records),
                                          k, begin, base.n);
      const double mv = drift_pass{}(
          Arch{}, drift_columns(vec, xr, yr, kick, spins, measure, records), k, begin, base.n);
      if (measure)
        CHECK(md > 3.0); // particle 611's, not NaN
      else
        CHECK(md == 0.0);
      CHECK(ms == md);
      CHECK(mv == md);
      for (const Lab* got : {&sca, &vec})
        for (auto col : {&Lab::x, &Lab::y, &Lab::vx, &Lab::vy, &Lab::om, &Lab::rec}) {
          const std::vector<double>& a = def.*col;
          const std::vector<double>& b = got->*col;
          REQUIRE(a.size() == b.size());
          for (std::size_t q = 0; q < a.size(); ++q) {
            CAPTURE(q);
            if (std::isnan(a[q]))
              REQUIRE(std::isnan(b[q]));
            else
              REQUIRE(b[q] == a[q]);
          }
        }
    }
}

} // namespace

// One test case per instruction set, named after it (Arch::name()), so that ctest can run each
// alone and say which were skipped.
TEST_CASE("vector contact passes equal the scalar reference: avx512bw") {
  compare_isa<isa_avx512>();
  compare_kinetic<isa_avx512>();
  compare_drift<isa_avx512>();
}
TEST_CASE("vector contact passes equal the scalar reference: fma3+avx2") {
  compare_isa<isa_avx2>();
  compare_kinetic<isa_avx2>();
  compare_drift<isa_avx2>();
}
TEST_CASE("vector contact passes equal the scalar reference: sse4.2") {
  compare_isa<isa_sse4_2>();
  compare_kinetic<isa_sse4_2>();
  compare_drift<isa_sse4_2>();
}

TEST_CASE("dispatch names the instruction set in use; scalar on request") {
  const std::string chosen = simd_name();
  const auto have = runnable_isas();
  if (have.empty())
    CHECK(chosen == "scalar");
  else
    CHECK(chosen == have.front());
  set_simd(Simd::scalar);
  CHECK(simd_name() == "scalar");
  set_simd(Simd::automatic);
  CHECK(simd_name() == chosen);
}
