#include "engine/contact_model.hpp"

#include <cmath>

namespace av {
namespace {

using Law = kern::FrictionLaw;

std::string choices_of(const std::vector<ModelOption>& options) {
  std::string s;
  for (const ModelOption& o : options) {
    if (!s.empty())
      s += '|';
    s += o.name;
  }
  return s;
}

std::vector<ModelRow> make_rows() {
  constexpr unsigned separate = need_separate_projection;
  constexpr unsigned own_history = need_separate_projection | need_history_in_projection;
  std::vector<ModelRow> rows = {
      {.key = "normal_law",
       .doc = "normal force: linear spring-dashpot k_n xi - eta_n v_n (the paper's), or Hertz "
              "sqrt(R_eff xi) (k_n xi - eta_n v_n) with viscoelastic damping (k_n in m/(d0 "
              "t0^2), eta_n in m/(d0 t0), both set explicitly)",
       .options = {{"linear", "k_n xi - eta_n v_n"},
                   {"hertz", "sqrt(R_eff xi) (k_n xi - eta_n v_n)", need_radii}},
       .text = [](SceneConfig& s) -> std::string& { return s.contact.normal_law; },
       .set = [](ContactModel& m, std::size_t k) { m.normal = static_cast<kern::NormalLaw>(k); },
       .refuse = [](const SceneConfig& s, std::size_t k) -> std::string {
         if (k == 0)
           return {};
         if (!(s.contact.k_n > 0))
           return "\"hertz\" needs contact.k_n > 0 (and contact.eta_n): the restitution of its "
                  "damping depends on the impact velocity, so contact.restitution cannot set them";
         if (s.analysis.size_unit == "k_n")
           return "\"hertz\" gives k_n the units m/(d0 t0^2), so Delta sigma / k_n is a length, "
                  "not the strain analysis.size_unit = \"k_n\" stands for: use stress or pressure";
         return {};
       }},
      {.key = "tangential_stiffness",
       .doc = "tangential spring and dashpot: constant (k_t = kt_over_kn k_n, eta_t = "
              "etat_over_etan eta_n) or Mindlin's, both times sqrt(R_eff xi) (normal_law = hertz)",
       .options = {{"constant", "k_t, eta_t"},
                   {"mindlin", "k_t sqrt(R_eff xi), eta_t sqrt(R_eff xi)", need_radii}},
       .text = [](SceneConfig& s) -> std::string& { return s.contact.tangential_stiffness; },
       .set =
           [](ContactModel& m, std::size_t k) {
             m.tangential_stiffness = static_cast<kern::TangentialStiffness>(k);
           },
       .refuse = [](const SceneConfig& s, std::size_t k) -> std::string {
         if (k == 1 && s.contact.normal_law != "hertz")
           return "\"mindlin\" scales the stiffness with the Hertz contact's radius sqrt(R_eff "
                  "xi): it needs contact.normal_law = \"hertz\"";
         return {};
       }},
      {.key = "tangential_velocity",
       .doc = "what loads the tangential spring and its dashpot: the full relative velocity of "
              "the contact points (peculiar + streaming gamma_dot y_ij) or the peculiar part only",
       .options = {{"full", "peculiar + streaming"},
                   {"peculiar", "peculiar only", separate | need_peculiar_vt}},
       .text = [](SceneConfig& s) -> std::string& { return s.contact.tangential_velocity; },
       .set = [](ContactModel& m,
                 std::size_t k) { m.friction.velocity = static_cast<Law::Velocity>(k); }},
      {.key = "slip_test",
       .doc = "slide when |trial f_t| (spring + dashpot) exceeds the cap, or when the elastic "
              "|k_t xi_t| does",
       .options = {{"trial", "spring + dashpot"}, {"elastic", "spring alone", own_history}},
       .text = [](SceneConfig& s) -> std::string& { return s.contact.slip_test; },
       .set = [](ContactModel& m,
                 std::size_t k) { m.friction.slip_test = static_cast<Law::SlipTest>(k); }},
      {.key = "cap",
       .doc = "Coulomb cap: mu |f_n| with the normal dashpot (full) or mu times the elastic "
              "normal force (elastic: mu k_n xi under the linear law)",
       .options = {{"full", "mu |f_n|"}, {"elastic", "mu k_n xi", own_history}},
       .text = [](SceneConfig& s) -> std::string& { return s.contact.cap; },
       .set = [](ContactModel& m, std::size_t k) { m.friction.cap = static_cast<Law::Cap>(k); }},
      {.key = "slide_direction",
       .doc = "sliding force along the tested force (force) or against the sliding velocity "
              "(velocity: -mu |f_n| sign(v_t), dynamic friction)",
       .options = {{"force", "the tested force's"}, {"velocity", "-v_t's", own_history}},
       .text = [](SceneConfig& s) -> std::string& { return s.contact.slide_direction; },
       .set = [](ContactModel& m,
                 std::size_t k) { m.friction.direction = static_cast<Law::Direction>(k); }},
      {.key = "slide_history",
       .doc = "tangential history while sliding: rescaled to the sliding force, frozen at its "
              "value before the step, or left to grow by v_t dt",
       .options = {{"rescale", "to the sliding force"},
                   {"freeze", "its value before the step", own_history},
                   {"grow", "by v_t dt", own_history}},
       .text = [](SceneConfig& s) -> std::string& { return s.contact.slide_history; },
       .set = [](ContactModel& m,
                 std::size_t k) { m.friction.history = static_cast<Law::History>(k); }},
      {.key = "slide_dashpot",
       .doc = "with slide_history = rescale and slip_test = trial: the dashpot is part of the "
              "rescale (-k_t xi - eta_t v_t = f_t) or not (-k_t xi = f_t; the elastic test always "
              "is not)",
       .options = {{"true", "-k_t xi - eta_t v_t = f_t"}, {"false", "-k_t xi = f_t", own_history}},
       .flag = [](SceneConfig& s) -> bool& { return s.contact.slide_dashpot; },
       .set = [](ContactModel& m, std::size_t k) { m.friction.slide_dashpot = k == 0; },
       .refuse = [](const SceneConfig& s, std::size_t k) -> std::string {
         if (k == 1 && (s.contact.slide_history != "rescale" || s.contact.slip_test != "trial"))
           return "false applies to slide_history = \"rescale\" with slip_test = \"trial\" only "
                  "(the other conventions never rescale with the dashpot)";
         return {};
       }},
  };
  for (ModelRow& r : rows)
    r.choices = r.text ? choices_of(r.options) : std::string();
  return rows;
}

/// The option the scene (a copy the row's accessor may bind to) chose in `row`.
std::size_t option_in(const ModelRow& row, SceneConfig& s) {
  if (row.flag)
    return row.flag(s) ? 0 : 1;
  const std::string& v = row.text(s);
  for (std::size_t k = 0; k < row.options.size(); ++k)
    if (v == row.options[k].name)
      return k;
  throw SceneError(std::string("contact.") + row.key, "unknown option \"" + v + "\"");
}

} // namespace

const std::vector<ModelRow>& contact_model_rows() {
  static const std::vector<ModelRow> rows = make_rows();
  return rows;
}

std::size_t chosen_option(const ModelRow& row, const SceneConfig& scene) {
  SceneConfig s = scene;
  return option_in(row, s);
}

void validate_contact_model(const SceneConfig& scene) {
  SceneConfig s = scene;
  for (const ModelRow& r : contact_model_rows())
    if (r.refuse)
      if (const std::string why = r.refuse(scene, option_in(r, s)); !why.empty())
        throw SceneError(std::string("contact.") + r.key, why);
}

ContactModel contact_model(const SceneConfig& scene) {
  ContactModel m;
  SceneConfig s = scene;
  for (const ModelRow& r : contact_model_rows()) {
    const std::size_t k = option_in(r, s);
    r.set(m, k);
    m.needs |= r.options[k].needs;
    m.choice.push_back(k);
  }
  const Derived d = derive(scene);
  m.k_n = d.k_n;
  m.eta_n = d.eta_n;
  m.k_t = d.k_t;
  m.eta_t = d.eta_t;
  m.mu = scene.contact.mu;
  m.clamp_attractive = scene.contact.clamp_attractive;
  return m;
}

ContactModel packing_model(const SceneConfig& scene) {
  ContactModel m = contact_model(scene);
  m.mu = 0.0;
  m.clamp_attractive = true;
  return m;
}

void ContactModel::identify() {
  const auto& rows = contact_model_rows();
  choice.assign(rows.size(), 0);
  needs = 0;
  auto same = [](const ContactModel& a, const ContactModel& b) {
    return a.normal == b.normal && a.tangential_stiffness == b.tangential_stiffness &&
           a.friction == b.friction;
  };
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t k = 0; k < rows[r].options.size(); ++k) {
      ContactModel probe = *this;
      rows[r].set(probe, k); // each row sets its own field: the option that changes nothing
      if (same(probe, *this)) {
        choice[r] = k;
        needs |= rows[r].options[k].needs;
        break;
      }
    }
}

