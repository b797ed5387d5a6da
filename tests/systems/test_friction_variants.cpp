// The open conventions of the tangential law (kern::FrictionLaw, SPEC "Conventions under
// study"), each driven alone: a single contact through stick, slip, a sudden unloading and
// release; a sliding oblique collision; the peculiar loading under pure affine shear; masses
// proportional to area in a head-on collision. The standard law is checked to be what the
// variant formula gives with its defaults, bit for bit.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "support/tiny_world.hpp"
#include "systems/contact_force.hpp"
#include "systems/packing.hpp"
#include "systems/plan.hpp"

using namespace av;
using Law = kern::FrictionLaw;

namespace {

/// Every variant studied, one convention changed at a time, plus two combinations.
struct Named {
  std::string name;
  Law law;
};
std::vector<Named> variants() {
  std::vector<Named> v;
  v.push_back({"standard", Law{}});
  Law l;
  l.slip_test = Law::SlipTest::elastic;
  v.push_back({"slip_test=elastic", l});
  l = Law{};
  l.cap = Law::Cap::elastic;
  v.push_back({"cap=elastic", l});
  l = Law{};
  l.direction = Law::Direction::velocity;
  v.push_back({"slide_direction=velocity", l});
  l = Law{};
  l.history = Law::History::freeze;
  v.push_back({"slide_history=freeze", l});
  l = Law{};
  l.history = Law::History::grow;
  v.push_back({"slide_history=grow", l});
  l = Law{};
  l.slide_dashpot = false;
  v.push_back({"slide_dashpot=false", l});
  l = Law{};
  l.velocity = Law::Velocity::peculiar;
  v.push_back({"tangential_velocity=peculiar", l});
  l = Law{};
  l.slip_test = Law::SlipTest::elastic;
  l.cap = Law::Cap::elastic;
  l.direction = Law::Direction::velocity;
  v.push_back({"elastic test and cap, dynamic direction", l});
  l = Law{};
  l.velocity = Law::Velocity::peculiar;
  l.history = Law::History::freeze;
  l.slide_dashpot = true;
  v.push_back({"peculiar, frozen", l});
  return v;
}

struct Expect {
  double ft, xi;
  bool sliding;
};

/// The variant's rule restated plainly (SPEC "Conventions under study"), from the history
/// before the step, for a touching pair.
Expect rule(const Law& law, double xi0, double vt, double fn, double overlap, double k_n,
            double k_t, double eta_t, double mu, double dt) {
  const double xi = xi0 + vt * dt;
  const double elastic = -k_t * xi;
  const double trial = elastic - eta_t * vt;
  const double cap = law.cap == Law::Cap::elastic ? mu * k_n * overlap : mu * std::abs(fn);
  const double tested = law.slip_test == Law::SlipTest::elastic ? elastic : trial;
  if (std::abs(tested) <= cap)
    return {trial, xi, false};
  const double sense = law.direction == Law::Direction::velocity && vt != 0 ? -vt : tested;
  const double f = std::copysign(cap, sense);
  double slid = xi;
  // The rescale makes the tested force equal the sliding force.
  if (law.history == Law::History::rescale)
    slid = law.slide_dashpot && law.slip_test == Law::SlipTest::trial ? -(f + eta_t * vt) / k_t
                                                                      : -f / k_t;
  else if (law.history == Law::History::freeze)
    slid = xi0;
  return {f, slid, true};
}

} // namespace

TEST_CASE("the variant formula with the standard conventions is the standard law, bit for bit") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const kern::LawMasks<double> m(Law{}, true);
  int sliding = 0;
  for (int q = 0; q < 20000; ++q) {
    const double xi0 = (q % 2 ? 1e-2 : 1e-4) * u(rng), vt = 1e-3 * u(rng);
    const double overlap = 0.02 * u(rng), fn = 5e-4 * u(rng);
    const double k = 0.0254515, dt = 0.1, mu = 0.1;
    const auto ref = kern::coulomb_tangential(xi0 + vt * dt, vt, fn, overlap, k, k, mu);
    const auto var = kern::tangential_variant(xi0, vt, fn, overlap, k, k, k, mu, dt, m);
    REQUIRE(ref.ft == var.ft);
    REQUIRE(ref.xi == var.xi);
    REQUIRE(ref.sliding == var.sliding);
    sliding += ref.sliding > 0.5;
  }
  CHECK(sliding > 2000);
  CHECK(sliding < 18000);
}

