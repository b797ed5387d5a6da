// avalanche-bench: particle-steps per second of the whole step on named cases, in the sheared
// state, one JSON line per case. Example:
//   avalanche-bench --n 8192 --mu 0.1 --threads 2 --steps 20000
#include <chrono>
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include "engine/schedule.hpp"
#include "systems/neighbor_rebuild.hpp"
#include "systems/packing.hpp"
#include "systems/plan.hpp"

namespace {

std::size_t bytes_per_particle(const av::World& w) {
  const auto& p = w.particles;
  const auto& c = w.contacts;
  auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t b = 0;
  for (const auto* col : {&p.x, &p.y, &p.vx, &p.vy, &p.omega, &p.fx, &p.fy, &p.torque, &p.radius,
                          &p.inv_mass, &p.inv_inertia})
    b += cap(*col);
  b += cap(p.species) + cap(p.tag);
  for (const auto* col : {&c.shift_x, &c.shift_y, &c.nx, &c.ny, &c.overlap, &c.dist, &c.vn, &c.vt,
                          &c.xi_t, &c.fn, &c.ft})
    b += cap(*col);
  b += cap(c.i) + cap(c.j) + cap(c.sliding) + cap(c.first) + cap(c.incident);
  b += cap(w.neighbor.x_ref) + cap(w.neighbor.y_ref);
  return b / std::max<std::size_t>(1, p.size());
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"avalanche-bench: whole-step throughput in the sheared state"};
  std::int64_t n = 8192, steps = 20000, warmup = 5000;
  double mu = 0.1, strain_step = 1e-7;
  int threads = 1;
  std::string simd = "auto";
  app.add_option("--n", n, "particles")->check(CLI::Range(16, 1 << 24));
  app.add_option("--mu", mu, "friction coefficient")->check(CLI::NonNegativeNumber);
  app.add_option("--threads", threads, "worker threads")->check(CLI::Range(1, 256));
  app.add_option("--simd", simd, "kernel: auto (widest available) or scalar")
      ->check(CLI::IsMember({"auto", "scalar"}));
  app.add_option("--steps", steps, "timed steps")->check(CLI::PositiveNumber);
  app.add_option("--warmup", warmup, "untimed sheared steps before timing");
  app.add_option("--strain-step", strain_step, "strain per step (the paper: 1e-7)");
  CLI11_PARSE(app, argc, argv);

  tbb::global_control ctl(tbb::global_control::max_allowed_parallelism,
                          static_cast<std::size_t>(threads));
  av::SceneConfig s;
  s.particles.n = n;
  s.contact.mu = mu;
  s.shear.strain_step = strain_step;
  s.shear.steps = warmup + steps;
  s.shear.steady_from = 0.0;
  s.output.series_every = 0;
  s.packing.grow_steps = 5000;
  s.packing.relax_steps = 2000;
  av::validate(s);
  const av::Derived d = av::derive(s);
  av::World w;
  av::sys::make_packing(s, d, w);
  w.dt = s.shear.dt;
  w.strain_step = s.shear.strain_step;
  w.box.shear_rate = s.shear.strain_step / s.shear.dt;
  av::sys::neighbor_configure(w, s.neighbor.skin);
  av::sys::initial_forces(s, d, w);
  av::sys::Plan plan = av::sys::make_plan(s, d, nullptr);
  av::Schedule sched(plan.systems);
  auto step = [&] {
    if (threads > 1)
      sched.run_step(w);
    else
      sched.run_step_sequential(w);
  };
  for (std::int64_t k = 0; k < warmup; ++k)
    step();
  const std::int64_t rebuilds0 = w.neighbor.rebuilds;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t k = 0; k < steps; ++k)
    step();
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json j;
  j["scene"] = "sheared-steady";
  j["n"] = n;
  j["mu"] = mu;
  j["threads"] = threads;
  j["simd"] = "scalar";
  j["steps"] = steps;
  j["seconds"] = sec;
  j["particle_steps_per_second"] = static_cast<double>(n) * static_cast<double>(steps) / sec;
  j["bytes_per_particle"] = bytes_per_particle(w);
  j["rebuilds"] = w.neighbor.rebuilds - rebuilds0;
  j["pairs_per_particle"] = static_cast<double>(w.contacts.size()) / static_cast<double>(n);
  j["strain_step"] = strain_step;
  std::printf("%s\n", j.dump().c_str());
  return 0;
}