kern::TangentialMode ContactModel::tangential_mode(bool frictional) const {
  if (!frictional)
    return kern::TangentialMode::none;
  if (!needs_any(need_separate_projection))
    return kern::TangentialMode::capped;
  return needs_any(need_peculiar_vt) ? kern::TangentialMode::history_peculiar
                                     : kern::TangentialMode::history;
}

std::string ContactModel::describe() const {
  std::string s;
  const auto& rows = contact_model_rows();
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (choice[r] == 0)
      continue;
    if (!s.empty())
      s += ", ";
    s += rows[r].key;
    s += '=';
    s += rows[r].options[choice[r]].name;
  }
  return s.empty() ? "standard" : s;
}

StabilityLimit stability_limit(const SceneConfig& scene, const Derived& d) {
  if (scene.contact.normal_law != "hertz")
    return {d.k_n, "k_n"};
  const double r_eff = d.d_large / 4.0; // two large disks: R R / (R + R) = R / 2
  const double overlap = 0.1 * d.d_small;
  return {1.5 * d.k_n * std::sqrt(r_eff * overlap),
          "(3/2) k_n sqrt(R_eff xi) of two large disks at xi = d_small / 10"};
}

double hertz_collision_time(double k_n, double r_eff, double m_eff, double v) {
  const double x_max = std::pow(5.0 * m_eff * v * v / (4.0 * k_n * std::sqrt(r_eff)), 0.4);
  // integral_0^1 du / sqrt(1 - u^(5/2)) = (2/5) B(2/5, 1/2)
  const double integral = 0.4 * std::exp(std::lgamma(0.4) + std::lgamma(0.5) - std::lgamma(0.9));
  return 2.0 * x_max / v * integral;
}

} // namespace av