TEST_CASE("each law variant drives one contact through stick, slip, unloading and release") {
  const double k = 0.02, eta = 0.02, mu = 0.3, v = 1e-3;
  const sys::NormalForceParams nf{.k_n = k, .eta_n = eta};
  for (const Named& nv : variants()) {
    CAPTURE(nv.name);
    const Law& law = nv.law;
    // j at the origin, i above it with overlap 0.02: n = (0, 1), t = (-1, 0). i's contact
    // point moves along -t when i moves in +x, so vt = -vx. An approach velocity vy < 0 makes
    // the normal dashpot push (|f_n| > k_n xi), which tells the elastic cap from the full one.
    World w = test::tiny_world(10.0, {{0.0, 0.98, 0.5}, {0.0, 0.0, 0.5}});
    w.particles.vy[0] = -2e-3;
    const sys::TangentialForceParams fp{
        .k_t = k, .eta_t = eta, .mu = mu, .law = law, .k_n = k, .advance_history = true};
    const bool deferred =
        test::model(test::paper_constants(), mu, law).needs_any(need_history_in_projection);
    const bool peculiar = law.velocity == Law::Velocity::peculiar;
    double xi_before = 0;
    int stick_steps = -1, step_no = 0;
    double last_stick_xi = 0;
    auto step = [&](double vx, double dx, double dy) {
      w.particles.vx[0] = vx;
      w.particles.x[0] += dx;
      w.particles.y[0] += dy;
      sys::contact_update(
          {.frictional = true, .advance_history = !deferred, .peculiar_tangential = peculiar}, w);
      sys::normal_force(nf, w);
      sys::tangential_force(fp, w);
      const ContactStore& c = w.contacts;
      REQUIRE(c.size() == 1);
      REQUIRE(c.overlap[0] > 0);
      const Expect e = rule(law, xi_before, c.vt[0], c.fn[0], c.overlap[0], k, k, eta, mu, w.dt);
      CHECK(c.ft[0] == doctest::Approx(e.ft).epsilon(1e-13).scale(1e-300));
      CHECK(c.xi_t[0] == doctest::Approx(e.xi).epsilon(1e-13).scale(1e-300));
      REQUIRE(static_cast<bool>(c.sliding[0]) == e.sliding);
      const double cap =
          law.cap == Law::Cap::elastic ? mu * k * c.overlap[0] : mu * std::abs(c.fn[0]);
      if (c.sliding[0]) {
        CHECK(std::abs(c.ft[0]) == doctest::Approx(cap).epsilon(1e-14).scale(0));
        if (law.history == Law::History::freeze)
          CHECK(c.xi_t[0] == xi_before);
        if (law.history == Law::History::grow)
          CHECK(c.xi_t[0] - xi_before == doctest::Approx(c.vt[0] * w.dt).epsilon(1e-9).scale(0));
        const bool spring_alone = !law.slide_dashpot || law.slip_test == Law::SlipTest::elastic;
        if (law.history == Law::History::rescale && spring_alone)
          CHECK(-k * c.xi_t[0] == doctest::Approx(c.ft[0]).epsilon(1e-14).scale(0));
        if (law.history == Law::History::rescale && !spring_alone)
          CHECK(-k * c.xi_t[0] - eta * c.vt[0] == doctest::Approx(c.ft[0]).epsilon(1e-12).scale(0));
        if (stick_steps < 0)
          stick_steps = step_no;
      } else {
        CHECK(c.ft[0] == doctest::Approx(-k * c.xi_t[0] - eta * c.vt[0]).epsilon(1e-14).scale(0));
        last_stick_xi = c.xi_t[0];
      }
      xi_before = c.xi_t[0];
      ++step_no;
      return c.ft[0];
    };

    // Stick, then slip: the drive at vx = v loads the spring by v dt a step.
    for (int s = 0; s < 150; ++s)
      step(v, v * w.dt, 0.0);
    REQUIRE(stick_steps > 0);
    // Sticking ends when the tested force reaches the cap: trial = k v dt s + eta v against
    // mu |f_n| (f_n = k xi + eta |v_n|, or k xi for the elastic cap); the elastic test drops
    // the eta v term, so it sticks eta / (k dt) = 10 steps longer.
    const double fn_full = k * 0.02 + eta * 2e-3;
    const double cap0 = law.cap == Law::Cap::elastic ? mu * k * 0.02 : mu * fn_full;
    const double dash = law.slip_test == Law::SlipTest::elastic ? 0.0 : eta * v;
    const double expected_stick = (cap0 - dash) / (k * v * w.dt);
    INFO("stick steps " << stick_steps << ", expected about " << expected_stick);
    CHECK(std::abs(stick_steps - expected_stick) <= 2.0);
    if (law.history == Law::History::freeze)
      CHECK(xi_before == last_stick_xi); // frozen since the last sticking step
    if (law.history == Law::History::grow)
      CHECK(std::abs(xi_before) > 2.0 * std::abs(last_stick_xi)); // grew on while sliding

    // Sudden unloading with a slow reversal: the overlap halves (the cap with it) while i's
    // contact point creeps back along +t (vt > 0). The spring still pulls as before, so the
    // force-directed variants slide along the spring (f_t > 0), the dynamic-friction one
    // against the creep (f_t < 0). The frozen and grown histories are far beyond the cap.
    const double ft = step(-v / 10, -v / 10 * w.dt, 0.01);
    CHECK(w.contacts.sliding[0] == 1);
    if (law.direction == Law::Direction::velocity)
      CHECK(ft < 0);
    else
      CHECK(ft > 0);

    // Release: separate the pair. The history is erased, the forces vanish.
    w.particles.y[0] = 1.2;
    sys::contact_update(
        {.frictional = true, .advance_history = !deferred, .peculiar_tangential = peculiar}, w);
    sys::normal_force(nf, w);
    sys::tangential_force(fp, w);
    CHECK(w.contacts.overlap[0] < 0);
    CHECK(w.contacts.xi_t[0] == 0.0);
    CHECK(w.contacts.ft[0] == 0.0);
    CHECK(w.contacts.fn[0] == 0.0);
    CHECK(w.contacts.sliding[0] == 0);
  }
}

