// The contact model's parts (kernels/laws/, engine/contact_model.cpp), each driven alone on two
// disks against an analytic answer: the Hertz collision time and its v^(-1/5) law, the
// restitution of its viscoelastic damping, Mindlin's tangential stiffness, the elastic cap
// under Hertz; the registry's declared needs against the kernels' own predicates; the
// combinations the model refuses and the law's stability limit.
#include <cmath>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "engine/contact_model.hpp"
#include "support/scene_runner.hpp"
#include "support/tiny_world.hpp"
#include "systems/contact_force.hpp"
#include "systems/stress.hpp"

using namespace av;

namespace {

/// Constants with k_n and eta_n given (k_t = k_n, eta_t = eta_n).
Derived constants(double k_n, double eta_n) {
  Derived d = test::paper_constants();
  d.k_n = d.k_t = k_n;
  d.eta_n = d.eta_t = eta_n;
  return d;
}

struct Collision {
  double restitution;
  double contact_time;
};

/// Two equal disks (d = 1, m = 1: R_eff = 1/4, m_eff = 1/2) meeting head on at relative speed v
/// under the Hertz law, frictionless, from 0.001 d0 apart.
Collision hertz_collision(double k_n, double eta_n, double v, double dt) {
  World w = test::tiny_world(
      20.0, {{-0.5005, 0.0, 0.5, 0.5 * v, 0.0}, {0.5005, 0.0, 0.5, -0.5 * v, 0.0}}, 0.3, dt);
  const test::Stepper st{test::model(constants(k_n, eta_n), 0.0, {}, kern::NormalLaw::hertz),
                         false};
  st.forces(w, false);
  std::int64_t touching = 0;
  bool was = false, done = false;
  for (int s = 0; s < 2000000 && !done; ++s) {
    st.step(w);
    const bool t = w.contacts.size() > 0 && w.contacts.overlap[0] > 0;
    touching += t;
    done = was && !t;
    was = was || t;
  }
  REQUIRE(done);
  const ParticleStore& p = w.particles;
  return {(p.vx[1] - p.vx[0]) / v, static_cast<double>(touching) * dt};
}

/// Two disks of radius 0.5 overlapping by `overlap`, at rest, with tangential history xi.
World pressed(double overlap, double xi) {
  World w = test::tiny_world(20.0, {{0.0, 0.0, 0.5}, {0.0, 1.0 - overlap, 0.5}});
  REQUIRE(w.contacts.size() == 1);
  w.contacts.xi_t.assign(1, xi);
  return w;
}

/// One force evaluation (no step) with the model's pipeline; returns slot 0's (f_n, f_t).
std::pair<double, double> forces_of(const ContactModel& m, World& w) {
  sys::run_contact_steps(sys::contact_steps(m, true, false), w);
  return {w.contacts.fn[0], w.contacts.ft[0]};
}

} // namespace

TEST_CASE(
    "Hertz: the undamped collision time is 3.218 (m_eff / (k_n sqrt(R_eff)))^(2/5) v^(-1/5)") {
  const double k_n = 1.0, r_eff = 0.25, m_eff = 0.5, dt = 0.005;
  std::vector<double> lv, lt;
  for (const double v : {1e-3, 1e-2, 1e-1}) {
    CAPTURE(v);
    const Collision c = hertz_collision(k_n, 0.0, v, dt);
    const double expected = hertz_collision_time(k_n, r_eff, m_eff, v);
    // Counted in steps: within a step or two of t_c (1000 to 2600 steps here).
    CHECK(c.contact_time == doctest::Approx(expected).epsilon(2.0 * dt / expected));
    CHECK(c.restitution == doctest::Approx(1.0).epsilon(1e-5)); // undamped: elastic
    lv.push_back(std::log(v));
    lt.push_back(std::log(c.contact_time));
  }
  // The prefactor of the closed form: 2 (5/4)^(2/5) (2/5) B(2/5, 1/2) = 3.2180.
  CHECK(hertz_collision_time(1.0, 1.0, 1.0, 1.0) == doctest::Approx(3.2180).epsilon(1e-4));
  const double slope = (lt[2] - lt[0]) / (lv[2] - lv[0]);
  CHECK(slope == doctest::Approx(-0.2).epsilon(5e-3));
}

