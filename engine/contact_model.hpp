#pragma once
/// \file
/// The contact model: the scene's contact law as typed, named parts, built once from the scene
/// through one registry. Each choice of the law (the normal law, the tangential stiffness, and
/// each convention of the tangential law) is one row of `contact_model_rows()`: its [contact]
/// key, description, options (the first is the default) with what each option needs, the typed
/// value it sets and the combinations it refuses. The scene table (engine/scene.cpp) takes the
/// rows' keys, documentation and choices from here, so `avalanche keys`, the run file's
/// attributes, `avalanche plan` and validation all read the same rows; strings end here.
/// The formulas are the parts' headers in kernels/laws/ and kernels/contact_law.hpp.
#include <cstddef>
#include <string>
#include <vector>

#include "engine/scene.hpp"
#include "kernels/contact_kernels.hpp"
#include "kernels/laws/law_part.hpp"

namespace av {

/// What an option asks of the engine's contact pipeline (bits, OR-ed over the chosen options).
enum ModelNeed : unsigned {
  /// The Coulomb projection runs as its own pass (systems/tangential_force) after the
  /// contact pass, which then stores vt for it, instead of inside the contact pass.
  need_separate_projection = 1u << 0,
  /// That projection advances the history itself (it needs the history before the step); the
  /// contact pass leaves it alone. Implies need_separate_projection.
  need_history_in_projection = 1u << 1,
  /// vt without the streaming part (the contact pass's history_peculiar mode).
  need_peculiar_vt = 1u << 2,
  /// The part's constants depend on the contact: the friction pass reads the disks' radii.
  need_radii = 1u << 3,
};

/// The contact law of a scene, typed.
struct ContactModel {
  kern::NormalLaw normal = kern::NormalLaw::linear;
  kern::TangentialStiffness tangential_stiffness = kern::TangentialStiffness::constant;
  kern::FrictionLaw friction; ///< the tangential law's conventions
  bool clamp_attractive = false;
  double k_n = 0, eta_n = 0, k_t = 0, eta_t = 0; ///< derived constants (Derived)
  double mu = 0;
  unsigned needs = 0; ///< ModelNeed bits of the chosen options
  /// Indices of the chosen option of each row (contact_model_rows() order).
  std::vector<std::size_t> choice;

  bool needs_any(unsigned bits) const { return (needs & bits) != 0; }
  /// Sets `choice` and `needs` from the typed values (normal, tangential_stiffness, friction):
  /// for a model built in code rather than from a scene (tests), so that it needs what the
  /// rows declare for the options it amounts to.
  void identify();
  /// The contact pass's mode: none without friction, capped (the whole tangential law in the
  /// pass) unless an option needs the separate projection, history (history_peculiar with
  /// need_peculiar_vt) otherwise.
  kern::TangentialMode tangential_mode(bool frictional) const;
  /// "standard" or the options that differ from the defaults, "key=value, ..." in row order.
  std::string describe() const;
};

/// The scene's model (validate() has checked it; derive() gives the constants).
ContactModel contact_model(const SceneConfig& scene);
/// The same model for the packing: frictionless with the attractive force clamped, the normal
/// law and constants of the scene.
ContactModel packing_model(const SceneConfig& scene);

/// One option of a row.
struct ModelOption {
  const char* name;
  const char* doc;
  unsigned needs = 0; ///< ModelNeed bits
};

/// One row of the registry: a [contact] key whose value chooses one option.
struct ModelRow {
  const char* key; ///< in [contact]
  const char* doc;
  std::vector<ModelOption> options; ///< the first is the default
  /// The scene's value: a string key (`text`) or a boolean one (`flag`, options "true" and
  /// "false" in that order); exactly one is set.
  std::string& (*text)(SceneConfig&) = nullptr;
  bool& (*flag)(SceneConfig&) = nullptr;
  /// Sets the typed value of option k.
  void (*set)(ContactModel&, std::size_t k) = nullptr;
  /// A combination this row's option k refuses: the message, or empty when the scene is fine.
  std::string (*refuse)(const SceneConfig&, std::size_t k) = nullptr;
  /// "a|b|c": the scene table's choices (string rows).
  std::string choices = {};
};
const std::vector<ModelRow>& contact_model_rows();
/// The option index the scene chose in `row` (validate() has checked the name).
std::size_t chosen_option(const ModelRow& row, const SceneConfig& scene);
/// Throws SceneError("contact.<key>") for a combination a chosen option refuses.
void validate_contact_model(const SceneConfig& scene);

/// The stiffness the time step's stability is checked at (validate): k_n under the linear law;
/// under Hertz the elastic stiffness (3/2) k_n sqrt(R_eff xi) of two large disks at an overlap
/// of a tenth of the small diameter, the largest overlap a DEM contact law is meant for.
struct StabilityLimit {
  double stiffness; ///< (m/t0^2)
  std::string what; ///< how it was taken, for the message
};
StabilityLimit stability_limit(const SceneConfig& scene, const Derived& d);

/// Undamped Hertz two-body collision time (t0) for a normal force k_n sqrt(R_eff) xi^(3/2),
/// reduced mass m_eff and impact velocity v (kernels/laws/normal_hertz.hpp):
/// t_c = 2 (x_max / v) B(2/5, 1/2) (2/5) with x_max = (5 m_eff v^2 / (4 k_n sqrt(R_eff)))^(2/5).
double hertz_collision_time(double k_n, double r_eff, double m_eff, double v);

} // namespace av