TEST_CASE("a sliding oblique collision: the tangential impulse is the sum of the capped forces") {
  // Two disks meet head-on along x with a large opposite y velocity: the contact slides from
  // first touch to release (the spring passes the cap in the first step, so the elastic test
  // slides too), and every variant's tangential impulse
  // is mu times the sum of its cap (|f_n|, or k_n xi for the elastic cap) over the steps.
  const Derived d = test::paper_constants();
  const double mu = 0.05, v0 = 0.01, w0 = 0.015;
  for (const Named& nv : variants()) {
    CAPTURE(nv.name);
    // They touch after 10 t0, when their y offsets have closed: the collision is central then.
    World w =
        test::tiny_world(20.0, {{-0.6, -0.15, 0.5, v0, w0}, {0.6, 0.15, 0.5, -v0, -w0}}, 0.3, 0.05);
    const auto st = test::stepper(d, mu, nv.law);
    st.forces(w, false);
    double cap_sum = 0, ft_sum = 0, vt_first = 0, vt_last = 0;
    int touching = 0, slid = 0;
    bool was = false, done = false;
    for (int s = 0; s < 20000 && !done; ++s) {
      st.step(w);
      const ContactStore& c = w.contacts;
      const bool t = c.size() > 0 && c.overlap[0] > 0;
      if (t) {
        ++touching;
        slid += c.sliding[0];
        cap_sum +=
            nv.law.cap == Law::Cap::elastic ? mu * d.k_n * c.overlap[0] : mu * std::abs(c.fn[0]);
        ft_sum += c.ft[0];
        // The sliding velocity at the contact now (the fused pass of the standard law stores
        // no vt; the separate projection's vt is the one predicted to the step's end).
        const ParticleStore& p = w.particles;
        const std::uint32_t i = c.i[0], j = c.j[0];
        const auto [dx, dy] = sys::slot_separation(w, 0);
        const double vt = kern::pair_geometry(dx, dy, p.radius[i], p.radius[j], p.vx[i] - p.vx[j],
                                              p.vy[i] - p.vy[j], p.omega[i], p.omega[j], 0.0)
                              .vt;
        if (touching == 1)
          vt_first = vt;
        vt_last = vt;
      }
      done = was && !t;
      was = was || t;
    }
    REQUIRE(done);
    // The force opposes the sliding all along: the relative sliding velocity has slowed.
    CHECK(std::abs(ft_sum) == doctest::Approx(cap_sum).epsilon(1e-12).scale(0));
    CHECK(std::abs(vt_last) < std::abs(vt_first));
    CHECK(vt_first * ft_sum < 0);
  }
}

TEST_CASE("peculiar loading: pure affine shear loads no tangential spring") {
  // i straight above j, touching, both at rest in the peculiar frame: with the full relative
  // velocity the streaming part loads the spring by d * strain_step a step (test_friction);
  // with the peculiar one nothing does, and a peculiar velocity loads it by v dt exactly.
  const double d = 0.98, strain_step = 1e-5;
  Law law;
  law.velocity = Law::Velocity::peculiar;
  for (double vx : {0.0, 2e-4}) {
    CAPTURE(vx);
    World w = test::tiny_world(10.0, {{0.0, d, 0.5, vx}, {0.0, 0.0, 0.5}});
    w.strain_step = strain_step;
    w.box.shear_rate = strain_step / w.dt;
    const sys::TangentialForceParams fp{.k_t = 0.02, .eta_t = 0.02, .mu = 10.0, .law = law};
    double prev = 0;
    for (int s = 0; s < 5; ++s) {
      sys::contact_update(
          {.frictional = true, .advance_history = true, .peculiar_tangential = true}, w);
      sys::normal_force({.k_n = 0.02, .eta_n = 0.02}, w);
      sys::tangential_force(fp, w);
      CHECK(w.contacts.xi_t[0] - prev == doctest::Approx(-vx * w.dt).epsilon(1e-12).scale(1e-300));
      CHECK(w.contacts.vt[0] == doctest::Approx(-vx).scale(1e-300));
      prev = w.contacts.xi_t[0];
    }
  }
}

