#include "systems/friction_projection.hpp"

#include "engine/parallel.hpp"
#include "kernels/dispatch.hpp"

namespace av::sys {

// coulomb_tangential over the slots, vectorized (kernels/dispatch.hpp); the scalar pass is the
// same formula with T = double, and both give the same bits.
void friction_projection(const FrictionParams& prm, World& w) {
  ContactStore& c = w.contacts;
  kern::ContactColumns cols;
  cols.xi_t = c.xi_t.data();
  cols.vt = c.vt.data();
  cols.fn = c.fn.data();
  cols.overlap = c.overlap.data();
  cols.ft = c.ft.data();
  cols.sliding = c.sliding.data();
  kern::ContactConstants k;
  k.k_t = prm.k_t;
  k.eta_t = prm.eta_t;
  k.mu = prm.mu;
  k.k_n = prm.k_n;
  k.dt = w.dt;
  k.law = prm.law;
  k.advance_history = prm.advance_history;
  parallel_blocks(c.size(),
                  [&](std::size_t b, std::size_t e) { kern::run_friction_pass(cols, k, b, e); });
}

kern::FrictionLaw friction_law(const SceneConfig& scene) {
  using L = kern::FrictionLaw;
  const SceneConfig::Contact& c = scene.contact;
  L law;
  law.velocity = c.tangential_velocity == "peculiar" ? L::Velocity::peculiar : L::Velocity::full;
  law.slip_test = c.slip_test == "elastic" ? L::SlipTest::elastic : L::SlipTest::trial;
  law.cap = c.cap == "elastic" ? L::Cap::elastic : L::Cap::full;
  law.direction = c.slide_direction == "velocity" ? L::Direction::velocity : L::Direction::force;
  law.history = c.slide_history == "freeze" ? L::History::freeze
                : c.slide_history == "grow" ? L::History::grow
                                            : L::History::rescale;
  law.slide_dashpot = c.slide_dashpot;
  return law;
}

std::string describe_law(const kern::FrictionLaw& law) {
  using L = kern::FrictionLaw;
  if (law.standard())
    return "standard";
  std::string s;
  auto add = [&s](const std::string& part) { s += (s.empty() ? "" : ", ") + part; };
  if (law.velocity == L::Velocity::peculiar)
    add("tangential_velocity=peculiar");
  if (law.slip_test == L::SlipTest::elastic)
    add("slip_test=elastic");
  if (law.cap == L::Cap::elastic)
    add("cap=elastic");
  if (law.direction == L::Direction::velocity)
    add("slide_direction=velocity");
  if (law.history == L::History::freeze)
    add("slide_history=freeze");
  if (law.history == L::History::grow)
    add("slide_history=grow");
  if (!law.slide_dashpot)
    add("slide_dashpot=false");
  return s;
}

} // namespace av::sys
