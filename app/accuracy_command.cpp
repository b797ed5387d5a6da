#include "app/accuracy_command.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "analysis/block_average.hpp"
#include "analysis/commands.hpp"
#include "analysis/power_law.hpp"
#include "engine/parallel.hpp"
#include "engine/run_file.hpp"
#include "engine/schedule.hpp"
#include "systems/packing.hpp"
#include "systems/plan.hpp"

namespace av::app {
namespace {

namespace fs = std::filesystem;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

struct Rung {
  std::string ladder, setting;
  SceneConfig scene;
  bool reference = false;
  bool series_file = false; ///< write /series to a run file (the output effect)
};

std::string num(double v) {
  std::ostringstream os;
  os << std::setprecision(3) << v;
  return os.str();
}

// The common start: pack, then shear fast to prep_strain (no output, no tracking).
World prepare(SceneConfig s, const AccuracyOptions& opt) {
  s.shear.strain_step = opt.prep_rate;
  s.shear.steps = std::llround(opt.prep_strain / opt.prep_rate);
  s.analysis.avalanches = false;
  s.analysis.spectrum = false;
  s.output.series_every = 0;
  const Derived d = derive(s);
  World w;
  sys::make_packing(s, d, w);
  sys::prepare_shear(s, w);
  sys::Plan plan = sys::make_plan(s, d, nullptr);
  Schedule sched(plan.systems);
  for (std::int64_t k = 0; k < s.shear.steps; ++k)
    sched.run_step_sequential(w);
  return w;
}

struct Outcome {
  AccuracyRow row;
  std::vector<double> sizes;
};

Outcome run_rung(const Rung& r, const World& start, const AccuracyOptions& opt) {
  World w = start;
  SceneConfig s = r.scene;
  const double from = w.box.strain + 0.25 * opt.window;
  s.shear.steady_from = from;
  s.shear.steps = std::max<std::int64_t>(1, std::llround(opt.window / s.shear.strain_step));
  validate(s);
  const Derived d = derive(s);
  sys::prepare_shear(s, w);
  std::unique_ptr<RunFile> file;
  if (r.series_file) {
    file = std::make_unique<RunFile>((fs::path(opt.out_dir) / "effects-series.h5").string(), true);
    file->write_header(s, d);
  }
  sys::Plan plan = sys::make_plan(s, d, file.get());
  Schedule sched(plan.systems);
  std::vector<double> sigma, pressure, coord, sliding;
  const double n = static_cast<double>(w.particles.size());
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t k = 0; k < s.shear.steps; ++k) {
    if (opt.threads > 1)
      sched.run_step(w);
    else
      sched.run_step_sequential(w);
    if (w.obs.at_step == w.box.step && w.box.strain > from) {
      sigma.push_back(w.obs.sigma);
      pressure.push_back(w.obs.pressure);
      coord.push_back(2.0 * static_cast<double>(w.obs.contacts) / n);
      sliding.push_back(w.obs.contacts ? static_cast<double>(w.obs.sliding) /
                                             static_cast<double>(w.obs.contacts)
                                       : 0.0);
    }
  }
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::string file_path;
  if (file) {
    sys::flush_online(*plan.state, *file);
    file->flush(w.box.strain);
    file_path = file->path();
    file.reset();
  }

