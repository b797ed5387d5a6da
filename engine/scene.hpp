#pragma once
/// \file
/// A scene: every parameter of a run, as plain data any front end can fill.
/// `load_scene` reads TOML (toml++) with `section.key=value` overrides and validates it;
/// `scene_keys()` is the single table of keys, units, defaults and bounds that parsing,
/// validation, the run file's attributes and `avalanche keys` all use.
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace av {

struct SceneConfig {
  struct Particles {
    std::int64_t n = 1024;       ///< number of disks
    double phi = 0.9;            ///< area fraction
    double diameter_ratio = 1.4; ///< d_large / d_small, 50:50 mixture, mean diameter 1
    std::int64_t seed = 1;       ///< RNG seed of the packing generator
    /// Disk masses while sheared: "equal" (m = 1) or "area" (m = (d/d0)^2); I = m d^2/8.
    std::string mass = "equal";
  } particles;
  struct Contact {
    double restitution = 0.7;      ///< normal restitution e; sets k_n = eta_n (t0 = eta_n/k_n = 1)
    double k_n = 0;                ///< normal stiffness (m/t0^2); 0 = derive from restitution
    double eta_n = 0;              ///< normal damping (m/t0); 0 = derive from restitution
    double mu = 0.1;               ///< Coulomb friction coefficient
    double kt_over_kn = 1.0;       ///< k_t / k_n
    double etat_over_etan = 1.0;   ///< eta_t / eta_n
    bool clamp_attractive = false; ///< clamp f_n >= 0 (the paper's e and t_c assume no clamp)
    // The contact model's choices: engine/contact_model.cpp's rows say what each value means.
    std::string normal_law = "linear";             ///< "linear" or "hertz"
    std::string tangential_stiffness = "constant"; ///< "constant" or "mindlin"
    // The conventions the paper leaves open (SPEC "Conventions under study"; kern::FrictionLaw).
    std::string tangential_velocity = "full"; ///< what loads the spring: "full" or "peculiar"
    std::string slip_test = "trial";          ///< "trial" (with dashpot) or "elastic" (-k_t xi)
    std::string cap = "full";                 ///< mu |f_n| ("full") or mu k_n xi ("elastic")
    std::string slide_direction = "force";    ///< "force" (tested force's) or "velocity" (-v_t)
    std::string slide_history = "rescale";    ///< "rescale", "freeze" or "grow" while sliding
    bool slide_dashpot = true; ///< rescale with the dashpot (-k_t xi - eta_t v_t = f_t) or not
  } contact;
  struct Packing {
    double phi_start = 0.4;           ///< area fraction of the dilute random start
    std::int64_t grow_steps = 20000;  ///< steps over which diameters grow to their final size
    std::int64_t relax_steps = 20000; ///< maximum steps of damped relaxation at final phi
    double damping = 0.1;             ///< background viscous damping rate during packing (1/t0)
    double dt = 0.1;                  ///< time step during packing (t0)
  } packing;
  struct Shear {
    double dt = 0.1;           ///< time step (t0)
    double strain_step = 1e-7; ///< strain increment per step; shear rate = strain_step/dt
    double strain_end = 2.0;   ///< total strain of the run
    double steady_from = 1.0;  ///< avalanches count only when they start at strain > this
    std::int64_t steps = 0;    ///< steps to run; 0 = strain_end / strain_step
    /// Two-rate protocol: strain per step while the strain is below transient_strain (a fast
    /// start to the steady state); 0 = one rate throughout.
    double transient_strain_step = 0.0;
    double transient_strain = 0.0; ///< strain sheared at transient_strain_step (<= steady_from)
  } shear;
  struct Neighbor {
    double skin = 0.3; ///< Verlet skin (d0); rebuild when a pair may have moved skin closer
  } neighbor;
  struct Output {
    std::string path = "run.h5";             ///< run file (HDF5)
    std::int64_t series_every = 1000;        ///< steps between /series samples (0 = no series)
    double snapshot_every = 0.0;             ///< strain between snapshots (0 = only the final one)
    double flush_seconds = 30.0;             ///< wall seconds between flushes to disk
    std::int64_t checkpoint_every = 1000000; ///< steps between checkpoints (0 = by time only)
    double checkpoint_seconds = 300.0;       ///< wall seconds between checkpoints (0 = by steps)
  } output;
  struct Analysis {
    bool avalanches = true;                ///< track avalanches online (every step)
    bool spectrum = false;                 ///< accumulate the drop-rate power spectrum online
    std::int64_t spectrum_segment = 65536; ///< Welch segment length (steps)
    /// Unit of avalanche sizes and drop rates in `avalanche analyze`: "stress" (S = L^2 Delta
    /// sigma in m/t0^2, SPEC), "k_n" (Delta sigma / k_n) or "pressure" (Delta sigma / <p>).
    std::string size_unit = "stress";
    /// Event capture (docs/HDF5_LAYOUT.md "/events"): the frames at the start and the end of
    /// every steady-state avalanche of sigma with S >= capture_min_size (S = L^2 Delta sigma,
    /// m d0^2/t0^2, the unit of /avalanches/total/size); 0 = no capture (nothing scheduled).
    double capture_min_size = 0.0;
    /// At most this many captured events per unit of strain (by start strain); 0 = no cap.
    std::int64_t capture_events_per_strain = 1000;
    /// At most this many MiB (raw, before compression) of captured events per unit of strain;
    /// 0 = no cap.
    double capture_mib_per_strain = 1024.0;
  } analysis;
  struct Effects {
    bool force_all = false; ///< schedule every system even where the scene does not need it
  } effects;
};

/// Contact constants and geometry derived from a scene.
struct Derived {
  double k_n, eta_n, k_t, eta_t; ///< (m/t0^2, m/t0)
  double d_small, d_large;       ///< (d0)
  double box_length;             ///< L (d0)
  /// binary collision time t_c (t0), undamped if eta_n = 0; NaN for the Hertz law, whose t_c
  /// depends on the impact velocity (hertz_collision_time, engine/contact_model.hpp)
  double collision_time;
};
Derived derive(const SceneConfig& scene);
/// Steps a run takes: shear.steps, or step_at_strain(scene, shear.strain_end).
std::int64_t total_steps(const SceneConfig& scene);
/// The step at which the shear clock reaches strain `g`: within the fast start
/// g / transient_strain_step rounded, after it the transient steps plus
/// (g - transient_strain) / strain_step rounded (what shear.strain_end = g runs to); 0 for
/// g <= 0, INT64_MAX for an infinite g. Throws SceneError when g lies beyond the fast start of a
/// scene that does not shear (strain_step = 0).
std::int64_t step_at_strain(const SceneConfig& scene, double g);
/// The shear clock's strain after `step` steps, exactly as the engine's World::strain_at computes
/// it once sys::set_shear_rate has set the clock: step x transient_strain_step within the fast
/// start, then its end's strain plus (step - transient steps) x strain_step. Never summed.
double strain_at_step(const SceneConfig& scene, std::int64_t step);
/// Steps sheared at shear.transient_strain_step (0 without a transient): the steps with index
/// below this use it, the rest shear.strain_step.
std::int64_t transient_steps(const SceneConfig& scene);

/// A scene problem: `key` names the offending `section.key` (or the file), `what()` the problem,
/// on one line: control characters the input carried (a newline in a quoted key, a value the
/// TOML parser quotes back) are shown escaped.
class SceneError : public std::runtime_error {
public:
  SceneError(std::string key, const std::string& problem)
      : std::runtime_error(one_line(key + ": " + problem)), key_(std::move(key)) {}
  const std::string& key() const { return key_; }

private:
  static std::string one_line(const std::string& s) {
    static constexpr char hex[] = "0123456789abcdef";
    std::string out;
    for (const char c : s) {
      const auto u = static_cast<unsigned char>(c);
      if (c == '\n')
        out += "\\n";
      else if (u < 0x20 || u == 0x7f)
        out += std::string("\\x") + hex[u >> 4] + hex[u & 15];
      else
        out += c;
    }
    return out;
  }
  std::string key_;
};

/// Reads a TOML scene file, applies `section.key=value` overrides, validates. Throws SceneError.
SceneConfig load_scene(const std::string& path, std::span<const std::string> overrides = {});
/// Same, from TOML text (`source` names it in messages).
SceneConfig parse_scene(const std::string& toml_text, std::span<const std::string> overrides = {},
                        const std::string& source = "scene");
/// Checks bounds and combinations; throws SceneError naming the key.
void validate(const SceneConfig& scene);
/// The resolved scene as TOML text (every key, defaults included).
std::string to_toml(const SceneConfig& scene);

/// One documented key of the scene table.
using SceneValue = std::variant<double, std::int64_t, bool, std::string>;
struct SceneKey {
  const char* section;
  const char* key;
  const char* units;
  const char* doc;
  const char* choices = nullptr; ///< string keys with a fixed set of values: "a|b|c"
};
/// Every key, in file order, with its value in `scene`.
std::vector<std::pair<SceneKey, SceneValue>> scene_values(const SceneConfig& scene);

} // namespace av
