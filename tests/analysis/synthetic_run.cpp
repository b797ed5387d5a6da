#include "synthetic_run.hpp"

#include "engine/h5.hpp"
#include "systems/spectrum_accumulator.hpp"

#include <cmath>
#include <numbers>
#include <random>

namespace av::analysis::testing {

std::vector<double> sample_truncated_power_law(std::size_t n, double tau, double lo, double hi,
                                               std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> x(n);
  const double c = 1.0 - tau;
  for (auto& v : x) {
    const double r = u(rng);
    v = std::abs(c) < 1e-12
            ? lo * std::pow(hi / lo, r)
            : std::pow(std::pow(lo, c) + r * (std::pow(hi, c) - std::pow(lo, c)), 1.0 / c);
  }
  return x;
}

namespace {

void write_catalog(hid_t file, const std::string& name, const std::string& observable,
                   const std::vector<double>& s, double box, double c, double mean_interval,
                   std::uint64_t seed) {
  const double dgamma = 1e-7, dt = 0.1;
  std::mt19937_64 rng(seed);
  std::lognormal_distribution<double> noise(0.0, 0.2);
  std::exponential_distribution<double> interval(1.0 / mean_interval);
  std::vector<double> start, size, dur, rate, inter;
  double gamma = 1.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double t =
        std::max(dgamma, std::round(c * std::sqrt(s[i]) * noise(rng) / dgamma) * dgamma);
    const double drop_time = t / dgamma * dt;
    const double iv = interval(rng);
    gamma += iv;
    start.push_back(gamma);
    size.push_back(s[i]);
    dur.push_back(t);
    rate.push_back(1.5 * s[i] / (box * box) / drop_time);
    inter.push_back(i == 0 ? std::nan("") : iv);
    gamma += t;
  }
  h5::Handle g = h5::create_group(file, "/avalanches/" + name);
  h5::write_attr(g.get(), "observable", observable);
  h5::write_attr(g.get(), "steady_from", 1.0);
  h5::write_attr(g.get(), "strain_step", dgamma);
  h5::write_attr(g.get(), "dt", dt);
  h5::write_attr(g.get(), "box_length", box);
  h5::write_attr(g.get(), "steady_strain", gamma - 1.0);
  h5::write_attr(g.get(), "count", static_cast<std::int64_t>(s.size()));
  h5::write_dataset<double>(g.get(), "start_strain", start, "1");
  h5::write_dataset<double>(g.get(), "size", size, "m d0^2/t0^2");
  h5::write_dataset<double>(g.get(), "duration", dur, "1");
  h5::write_dataset<double>(g.get(), "max_drop_rate", rate, "m/t0^3");
  h5::write_dataset<double>(g.get(), "interval", inter, "1");
}

} // namespace

