#include "engine/scene.hpp"

#include "engine/contact_model.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

#include <toml++/toml.h>

namespace av {
namespace {

// ---- the key table ---------------------------------------------------------------------
// Each entry binds a TOML key to a field through a captureless accessor, with its bounds.
using DRef = double& (*)(SceneConfig&);
using IRef = std::int64_t& (*)(SceneConfig&);
using BRef = bool& (*)(SceneConfig&);
using SRef = std::string& (*)(SceneConfig&);

enum class Bound { closed, open, none };
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  Bound lo_kind = Bound::none;
  double hi = std::numeric_limits<double>::infinity();
  Bound hi_kind = Bound::none;
};
constexpr Range any{};
constexpr Range positive{0, Bound::open};
constexpr Range non_negative{0, Bound::closed};
constexpr Range unit_open{0, Bound::open, 1, Bound::open};

struct Entry {
  SceneKey meta;
  std::variant<DRef, IRef, BRef, SRef> ref;
  Range range = any;
};

#define AV_D(expr) [](SceneConfig& s) -> double& { return s.expr; }
#define AV_I(expr) [](SceneConfig& s) -> std::int64_t& { return s.expr; }
#define AV_B(expr) [](SceneConfig& s) -> bool& { return s.expr; }
#define AV_S(expr) [](SceneConfig& s) -> std::string& { return s.expr; }

std::vector<Entry> make_table() {
  std::vector<Entry> t = {
      {{"particles", "n", "1", "number of disks (50:50 binary mixture)"},
       IRef{AV_I(particles.n)},
       {2, Bound::closed}},
      {{"particles", "phi", "1", "area fraction"}, DRef{AV_D(particles.phi)}, unit_open},
      {{"particles", "diameter_ratio", "1", "d_large / d_small; mean diameter is 1"},
       DRef{AV_D(particles.diameter_ratio)},
       {1, Bound::closed}},
      {{"particles", "seed", "1", "seed of the packing generator"},
       IRef{AV_I(particles.seed)},
       non_negative},
      {{"particles", "mass", "-",
        "disk masses while sheared: equal (m = 1) or area (m = (d/d0)^2); I = m d^2/8; the "
        "packing is made with equal masses either way",
        "equal|area"},
       SRef{AV_S(particles.mass)}},
      {{"contact", "restitution", "1", "normal restitution; sets k_n = eta_n with t0 = 1"},
       DRef{AV_D(contact.restitution)},
       {0, Bound::open, 1, Bound::closed}},
      {{"contact", "k_n", "m/t0^2", "normal stiffness; 0 = from restitution"},
       DRef{AV_D(contact.k_n)},
       non_negative},
      {{"contact", "eta_n", "m/t0", "normal damping; 0 with k_n > 0 = undamped"},
       DRef{AV_D(contact.eta_n)},
       non_negative},
      {{"contact", "mu", "1", "Coulomb friction coefficient"},
       DRef{AV_D(contact.mu)},
       non_negative},
      {{"contact", "kt_over_kn", "1", "tangential / normal stiffness"},
       DRef{AV_D(contact.kt_over_kn)},
       positive},
      {{"contact", "etat_over_etan", "1", "tangential / normal damping"},
       DRef{AV_D(contact.etat_over_etan)},
       non_negative},
      {{"contact", "clamp_attractive", "-", "clamp the normal force at f_n >= 0"},
       BRef{AV_B(contact.clamp_attractive)}},
      // the contact model's rows (engine/contact_model.cpp) go here
      {{"packing", "phi_start", "1", "area fraction of the dilute random start"},
       DRef{AV_D(packing.phi_start)},
       unit_open},
      {{"packing", "grow_steps", "steps", "steps over which diameters grow to size"},
       IRef{AV_I(packing.grow_steps)},
       {1, Bound::closed}},
      {{"packing", "relax_steps", "steps", "maximum damped relaxation steps at final phi"},
       IRef{AV_I(packing.relax_steps)},
       non_negative},
      {{"packing", "damping", "1/t0", "background viscous damping rate while packing"},
       DRef{AV_D(packing.damping)},
       non_negative},
      {{"packing", "dt", "t0", "time step while packing"}, DRef{AV_D(packing.dt)}, positive},
      {{"shear", "dt", "t0", "time step"}, DRef{AV_D(shear.dt)}, positive},
      {{"shear", "strain_step", "1", "strain increment per step (0 = no shear)"},
       DRef{AV_D(shear.strain_step)},
       non_negative},
      {{"shear", "strain_end", "1", "total strain (or total steps x strain_step)"},
       DRef{AV_D(shear.strain_end)},
       non_negative},
      {{"shear", "steady_from", "1", "avalanches count when they start beyond this strain"},
       DRef{AV_D(shear.steady_from)},
       non_negative},
      {{"shear", "steps", "steps", "steps to run; 0 = strain_end / strain_step"},
       IRef{AV_I(shear.steps)},
       non_negative},
      {{"shear", "transient_strain_step", "1",
        "strain per step until transient_strain (fast start); 0 = one rate"},
       DRef{AV_D(shear.transient_strain_step)},
       non_negative},
      {{"shear", "transient_strain", "1", "strain sheared at transient_strain_step"},
       DRef{AV_D(shear.transient_strain)},
       non_negative},
      {{"neighbor", "skin", "d0", "Verlet skin"}, DRef{AV_D(neighbor.skin)}, positive},
      {{"output", "path", "-", "run file (HDF5)"}, SRef{AV_S(output.path)}},
      {{"output", "series_every", "steps", "steps between /series samples; 0 = none"},
       IRef{AV_I(output.series_every)},
       non_negative},
      {{"output", "snapshot_every", "1", "strain between snapshots; 0 = final only"},
       DRef{AV_D(output.snapshot_every)},
       non_negative},
      {{"output", "flush_seconds", "s", "wall-clock seconds between flushes"},
       DRef{AV_D(output.flush_seconds)},
       positive},
      {{"output", "checkpoint_every", "steps", "steps between checkpoints; 0 = by time only"},
       IRef{AV_I(output.checkpoint_every)},
       non_negative},
      {{"output", "checkpoint_seconds", "s",
        "wall-clock seconds between checkpoints; 0 = by "
        "steps only"},
       DRef{AV_D(output.checkpoint_seconds)},
       non_negative},
      {{"analysis", "avalanches", "-", "track avalanches online"}, BRef{AV_B(analysis.avalanches)}},
      {{"analysis", "spectrum", "-", "accumulate the drop-rate spectrum online"},
       BRef{AV_B(analysis.spectrum)}},
      {{"analysis", "spectrum_segment", "steps", "Welch segment length"},
       IRef{AV_I(analysis.spectrum_segment)},
       {16, Bound::closed}},
      {{"analysis", "size_unit", "-",
        "unit of avalanche sizes S and drop rates M in avalanche analyze: stress (S = L^2 "
        "Delta sigma in m/t0^2), k_n (Delta sigma / k_n) or pressure (Delta sigma / <p>)",
        "stress|k_n|pressure"},
       SRef{AV_S(analysis.size_unit)}},
      {{"analysis", "capture_min_size", "m d0^2/t0^2",
        "capture the start and end frames of every steady-state avalanche of sigma with S = L^2 "
        "Delta sigma >= this (the unit of /avalanches/total/size) into /events; 0 = no capture"},
       DRef{AV_D(analysis.capture_min_size)},
       non_negative},
      {{"analysis", "capture_events_per_strain", "1/strain",
        "at most this many captured events per unit strain (by start strain); 0 = no cap"},
       IRef{AV_I(analysis.capture_events_per_strain)},
       non_negative},
      {{"analysis", "capture_mib_per_strain", "MiB/strain",
        "at most this many MiB (raw) of captured events per unit strain; 0 = no cap"},
       DRef{AV_D(analysis.capture_mib_per_strain)},
       non_negative},
      {{"effects", "force_all", "-", "schedule every system, needed or not (testing)"},
       BRef{AV_B(effects.force_all)}},
  };
  // The contact model's choices, one entry per registry row, after [contact]'s numbers.
  auto at = std::find_if(t.begin(), t.end(), [](const Entry& e) {
    return std::string_view(e.meta.section) == "packing";
  });
  std::vector<Entry> rows;
  for (const ModelRow& r : contact_model_rows()) {
    Entry e{{"contact", r.key, "-", r.doc, r.text ? r.choices.c_str() : nullptr}, DRef{}};
    if (r.text)
      e.ref = SRef{r.text};
    else
      e.ref = BRef{r.flag};
    rows.push_back(e);
  }
  t.insert(at, rows.begin(), rows.end());
  return t;
}

const std::vector<Entry>& table() {
  static const std::vector<Entry> t = make_table();
  return t;
}

#undef AV_D
#undef AV_I
#undef AV_B
#undef AV_S

std::string full_key(const SceneKey& k) {
  return std::string(k.section) + "." + k.key;
}

// Choices are written "a|b|c" in the table.
std::vector<std::string_view> split_choices(std::string_view choices) {
  std::vector<std::string_view> out;
  for (std::size_t start = 0; start <= choices.size();) {
    const std::size_t bar = std::min(choices.find('|', start), choices.size());
    out.push_back(choices.substr(start, bar - start));
    start = bar + 1;
  }
  return out;
}

bool is_choice(std::string_view choices, std::string_view v) {
  const auto all = split_choices(choices);
  return std::find(all.begin(), all.end(), v) != all.end();
}

std::string choice_list(std::string_view choices) {
  std::string out;
  for (std::string_view c : split_choices(choices))
    out += (out.empty() ? "" : ", ") + std::string(c);
  return out;
}

std::string format_number(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

void check_range(const Entry& e, double v) {
  const std::string key = full_key(e.meta);
  if (!std::isfinite(v))
    throw SceneError(key, "must be a finite number, got " + format_number(v));
  const Range& r = e.range;
  const bool lo_bad =
      (r.lo_kind == Bound::closed && v < r.lo) || (r.lo_kind == Bound::open && v <= r.lo);
  const bool hi_bad =
      (r.hi_kind == Bound::closed && v > r.hi) || (r.hi_kind == Bound::open && v >= r.hi);
  if (lo_bad || hi_bad) {
    std::string want = "must be";
    if (r.lo_kind != Bound::none)
      want += (r.lo_kind == Bound::open ? " > " : " >= ") + format_number(r.lo);
    if (r.lo_kind != Bound::none && r.hi_kind != Bound::none)
      want += " and";
    if (r.hi_kind != Bound::none)
      want += (r.hi_kind == Bound::open ? " < " : " <= ") + format_number(r.hi);
    throw SceneError(key, want + ", got " + format_number(v));
  }
}

const char* type_name(const toml::node& n) {
  switch (n.type()) {
  case toml::node_type::string:
    return "a string";
  case toml::node_type::integer:
    return "an integer";
  case toml::node_type::floating_point:
    return "a float";
  case toml::node_type::boolean:
    return "a boolean";
  case toml::node_type::table:
    return "a table";
  case toml::node_type::array:
    return "an array";
  default:
    return "a date/time";
  }
}

// Stores node `n` into the field of `e`, checking its type.
void assign(const Entry& e, const toml::node& n, SceneConfig& s) {
  const std::string key = full_key(e.meta);
  std::visit(
      [&](auto ref) {
        using R = decltype(ref);
        if constexpr (std::is_same_v<R, DRef>) {
          if (auto v = n.value_exact<double>())
            ref(s) = *v;
          else if (auto iv = n.value_exact<std::int64_t>())
            ref(s) = static_cast<double>(*iv);
          else
            throw SceneError(key, std::string("expected a number, got ") + type_name(n));
        } else if constexpr (std::is_same_v<R, IRef>) {
          if (auto v = n.value_exact<std::int64_t>())
            ref(s) = *v;
          else
            throw SceneError(key, std::string("expected an integer, got ") + type_name(n));
        } else if constexpr (std::is_same_v<R, BRef>) {
          if (auto v = n.value_exact<bool>())
            ref(s) = *v;
          else
            throw SceneError(key, std::string("expected true or false, got ") + type_name(n));
        } else {
          if (auto v = n.value_exact<std::string>())
            ref(s) = *v;
          else
            throw SceneError(key, std::string("expected a string, got ") + type_name(n));
        }
      },
      e.ref);
}

const Entry* find_entry(std::string_view section, std::string_view key) {
  for (const auto& e : table())
    if (section == e.meta.section && key == e.meta.key)
      return &e;
  return nullptr;
}

bool known_section(std::string_view section) {
  for (const auto& e : table())
    if (section == e.meta.section)
      return true;
  return false;
}

// Parses the right-hand side of an override as a TOML value; a bare word is a string.
toml::table parse_override_value(const std::string& key, const std::string& value) {
  try {
    return toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    toml::table t;
    t.insert("v", value);
    (void)key;
    return t;
  }
}

void apply_table(const toml::table& root, SceneConfig& s) {
  for (const auto& [section, node] : root) {
    const std::string sec(section.str());
    if (!known_section(sec))
      throw SceneError(sec, "unknown section");
    const toml::table* t = node.as_table();
    if (!t)
      throw SceneError(sec, std::string("expected a table [") + sec + "], got " + type_name(node));
    for (const auto& [key, value] : *t) {
      const Entry* e = find_entry(sec, key.str());
      if (!e)
        throw SceneError(sec + "." + std::string(key.str()), "unknown key");
      assign(*e, value, s);
    }
  }
}

// Sections a scene file must state (the rest may default).
constexpr const char* required_sections[] = {"particles", "contact", "shear"};

} // namespace

Derived derive(const SceneConfig& s) {
  Derived d{};
  if (s.contact.k_n > 0) {
    d.k_n = s.contact.k_n;
    d.eta_n = s.contact.eta_n;
  } else {
    // e = exp(-pi / sqrt(2 k_n / eta_n^2 - 1)) with eta_n = k_n (t0 = 1, m = 1):
    // k_n = eta_n = 2 / ((pi / ln(1/e))^2 + 1). SPEC "Contact law".
    const double a = std::numbers::pi / std::log(1.0 / s.contact.restitution);
    d.k_n = d.eta_n = 2.0 / (a * a + 1.0);
  }
  d.k_t = s.contact.kt_over_kn * d.k_n;
  d.eta_t = s.contact.etat_over_etan * d.eta_n;
  const double r = s.particles.diameter_ratio;
  d.d_small = 2.0 / (1.0 + r);
  d.d_large = r * d.d_small;
  const double n = static_cast<double>(s.particles.n);
  // Half the disks of each species: L^2 = N pi (d_s^2 + d_l^2) / (8 phi).
  d.box_length = std::sqrt(n * std::numbers::pi * (d.d_small * d.d_small + d.d_large * d.d_large) /
                           (8.0 * s.particles.phi));
  // Reduced mass m/2 with m = 1: omega_d^2 = 2 k_n - eta_n^2.
  const double w2 = 2.0 * d.k_n - d.eta_n * d.eta_n;
  d.collision_time =
      w2 > 0 ? std::numbers::pi / std::sqrt(w2) : std::numeric_limits<double>::infinity();
  // The Hertz collision time depends on the impact velocity (hertz_collision_time).
  if (s.contact.normal_law == "hertz")
    d.collision_time = std::numeric_limits<double>::quiet_NaN();
  return d;
}

std::int64_t transient_steps(const SceneConfig& s) {
  if (s.shear.transient_strain_step <= 0 || s.shear.transient_strain <= 0)
    return 0;
  return std::llround(s.shear.transient_strain / s.shear.transient_strain_step);
}

std::int64_t total_steps(const SceneConfig& s) {
  if (s.shear.steps > 0)
    return s.shear.steps;
  return step_at_strain(s, s.shear.strain_end);
}

std::int64_t step_at_strain(const SceneConfig& s, double g) {
  constexpr auto most = std::numeric_limits<std::int64_t>::max();
  if (std::isnan(g))
    throw SceneError("strain", "a strain target must be a number");
  if (!(g > 0))
    return 0;
  // Rounded quotients far beyond any run (2^62 steps) saturate instead of overflowing llround.
  auto rounded = [](double q) {
    return q >= 0x1p62 ? most : static_cast<std::int64_t>(std::llround(q));
  };
  const std::int64_t fast = transient_steps(s);
  if (fast > 0 && g <= s.shear.transient_strain)
    return rounded(g / s.shear.transient_strain_step);
  if (std::isinf(g))
    return most;
  if (s.shear.strain_step <= 0)
    throw SceneError("shear.strain_step",
                     "the scene does not shear (strain_step = 0): no strain target can be reached");
  const double rest = g - (fast > 0 ? s.shear.transient_strain : 0.0);
  const std::int64_t more = rounded(rest / s.shear.strain_step);
  return more > most - fast ? most : fast + more;
}

double strain_at_step(const SceneConfig& s, std::int64_t step) {
  const std::int64_t fast = transient_steps(s);
  if (step <= fast)
    return static_cast<double>(step) * s.shear.transient_strain_step;
  const double origin = static_cast<double>(fast) * s.shear.transient_strain_step;
  return origin + static_cast<double>(step - fast) * s.shear.strain_step;
}

void validate(const SceneConfig& s) {
  SceneConfig copy = s;
  for (const auto& e : table()) {
    std::visit(
        [&](auto ref) {
          using R = decltype(ref);
          if constexpr (std::is_same_v<R, DRef>)
            check_range(e, ref(copy));
          else if constexpr (std::is_same_v<R, IRef>)
            check_range(e, static_cast<double>(ref(copy)));
        },
        e.ref);
  }
  for (const auto& e : table()) {
    if (!e.meta.choices)
      continue;
    const std::string& v = std::get<SRef>(e.ref)(copy);
    if (!is_choice(e.meta.choices, v))
      throw SceneError(full_key(e.meta),
                       "must be one of " + choice_list(e.meta.choices) + ", got \"" + v + "\"");
  }
  validate_contact_model(s);
  if (s.contact.k_n == 0 && s.contact.eta_n > 0)
    throw SceneError("contact.eta_n", "set together with contact.k_n (or use restitution)");
  // The time unit is t0 = eta_n / k_n, so restitution 1 (eta_n = 0) cannot fix k_n by itself.
  if (s.contact.k_n == 0 && s.contact.restitution >= 1.0)
    throw SceneError("contact.restitution",
                     "1 means no damping, which leaves t0 = eta_n/k_n undefined: set contact.k_n "
                     "(and contact.eta_n = 0) instead");
  if (s.output.path.empty())
    throw SceneError("output.path", "must not be empty");
  if (s.shear.strain_step > 0 && s.shear.strain_end <= 0 && s.shear.steps == 0)
    throw SceneError("shear.strain_end", "must be > 0 when shear.strain_step > 0");
  if (s.shear.strain_step == 0 && s.shear.steps == 0)
    throw SceneError("shear.steps", "must be > 0 when shear.strain_step = 0 (no shear)");
  if (s.shear.transient_strain_step > 0 || s.shear.transient_strain > 0) {
    if (s.shear.transient_strain_step <= 0)
      throw SceneError("shear.transient_strain_step",
                       "must be > 0 when shear.transient_strain > 0");
    if (s.shear.transient_strain <= 0)
      throw SceneError("shear.transient_strain",
                       "must be > 0 when shear.transient_strain_step > 0");
    if (s.shear.strain_step <= 0)
      throw SceneError("shear.transient_strain_step", "needs shear.strain_step > 0");
    // Avalanches of the fast start and of the switch to the slow rate must not count.
    if (s.shear.transient_strain > s.shear.steady_from)
      throw SceneError("shear.transient_strain", "must not exceed shear.steady_from");
    if (s.shear.steps == 0 && s.shear.transient_strain >= s.shear.strain_end)
      throw SceneError("shear.transient_strain", "must be below shear.strain_end");
  }
  // The step count is an int64 and a run needs at least one step: strain_end / strain_step (and
  // the transient's ratio) must give a count in [1, 1e15].
  if (s.shear.steps == 0 && s.shear.strain_step > 0) {
    const bool fast = s.shear.transient_strain_step > 0 && s.shear.transient_strain > 0;
    const double transient = fast ? s.shear.transient_strain / s.shear.transient_strain_step : 0;
    const double rest =
        (s.shear.strain_end - (fast ? s.shear.transient_strain : 0.0)) / s.shear.strain_step;
    if (!(transient <= 1e15))
      throw SceneError("shear.transient_strain_step",
                       "gives " + format_number(transient) + " steps (at most 1e15)");
    if (!(rest <= 1e15))
      throw SceneError("shear.strain_step", "gives " + format_number(rest) +
                                                " steps to shear.strain_end (at most 1e15)");
    if (std::llround(transient) + std::llround(rest) < 1)
      throw SceneError("shear.strain_end",
                       "is less than half a strain step: the run would take no step");
  }
  if (s.packing.phi_start >= s.particles.phi)
    throw SceneError("packing.phi_start", "must be below particles.phi");
  const Derived d = derive(s);
  // The engine keeps one image per pair: the box must exceed twice the largest interaction
  // range (d_large + skin), or a pair could touch through two images at once.
  const double range = d.d_large + s.neighbor.skin;
  if (d.box_length < 2.0 * range)
    throw SceneError("particles.n", "box L = " + format_number(d.box_length) +
                                        " is smaller than two interaction ranges (" +
                                        format_number(2.0 * range) + "); use more particles");
  // Stability of the explicit integrator: dt well below the contact period, 2 / omega with
  // omega^2 = 2 k (reduced mass 1/2) at the law's stiffness k (stability_stiffness).
  const StabilityLimit lim = stability_limit(s, d);
  const double w = std::sqrt(2.0 * lim.stiffness);
  if (s.shear.dt * w > 2.0)
    throw SceneError("shear.dt", "exceeds the stability limit 2/sqrt(2 k) = " +
                                     format_number(2.0 / w) + " (k = " + lim.what + ")");
  if (s.packing.dt * w > 2.0)
    throw SceneError("packing.dt", "exceeds the stability limit 2/sqrt(2 k) = " +
                                       format_number(2.0 / w) + " (k = " + lim.what + ")");
}

SceneConfig parse_scene(const std::string& text, std::span<const std::string> overrides,
                        const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& err) {
    std::ostringstream os;
    os << err.description() << " (line " << err.source().begin.line << ", column "
       << err.source().begin.column << ")";
    throw SceneError(source, "malformed TOML: " + os.str());
  }
  for (const char* sec : required_sections)
    if (!root.contains(sec))
      throw SceneError(sec, std::string("missing section [") + sec + "]");
  SceneConfig s;
  apply_table(root, s);
  for (const std::string& ov : overrides) {
    const auto eq = ov.find('=');
    const auto dot = ov.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot > eq)
      throw SceneError(ov.empty() ? "--set ''" : ov, "an override reads section.key=value");
    const std::string sec = ov.substr(0, dot);
    const std::string key = ov.substr(dot + 1, eq - dot - 1);
    const Entry* e = find_entry(sec, key);
    if (!e)
      throw SceneError(sec + "." + key, "unknown key");
    toml::table v = parse_override_value(sec + "." + key, ov.substr(eq + 1));
    assign(*e, *v.get("v"), s);
  }
  validate(s);
  return s;
}