TEST_CASE("Hertz: the viscoelastic damping's restitution, 1 - e = 1.15344 (eta_n/k_n) rho^(2/5) "
          "v^(1/5)") {
  // To first order in the damping (Schwager and Poeschel, Phys. Rev. E 57, 650 (1998)), with
  // rho = k_n sqrt(R_eff) / m_eff: the work of the dashpot over the elastic trajectory gives
  // 1 - e = 2 (5/4)^(3/5) (2/5) B(3/5, 3/2) (eta_n/k_n) rho^(2/5) v^(1/5), whose number is
  // 1.15344; the next order is -C2 q^2 with C2 = 0.79826 (q the product; Ramirez, Poeschel,
  // Brilliantov and Schwager, Phys. Rev. E 60, 4465 (1999)), 0.2 to 0.45% of 1 - e here, and
  // the order after it ~q^3, below 1e-4 of 1 - e.
  const double k_n = 1.0, eta_n = 0.01, rho = k_n * std::sqrt(0.25) / 0.5;
  const double c1 = 2.0 * std::pow(1.25, 0.6) * 0.4 *
                    std::exp(std::lgamma(0.6) + std::lgamma(1.5) - std::lgamma(2.1));
  CHECK(c1 == doctest::Approx(1.15344).epsilon(1e-5));
  for (const double v : {1e-3, 1e-2, 1e-1}) {
    CAPTURE(v);
    const double q = eta_n / k_n * std::pow(rho, 0.4) * std::pow(v, 0.2);
    const Collision c = hertz_collision(k_n, eta_n, v, 0.005);
    CHECK(1.0 - c.restitution == doctest::Approx(c1 * q).epsilon(0.01));
    CHECK(1.0 - c.restitution == doctest::Approx(c1 * q - 0.79826 * q * q).epsilon(5e-4));
  }
}

TEST_CASE("Hertz and Mindlin at a contact at rest: f_n = k_n sqrt(R xi) xi, f_t = -k_t sqrt(R "
          "xi) xi_t") {
  const Derived d = constants(0.5, 0.5);
  const double r_eff = 0.25, xi_t = 1e-4, mu = 0.5;
  using Law = kern::FrictionLaw;
  Law velocity_law; // a convention with its own projection, which reads the radii itself
  velocity_law.direction = Law::Direction::velocity;
  for (const Law& law : {Law{}, velocity_law})
    for (const double overlap : {0.01, 0.04}) {
      CAPTURE(overlap);
      const double a = std::sqrt(r_eff * overlap);
      World w = pressed(overlap, xi_t);
      const auto [fn, ft] = forces_of(
          test::model(d, mu, law, kern::NormalLaw::hertz, kern::TangentialStiffness::mindlin), w);
      CHECK(fn == doctest::Approx(d.k_n * a * overlap).epsilon(1e-14));
      CHECK(ft == doctest::Approx(-d.k_t * a * xi_t).epsilon(1e-14));
      // Hertz with the constant tangential stiffness: the same f_n, f_t = -k_t xi_t.
      World c = pressed(overlap, xi_t);
      const auto [fn_c, ft_c] = forces_of(test::model(d, mu, law, kern::NormalLaw::hertz), c);
      CHECK(fn_c == fn);
      CHECK(ft_c == doctest::Approx(-d.k_t * xi_t).epsilon(1e-14));
    }
}

TEST_CASE("Hertz: the caps are mu |f_n| and, with cap = elastic, mu k_n sqrt(R xi) xi") {
  const Derived d = constants(0.5, 0.5);
  const double overlap = 0.02, mu = 0.1, a = std::sqrt(0.25 * overlap);
  using Law = kern::FrictionLaw;
  Law elastic;
  elastic.cap = Law::Cap::elastic;
  for (const auto ts : {kern::TangentialStiffness::constant, kern::TangentialStiffness::mindlin}) {
    for (const Law& law : {Law{}, elastic}) {
      World w = pressed(overlap, 0.5); // a history far beyond the cap: the contact slides
      const auto [fn, ft] = forces_of(test::model(d, mu, law, kern::NormalLaw::hertz, ts), w);
      CHECK(w.contacts.sliding[0] == 1);
      // At rest the dashpot is idle: both caps are mu k_n sqrt(R xi) xi = mu f_n.
      CHECK(fn == doctest::Approx(d.k_n * a * overlap).epsilon(1e-14));
      CHECK(std::abs(ft) == doctest::Approx(mu * d.k_n * a * overlap).epsilon(1e-14));
      CHECK(ft < 0);
    }
  }
}