  Outcome o;
  AccuracyRow& row = o.row;
  row.ladder = r.ladder;
  row.setting = r.setting;
  row.reference = r.reference;
  row.steps = static_cast<double>(s.shear.steps);
  row.seconds = sec;
  row.particle_steps_per_second = row.steps * n / sec;
  using analysis::block_means;
  using analysis::default_blocks;
  using analysis::pool_blocks;
  const auto bs = pool_blocks(block_means(sigma, default_blocks));
  const auto bp = pool_blocks(block_means(pressure, default_blocks));
  row.sigma = bs.mean, row.sigma_se = bs.se;
  row.pressure = bp.mean, row.pressure_se = bp.se;
  row.coordination = pool_blocks(block_means(coord, default_blocks)).mean;
  row.sliding_fraction = pool_blocks(block_means(sliding, default_blocks)).mean;
  row.tau = row.tau_lo = row.tau_hi = nan;
  if (plan.state->trackers) {
    if (!file_path.empty()) // the run file's avalanche writer took the events
      o.sizes = read_run(file_path).total.size;
    for (const AvalancheRecord& e : plan.state->trackers->total.take())
      o.sizes.push_back(e.size);
    row.events = static_cast<double>(o.sizes.size());
    analysis::MleOptions mo;
    mo.bootstrap = 200;
    mo.scan_xlo = false;
    const auto fit = analysis::fit_power_law_mle(o.sizes, opt.s_lo, opt.s_hi, mo);
    if (fit.ok)
      row.tau = fit.tau, row.tau_lo = fit.ci_lo, row.tau_hi = fit.ci_hi;
  }
  return o;
}

std::vector<Rung> ladder_rungs(const std::string& name, const SceneConfig& base) {
  std::vector<Rung> v;
  const double rate = base.shear.strain_step / base.shear.dt; // strain per t0
  auto add = [&](std::string setting, SceneConfig s, bool ref, bool file = false) {
    v.push_back({name, std::move(setting), std::move(s), ref, file});
  };
  if (name == "dt") {
    for (double dt : {0.025, 0.05, 0.1, 0.2, 0.5, 1.0}) {
      SceneConfig s = base;
      s.shear.dt = dt;
      s.shear.strain_step = rate * dt;
      add("dt=" + num(dt), s, dt == 0.025);
    }
  } else if (name == "rate") {
    for (double f : {1.0, 3.0, 10.0, 30.0, 100.0}) {
      SceneConfig s = base;
      s.shear.strain_step = base.shear.strain_step * f;
      add("strain_step=" + num(s.shear.strain_step), s, f == 1.0);
    }
  } else if (name == "skin") {
    for (double skin : {0.1, 0.2, 0.3, 0.5, 1.0}) {
      SceneConfig s = base;
      s.neighbor.skin = skin;
      add("skin=" + num(skin), s, skin == 0.3);
    }
  } else if (name == "effects") {
    SceneConfig all = base;
    all.analysis.avalanches = true;
    all.analysis.spectrum = true;
    all.analysis.spectrum_segment = 4096;
    all.output.series_every = 10;
    add("tracking+spectrum+series file", all, true, true);
    SceneConfig track = base;
    track.analysis.avalanches = true;
    track.analysis.spectrum = false;
    track.output.series_every = 0;
    add("tracking only", track, false);
    SceneConfig bare = track;
    bare.analysis.avalanches = false;
    bare.output.series_every = 100; // stress only every 100 steps
    add("no tracking, stress every 100 steps", bare, false);
  } else if (name == "mu0") {
    SceneConfig lean = base;
    lean.contact.mu = 0.0;
    SceneConfig forced = lean;
    forced.effects.force_all = true;
    add("mu=0, every system forced on", forced, true);
    add("mu=0, lean plan (no friction, no rotation)", lean, false);
  } else {
    throw std::runtime_error("accuracy: unknown ladder '" + name +
                             "' (dt, rate, skin, effects, mu0)");
  }
  return v;
}

double rel(double a, double b) {
  return std::abs(a - b) / std::abs(b);
}

void write_tables(const std::vector<AccuracyRow>& rows, const std::string& dir,
                  const SceneConfig& base, const AccuracyOptions& opt) {
  std::ofstream csv(fs::path(dir) / "accuracy.csv");
  csv << "ladder,setting,reference,steps,seconds,particle_steps_per_second,sigma,sigma_se,"
         "pressure,pressure_se,coordination,sliding_fraction,events,tau,tau_lo,tau_hi,"
         "ks_vs_reference,err_sigma,err_pressure,err_coordination,err_sliding,err_tau\n";
  csv << std::setprecision(8);
  for (const auto& r : rows)
    csv << r.ladder << ",\"" << r.setting << "\"," << r.reference << "," << r.steps << ","
        << r.seconds << "," << r.particle_steps_per_second << "," << r.sigma << "," << r.sigma_se
        << "," << r.pressure << "," << r.pressure_se << "," << r.coordination << ","
        << r.sliding_fraction << "," << r.events << "," << r.tau << "," << r.tau_lo << ","
        << r.tau_hi << "," << r.ks_vs_reference << "," << r.err_sigma << "," << r.err_pressure
        << "," << r.err_coordination << "," << r.err_sliding << "," << r.err_tau << "\n";
  std::ofstream md(fs::path(dir) / "accuracy.md");
  md << "Scene: N = " << base.particles.n << ", mu = " << base.contact.mu
     << ", base dt = " << base.shear.dt << ", base strain_step = " << base.shear.strain_step
     << "; start state pre-sheared to strain " << opt.prep_strain << "; each rung shears "
     << opt.window << " strain (first quarter discarded); tau = MLE on [" << opt.s_lo << ", "
     << opt.s_hi << "]; errors are relative to the reference rung (ref), KS is the two-sample "
     << "distance of P(S) to the reference's.\n\n";
  std::string ladder;
  for (const auto& r : rows) {
    if (r.ladder != ladder) {
      ladder = r.ladder;
      md << "\n### " << ladder << "\n\n"
         << "| setting | particle-steps/s | s | sigma (± se) | err | pressure | err | Z | err | "
            "sliding | err | events | tau [95%] | dtau | KS |\n"
         << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    }
    md << "| " << r.setting << (r.reference ? " (ref)" : "") << " | "
       << num(r.particle_steps_per_second) << " | " << num(r.seconds) << " | " << num(r.sigma)
       << " ± " << num(r.sigma_se) << " | " << num(r.err_sigma) << " | " << num(r.pressure) << " | "
       << num(r.err_pressure) << " | " << num(r.coordination) << " | " << num(r.err_coordination)
       << " | " << num(r.sliding_fraction) << " | " << num(r.err_sliding) << " | " << r.events
       << " | " << num(r.tau) << " [" << num(r.tau_lo) << ", " << num(r.tau_hi) << "] | "
       << num(r.err_tau) << " | " << num(r.ks_vs_reference) << " |\n";
  }
}

} // namespace

