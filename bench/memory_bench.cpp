// avalanche-memory-bench: what a long run costs in memory and disk. Runs a scene (default: the
// scene defaults, i.e. the paper's physics, at N = 512 and strain step 1e-5, flushing every
// second) into a real run file through the same loop as `avalanche run`, and every --every
// steps prints one JSON line: step, strain, resident memory (from /proc/self/statm), the run
// file's size, the candidate pairs. The last line sums it up: the resident memory once
// --settle of the run is done (the first rebuilds, the pair store at its size, the first
// checkpoints), its largest growth over the rest (before the run's end writes its final
// snapshot and checkpoint), and the file's bytes per unit strain.
// With --check it exits 1 when the growth exceeds --max-growth (bytes), for ctest.
//   avalanche-memory-bench --n 512 --steps 10000000 --every 500000 --strain-step 1e-7  (minutes)
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "app/simulation.hpp"
#include "engine/h5.hpp"
#include "engine/scene.hpp"

namespace {

double resident_bytes() {
  std::ifstream in("/proc/self/statm");
  double pages = 0, resident = 0;
  in >> pages >> resident;
  return resident * static_cast<double>(sysconf(_SC_PAGE_SIZE));
}

std::string exact(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"avalanche-memory-bench: resident memory and disk of a long run"};
  std::string scene_path;
  std::vector<std::string> overrides;
  std::int64_t n = 512, steps = 1000000, every = 100000;
  double strain_step = 1e-5, max_growth = 0, settle = 0.1;
  std::string out;
  bool check = false;
  app.add_option("--scene", scene_path, "scene file (default: the scene defaults)");
  app.add_option("--n", n, "particles")->check(CLI::Range(16, 1 << 24));
  app.add_option("--steps", steps, "steps to shear")->check(CLI::PositiveNumber);
  app.add_option("--every", every, "steps between samples")->check(CLI::PositiveNumber);
  app.add_option("--strain-step", strain_step, "strain per step");
  app.add_option("--set", overrides, "override a scene key: section.key=value")->take_all();
  app.add_option("-o,--output", out, "run file (default: a temporary file, removed)");
  app.add_option("--settle", settle,
                 "fraction of the run before the baseline (the first rebuilds and checkpoints)")
      ->check(CLI::Range(0.0, 0.9));
  app.add_option("--max-growth", max_growth, "with --check: allowed growth after the baseline");
  app.add_flag("--check", check, "exit 1 if the resident memory grows by more than --max-growth");
  CLI11_PARSE(app, argc, argv);
  av::h5::skip_cleanup_at_exit();

  const bool temporary = out.empty();
  if (temporary)
    out = (std::filesystem::temp_directory_path() /
           ("avalanche-memory-bench-" + std::to_string(getpid()) + ".h5"))
              .string();
  std::vector<std::string> sets = {
      "particles.n=" + std::to_string(n), "shear.strain_step=" + exact(strain_step),
      "shear.steps=" + std::to_string(steps), "shear.steady_from=0", "output.flush_seconds=1"};
  sets.insert(sets.end(), overrides.begin(), overrides.end());
  try {
    const av::SceneConfig scene =
        scene_path.empty() ? av::parse_scene("[particles]\n[contact]\n[shear]\n[output]\n", sets,
                                             "the scene defaults")
                           : av::load_scene(scene_path, sets);
    av::app::SimulationOptions opt;
    opt.output = out;
    opt.overwrite = true;
    opt.threads = 1;
    opt.quiet = true;
    av::app::Simulation sim(scene, opt);
    // The samples after the baseline, but the last: the run's end writes its final snapshot
    // and checkpoint, transients of the end, not of the length of the run.
    std::vector<double> after;
    double baseline = -1, strain0 = sim.world().box.strain;
    double bytes0 = static_cast<double>(std::filesystem::file_size(out));
    std::int64_t step0 = sim.world().box.step;
    while (!sim.finished()) {
      av::app::Target t;
      t.step = sim.world().box.step + every;
      sim.advance(t);
      const auto& w = sim.world();
      const double rss = resident_bytes();
      const double bytes = static_cast<double>(std::filesystem::file_size(out));
      if (baseline < 0 &&
          static_cast<double>(w.box.step - step0) >= settle * static_cast<double>(steps)) {
        baseline = rss;
        strain0 = w.box.strain;
        bytes0 = bytes;
      } else if (baseline >= 0) {
        after.push_back(rss);
      }
      nlohmann::json j{{"step", w.box.step},
                       {"strain", w.box.strain},
                       {"resident_bytes", rss},
                       {"file_bytes", bytes},
                       {"pairs", w.contacts.size()}};
      std::printf("%s\n", j.dump().c_str());
      std::fflush(stdout);
    }
    const double strain = sim.world().box.strain - strain0;
    if (!after.empty())
      after.pop_back();
    const double peak = after.empty() ? baseline : *std::max_element(after.begin(), after.end());
    const double growth = std::max(0.0, peak - baseline);
    const double file_bytes = static_cast<double>(std::filesystem::file_size(out));
    nlohmann::json j{
        {"n", n},
        {"steps", steps},
        {"series_every", scene.output.series_every},
        {"resident_at_baseline", baseline},
        {"growth_after_baseline", growth},
        {"resident_at_end", resident_bytes()},
        {"file_bytes", file_bytes},
        {"file_bytes_per_unit_strain", strain > 0 ? (file_bytes - bytes0) / strain : 0.0}};
    sim.close();
    std::printf("%s\n", j.dump().c_str());
    if (temporary)
      std::filesystem::remove(out);
    if (check && growth > max_growth) {
      std::fprintf(stderr,
                   "avalanche-memory-bench: resident memory grew by %s after --settle "
                   "(allowed %s)\n",
                   av::h5::human_bytes(growth).c_str(), av::h5::human_bytes(max_growth).c_str());
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "avalanche-memory-bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