SceneConfig load_scene(const std::string& path, std::span<const std::string> overrides) {
  std::ifstream in(path);
  if (!in)
    throw SceneError(path, "cannot open scene file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scene(ss.str(), overrides, path);
}

// GCC 12 reports a false -Wmaybe-uninitialized inside std::variant<..., std::string> here
// (GCC bug 107138 and relatives); the variant is always initialised by emplace.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
std::vector<std::pair<SceneKey, SceneValue>> scene_values(const SceneConfig& scene) {
  SceneConfig s = scene;
  std::vector<std::pair<SceneKey, SceneValue>> out;
  out.reserve(table().size());
  for (const auto& e : table()) {
    out.emplace_back(e.meta, SceneValue{});
    SceneValue& slot = out.back().second;
    std::visit([&](auto ref) { slot.emplace<std::decay_t<decltype(ref(s))>>(ref(s)); }, e.ref);
  }
  return out;
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

std::string to_toml(const SceneConfig& scene) {
  toml::table root;
  for (const auto& [k, v] : scene_values(scene)) {
    if (!root.contains(k.section))
      root.insert(k.section, toml::table{});
    toml::table& t = *root[k.section].as_table();
    const char* key = k.key; // lambdas capture structured bindings only from clang 16
    std::visit([&](const auto& x) { t.insert(key, x); }, v);
  }
  std::ostringstream os;
  os << root;
  return os.str();
}

} // namespace av