std::vector<AccuracyRow> run_accuracy(const AccuracyOptions& opt) {
  SceneConfig base = load_scene(opt.scene_path, opt.overrides);
  if (base.shear.strain_step <= 0)
    throw SceneError("shear.strain_step", "the accuracy ladders need a sheared scene");
  fs::create_directories(opt.out_dir);
  const ThreadScope scope(opt.threads);
  std::optional<World> start, start_mu0;
  std::vector<AccuracyRow> rows;
  for (const std::string& name : opt.ladders) {
    const std::vector<Rung> rungs = ladder_rungs(name, base);
    std::vector<Outcome> out;
    for (const Rung& r : rungs) {
      const bool mu0 = r.scene.contact.mu == 0.0 && base.contact.mu != 0.0;
      std::optional<World>& st = mu0 ? start_mu0 : start;
      if (!st) {
        SceneConfig p = base;
        p.contact.mu = r.scene.contact.mu;
        st = prepare(p, opt);
      }
      std::fprintf(stderr, "accuracy: %s %s ...", name.c_str(), r.setting.c_str());
      out.push_back(run_rung(r, *st, opt));
      std::fprintf(stderr, " %.1f s, %.3g particle-steps/s\n", out.back().row.seconds,
                   out.back().row.particle_steps_per_second);
    }
    const Outcome* ref = nullptr;
    for (const Outcome& o : out)
      if (o.row.reference)
        ref = &o;
    for (Outcome& o : out) {
      AccuracyRow& r = o.row;
      r.err_sigma = rel(r.sigma, ref->row.sigma);
      r.err_pressure = rel(r.pressure, ref->row.pressure);
      r.err_coordination = rel(r.coordination, ref->row.coordination);
      r.err_sliding = ref->row.sliding_fraction > 0
                          ? rel(r.sliding_fraction, ref->row.sliding_fraction)
                          : std::abs(r.sliding_fraction);
      r.err_tau = std::abs(r.tau - ref->row.tau);
      r.ks_vs_reference = analysis::ks_two_sample(o.sizes, ref->sizes);
      rows.push_back(r);
    }
  }
  write_tables(rows, opt.out_dir, base, opt);
  if (opt.plot) {
    const std::string script = analysis::script_path("accuracy_plot.py");
    if (script.empty())
      throw std::runtime_error("analysis/accuracy_plot.py not found");
    const std::string dir = opt.out_dir;
    if (analysis::run_python(script, {(fs::path(dir) / "accuracy.csv").string(),
                                      (fs::path(dir) / "accuracy.png").string()}) != 0)
      throw std::runtime_error("accuracy: the plot script failed");
  }
  return rows;
}

} // namespace av::app