std::string write_synthetic_run(const std::string& path, const SyntheticRun& cfg) {
  const double ds = 2.0 / 2.4, dl = 1.4 * ds;
  const double box =
      std::sqrt(static_cast<double>(cfg.n) * std::numbers::pi * (ds * ds + dl * dl) / (8 * 0.9));
  h5::Handle f = h5::create_file(path, true);
  h5::Handle root = h5::open_group(f.get(), "/");
  h5::write_attr(root.get(), "format", std::string("avalanche-run"));
  h5::write_attr(root.get(), "format_version", std::int64_t{1});
  h5::write_attr(root.get(), "engine_version", std::string("synthetic (tests/analysis)"));
  h5::write_attr(root.get(), "complete", std::int64_t{1});
  h5::write_attr(root.get(), "scene_toml", std::string("# synthetic\n"));
  h5::write_attr(root.get(), "particles.n", cfg.n);
  h5::write_attr(root.get(), "particles.seed", cfg.seed);
  h5::write_attr(root.get(), "particles.phi", 0.9);
  h5::write_attr(root.get(), "contact.mu", cfg.mu);
  h5::write_attr(root.get(), "shear.strain_step", 1e-7);
  h5::write_attr(root.get(), "output.path", path);
  h5::write_attr(root.get(), "derived.box_length", box);
  h5::write_attr(root.get(), "derived.d_small", ds);
  h5::write_attr(root.get(), "derived.d_large", dl);
  h5::write_attr(root.get(), "derived.k_n", 0.0254515);

  const auto seed = static_cast<std::uint64_t>(cfg.seed) * 7919 + static_cast<std::uint64_t>(cfg.n);
  std::vector<double> s;
  if (cfg.size_log_sd > 0) {
    std::mt19937_64 rng(seed);
    std::lognormal_distribution<double> ln(cfg.size_log_mean, cfg.size_log_sd);
    s.resize(cfg.events);
    for (double& v : s)
      v = ln(rng);
  } else {
    s = sample_truncated_power_law(cfg.events, cfg.tau, cfg.s_lo, cfg.s_hi, seed);
  }
  write_catalog(f.get(), "total", "sigma", s, box, cfg.t_prefactor, cfg.mean_interval, seed + 1);
  // Normal part: larger and rarer; tangential part: smaller and more frequent (the paper's order).
  std::vector<double> sn(s.size() / 2), st;
  for (std::size_t i = 0; i < sn.size(); ++i)
    sn[i] = 3.0 * s[2 * i];
  write_catalog(f.get(), "normal", "sigma_n", sn, box, cfg.t_prefactor, 2 * cfg.mean_interval,
                seed + 2);
  if (cfg.tangential) {
    st =
        sample_truncated_power_law(2 * cfg.events, cfg.tau, cfg.s_lo / 10, cfg.s_hi / 10, seed + 3);
  }
  write_catalog(f.get(), "tangential", "sigma_t", st, box, cfg.t_prefactor, cfg.mean_interval / 2,
                seed + 4);

  // Series: sigma_n and sigma_t independent AR(1) around 0.010 and 0.001 (zero at mu = 0).
  if (cfg.series) {
    std::mt19937_64 rng(seed + 5);
    std::normal_distribution<double> z(0.0, 1.0);
    const std::size_t m = cfg.series_points;
    std::vector<double> step(m), strain(m), time(m), sig(m), sn_(m), st_(m), zero(m, 0.0);
    std::vector<std::int64_t> step_i(m), contacts(m, 2000), sliding(m, 10);
    double a = 0, b = 0;
    for (std::size_t i = 0; i < m; ++i) {
      a = 0.95 * a + 0.1 * z(rng);
      b = 0.95 * b + 0.1 * z(rng);
      strain[i] = 2.0 * static_cast<double>(i) / static_cast<double>(m);
      step_i[i] = static_cast<std::int64_t>(strain[i] / 1e-7);
      time[i] = strain[i] / 1e-6;
      sn_[i] = 0.010 + 1e-4 * a;
      st_[i] = cfg.tangential ? 0.001 + 1e-5 * b : 0.0;
      sig[i] = sn_[i] + st_[i];
    }
    h5::Handle g = h5::create_group(f.get(), "/series");
    h5::write_dataset<std::int64_t>(g.get(), "step", step_i, "1");
    h5::write_dataset<double>(g.get(), "strain", strain, "1");
    h5::write_dataset<double>(g.get(), "time", time, "t0");
    h5::write_dataset<double>(g.get(), "sigma", sig, "m/t0^2");
    h5::write_dataset<double>(g.get(), "sigma_n", sn_, "m/t0^2");
    h5::write_dataset<double>(g.get(), "sigma_t", st_, "m/t0^2");
    h5::write_dataset<double>(g.get(), "pressure", std::vector<double>(m, 0.02), "m/t0^2");
    h5::write_dataset<std::int64_t>(g.get(), "contacts", contacts, "1");
    h5::write_dataset<std::int64_t>(g.get(), "sliding", sliding, "1");
    h5::write_dataset<double>(g.get(), "kinetic_energy", zero, "m d0^2/t0^2");
  }

  if (cfg.spectrum) {
    // Random telegraph signal of rate r: Lorentzian spectrum with corner omega_c = 2 r.
    av::SpectrumAccumulator acc(1024, 1.0);
    std::mt19937_64 rng(seed + 6);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double x = 1;
    for (std::size_t i = 0; i < 200 * 1024; ++i) {
      if (u(rng) < cfg.telegraph_rate)
        x = -x;
      acc.push(x);
    }
    h5::Handle g = h5::create_group(f.get(), "/spectrum");
    h5::write_dataset<double>(g.get(), "omega", acc.omega(), "1/t0");
    h5::write_dataset<double>(g.get(), "power", acc.power(), "(m/t0^3)^2 t0^2");
    h5::write_attr(g.get(), "segments", static_cast<std::int64_t>(acc.segments()));
    h5::write_attr(g.get(), "segment_length", static_cast<std::int64_t>(acc.segment_length()));
    h5::write_attr(g.get(), "sample_dt", acc.sample_dt());
    h5::write_attr(g.get(), "window", std::string("hann"));
    h5::write_attr(g.get(), "overlap", 0.5);
  }

  if (cfg.snapshots) {
    std::mt19937_64 rng(seed + 7);
    std::uniform_real_distribution<double> u(-box / 2, box / 2);
    for (int k = 0; k < 2; ++k) {
      const std::size_t n = static_cast<std::size_t>(cfg.n);
      std::vector<double> x(n), y(n), v(n, 0.001), rad(n);
      std::vector<std::int64_t> sp(n);
      for (std::size_t i = 0; i < n; ++i) {
        sp[i] = static_cast<std::int64_t>(i % 2);
        rad[i] = sp[i] ? dl / 2 : ds / 2;
        if (i % 2 == 0) {
          x[i] = u(rng);
          y[i] = u(rng);
        } else { // touching its partner i-1, overlap 1%, wrapped into the box
          x[i] = x[i - 1] + 0.99 * (rad[i] + rad[i - 1]);
          y[i] = y[i - 1];
          if (x[i] >= box / 2)
            x[i] -= box;
        }
      }
      std::vector<std::int64_t> ci, cj, sl;
      std::vector<double> fn, ft;
      for (std::size_t i = 0; i + 1 < n; i += 2) {
        ci.push_back(static_cast<std::int64_t>(i));
        cj.push_back(static_cast<std::int64_t>(i + 1));
        fn.push_back(1e-3 * static_cast<double>(i % 7 + 1));
        ft.push_back(1e-4);
        sl.push_back(static_cast<std::int64_t>(i % 5 == 0));
      }
      h5::Handle g = h5::create_group(f.get(), "/snapshots/" + std::to_string(k));
      h5::write_attr(g.get(), "strain", 1.0 + k);
      h5::write_attr(g.get(), "step", static_cast<std::int64_t>((1.0 + k) / 1e-7));
      h5::write_attr(g.get(), "time", (1.0 + k) / 1e-6);
      h5::write_attr(g.get(), "box_length", box);
      h5::write_attr(g.get(), "box_offset", std::fmod((1.0 + k) * box, box) + 0.25 * box);
      h5::write_dataset<double>(g.get(), "x", x, "d0");
      h5::write_dataset<double>(g.get(), "y", y, "d0");
      h5::write_dataset<double>(g.get(), "vx", v, "d0/t0");
      h5::write_dataset<double>(g.get(), "vy", v, "d0/t0");
      h5::write_dataset<double>(g.get(), "omega", v, "1/t0");
      h5::write_dataset<double>(g.get(), "radius", rad, "d0");
      h5::write_dataset<std::int64_t>(g.get(), "species", sp, "1");
      h5::Handle c = h5::create_group(g.get(), "contacts");
      h5::write_dataset<std::int64_t>(c.get(), "i", ci, "1");
      h5::write_dataset<std::int64_t>(c.get(), "j", cj, "1");
      h5::write_dataset<double>(c.get(), "fn", fn, "m d0/t0^2");
      h5::write_dataset<double>(c.get(), "ft", ft, "m d0/t0^2");
      h5::write_dataset<std::int64_t>(c.get(), "sliding", sl, "1");
    }
  }
  return path;
}

} // namespace av::analysis::testing
