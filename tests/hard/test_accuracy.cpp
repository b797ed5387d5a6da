// The accuracy ladders: tables and plot written, the skin changes nothing, dt errors grow.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <doctest/doctest.h>

#include <unistd.h>

#include "app/accuracy_command.hpp"

using namespace av;
namespace fs = std::filesystem;

TEST_CASE("accuracy ladders on a tiny scene") {
  const fs::path dir =
      fs::temp_directory_path() / ("avalanche-accuracy-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path scene = dir / "scene.toml";
  std::ofstream(scene) << "[particles]\nn = 64\n[contact]\nmu = 0.1\n[packing]\ngrow_steps = 1000\n"
                          "relax_steps = 200\n[shear]\nstrain_step = 1e-6\nstrain_end = 1\n";
  app::AccuracyOptions opt;
  opt.scene_path = scene.string();
  opt.out_dir = dir.string();
  opt.window = 5e-4;
  opt.prep_strain = 0.05;
  opt.ladders = {"dt", "skin", "mu0"};
  const auto rows = app::run_accuracy(opt);
  CHECK(fs::exists(dir / "accuracy.csv"));
  CHECK(fs::exists(dir / "accuracy.md"));
  CHECK(fs::exists(dir / "accuracy.png"));
  double err_dt_fine = -1, err_dt_coarse = -1;
  for (const auto& r : rows) {
    CAPTURE(r.setting);
    CHECK(r.particle_steps_per_second > 0);
    CHECK(std::isfinite(r.sigma));
    // The skin changes which pairs are listed and when positions are wrapped, never a force:
    // only round-off (wrapped coordinates round differently), here far below the noise.
    if (r.ladder == "skin")
      CHECK(r.err_sigma < 1e-6);
    if (r.setting.find("lean") != std::string::npos) // the lean mu = 0 plan: same trajectory
      CHECK(r.err_sigma == 0.0);
    if (r.setting == "dt=0.05")
      err_dt_fine = r.err_sigma;
    if (r.setting == "dt=1")
      err_dt_coarse = r.err_sigma;
  }
  CHECK(err_dt_fine >= 0);
  CHECK(err_dt_coarse > err_dt_fine);
}