TEST_CASE("masses proportional to area: m = d^2, I = m d^2/8, and the pair restitution") {
  // A head-on collision of two disks of masses m_i, m_j: reduced mass m* = m_i m_j/(m_i+m_j),
  // e = exp(-pi gamma / omega_d), gamma = eta_n / (2 m*), omega_d^2 = k_n/m* - gamma^2.
  SceneConfig s;
  s.particles.mass = "area";
  const Derived d = derive(s);
  for (auto radii :
       {std::pair{d.d_large / 2, d.d_large / 2}, std::pair{d.d_small / 2, d.d_large / 2}}) {
    const double ri = radii.first, rj = radii.second, v0 = 0.01, dt = 0.01;
    World w =
        test::tiny_world(20.0, {{-ri - 0.05, 0.0, ri, v0}, {rj + 0.05, 0.0, rj, -v0}}, 0.3, dt);
    sys::assign_masses(s, w);
    const double mi = 1.0 / w.particles.inv_mass[0], mj = 1.0 / w.particles.inv_mass[1];
    CHECK(mi == doctest::Approx(4 * ri * ri));
    CHECK(1.0 / w.particles.inv_inertia[0] == doctest::Approx(mi * 4 * ri * ri / 8));
    const auto st = test::stepper(d, 0.0);
    st.forces(w, false);
    bool was = false, done = false;
    for (int q = 0; q < 100000 && !done; ++q) {
      st.step(w);
      const bool t = w.contacts.size() > 0 && w.contacts.overlap[0] > 0;
      done = was && !t;
      was = was || t;
    }
    REQUIRE(done);
    const double ms = mi * mj / (mi + mj);
    const double gamma = d.eta_n / (2 * ms), wd = std::sqrt(d.k_n / ms - gamma * gamma);
    const double e_expected = std::exp(-std::numbers::pi * gamma / wd);
    const double e = (w.particles.vx[1] - w.particles.vx[0]) / (2 * v0);
    INFO("m_i " << mi << " m_j " << mj << " e " << e << " expected " << e_expected);
    CHECK(std::abs(e - e_expected) < 1.5e-3);
    // Momentum with unequal masses.
    CHECK(mi * w.particles.vx[0] + mj * w.particles.vx[1] ==
          doctest::Approx(mi * v0 - mj * v0).scale(1e-3));
  }
}

TEST_CASE("law keys: named choices, clear errors, the plan names the variant") {
  SceneConfig s;
  CHECK(contact_model(s).describe() == "standard");
  s.contact.slip_test = "elastic";
  s.contact.slide_direction = "velocity";
  validate(s);
  const ContactModel m = contact_model(s);
  CHECK(m.friction.slip_test == Law::SlipTest::elastic);
  CHECK(m.friction.direction == Law::Direction::velocity);
  CHECK(m.describe() == "slip_test=elastic, slide_direction=velocity");
  const sys::Plan plan = sys::make_plan(s, derive(s), nullptr);
  const std::string text = sys::describe_plan(plan);
  CHECK(text.find("law: slip_test=elastic, slide_direction=velocity") != std::string::npos);
  CHECK(text.find("history advanced by tangential_force") != std::string::npos);

  SceneConfig bad;
  bad.contact.cap = "elastc";
  try {
    validate(bad);
    FAIL("accepted a misspelt cap");
  } catch (const SceneError& e) {
    CHECK(e.key() == "contact.cap");
    CHECK(std::string(e.what()).find("must be one of full, elastic") != std::string::npos);
  }
  SceneConfig bad2;
  bad2.contact.slide_dashpot = false;
  bad2.contact.slide_history = "freeze";
  CHECK_THROWS_AS(validate(bad2), SceneError);
  SceneConfig bad3;
  bad3.particles.mass = "volume";
  CHECK_THROWS_AS(validate(bad3), SceneError);
  SceneConfig bad4;
  bad4.analysis.size_unit = "kn";
  CHECK_THROWS_AS(validate(bad4), SceneError);
}