TEST_CASE("the registry: each option's declared needs are what the kernels do with it") {
  for (const ModelRow& row : contact_model_rows())
    for (std::size_t k = 0; k < row.options.size(); ++k) {
      CAPTURE(row.key);
      CAPTURE(row.options[k].name);
      SceneConfig s;
      s.contact.k_n = 1.0; // so that every option is allowed alone (hertz needs k_n)
      s.contact.normal_law = row.key == std::string("tangential_stiffness") ? "hertz" : "linear";
      if (row.text)
        row.text(s) = row.options[k].name;
      else
        row.flag(s) = k == 0;
      validate(s);
      const ContactModel m = contact_model(s);
      const kern::FrictionLaw& law = m.friction;
      CHECK(m.needs_any(need_separate_projection) == !law.standard());
      CHECK(m.needs_any(need_history_in_projection) == !law.standard_projection());
      CHECK(m.needs_any(need_peculiar_vt) ==
            (law.velocity == kern::FrictionLaw::Velocity::peculiar));
      CHECK(m.needs_any(need_radii) ==
            (m.normal != kern::NormalLaw::linear ||
             m.tangential_stiffness != kern::TangentialStiffness::constant));
      // A model built in code (identify) amounts to the same choices and needs.
      ContactModel typed = m;
      typed.identify();
      CHECK(typed.choice == m.choice);
      CHECK(typed.needs == m.needs);
      // The plan names the option (every non-default one; hertz also with mindlin).
      if (k != 0)
        CHECK(m.describe().find(std::string(row.key) + "=" + row.options[k].name) !=
              std::string::npos);
    }
}

TEST_CASE("the model refuses what its parts cannot mean, naming the key") {
  auto refused = [](std::vector<std::string> sets) -> std::string {
    sets.push_back("shear.strain_end=0.1");
    try {
      (void)parse_scene("[particles]\n[contact]\n[shear]\n", sets, "t");
    } catch (const SceneError& e) {
      return e.what();
    }
    return "";
  };
  CHECK(refused({"contact.normal_law=hertz"})
            .find("contact.normal_law: \"hertz\" needs contact.k_n") == 0);
  CHECK(refused({"contact.tangential_stiffness=mindlin"}).find("contact.tangential_stiffness:") ==
        0);
  CHECK(refused({"contact.normal_law=hertz", "contact.k_n=1", "contact.eta_n=0.5",
                 "analysis.size_unit=k_n"})
            .find("contact.normal_law:") == 0);
  CHECK(refused({"contact.normal_law=herz"}).find("must be one of linear, hertz") !=
        std::string::npos);
  CHECK(refused({"contact.normal_law=hertz", "contact.k_n=1", "contact.eta_n=0.5",
                 "contact.tangential_stiffness=mindlin"}) == "");
  // The stability limit under Hertz: 2 / sqrt(2 k) with k = (3/2) k_n sqrt(R_eff xi) of two
  // large disks at xi = d_small / 10 (d_large = 1.1667, d_small = 0.8333 at ratio 1.4).
  const double k = 1.5 * 100.0 * std::sqrt(1.1666666666666667 / 4.0 * 0.08333333333333334);
  const double limit = 2.0 / std::sqrt(2.0 * k);
  CHECK(refused({"contact.normal_law=hertz", "contact.k_n=100", "contact.eta_n=1",
                 "shear.dt=" + std::to_string(1.01 * limit)})
            .find("shear.dt: exceeds the stability limit") == 0);
  CHECK(refused({"contact.normal_law=hertz", "contact.k_n=100", "contact.eta_n=1",
                 "packing.dt=" + std::to_string(0.99 * limit),
                 "shear.dt=" + std::to_string(0.99 * limit)}) == "");
}

TEST_CASE("a Hertz scene with Mindlin friction packs and shears, its plan naming the parts") {
  SceneConfig s = test::small_scene(64, 0.1);
  s.contact.normal_law = "hertz";
  s.contact.tangential_stiffness = "mindlin";
  s.contact.k_n = 0.5;
  s.contact.eta_n = 0.5;
  validate(s);
  const std::string plan = sys::describe_plan(sys::make_plan(s, derive(s), nullptr));
  CHECK(plan.find("law: normal_law=hertz, tangential_stiffness=mindlin") != std::string::npos);
  CHECK(plan.find("Hertz normal spring-dashpot + tangential spring-dashpot") != std::string::npos);
  World w = test::packed(s);
  std::int64_t sliding = 0;
  test::advance(s, w, 2000, [&](const World& x) { sliding += x.obs.sliding; });
  CHECK(w.obs.contacts > 64); // a jammed packing: more contacts than disks
  CHECK(w.obs.pressure > 0.0);
  CHECK(sliding > 0); // the cap was reached somewhere
  for (std::size_t q = 0; q < w.particles.size(); ++q)
    REQUIRE(std::isfinite(w.particles.vx[q]));
}
