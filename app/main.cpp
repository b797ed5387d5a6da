// avalanche: the command-line entry point. Exit status (README): 0 done; 1 other errors; 2 bad
// input (a bad scene or command line, CLI11's own errors included; a run that cannot fit in
// memory or on disk); 3 a numerical blow-up; 4 an I/O error (no space left, file-size limit,
// device error, a damaged checkpoint); 128 + signal after SIGINT/SIGTERM (130, 143).
#include <csignal>
#include <cstdio>
#include <iostream>
#include <new>
#include <sstream>

#include <CLI/CLI.hpp>

#include "analysis/commands.hpp"
#include "app/accuracy_command.hpp"
#include "app/run_command.hpp"
#include "app/verify_command.hpp"
#include "engine/blow_up.hpp"
#include "engine/h5.hpp"
#include "engine/scene.hpp"

namespace {
constexpr int status_error = 1, status_bad_input = 2, status_blow_up = 3, status_io_error = 4;
}

int main(int argc, char** argv) {
  av::h5::skip_cleanup_at_exit(); // before any HDF5 call
  // Beyond a file-size limit (ulimit -f) writes then fail with EFBIG, reported like a full disk,
  // instead of the signal killing the run mid-write.
  std::signal(SIGXFSZ, SIG_IGN);

  CLI::App app{"avalanche: sheared frictional disks and their avalanches"};
  app.require_subcommand(1);
  app.fallthrough(); // --verbose may follow the subcommand
  app.add_flag_callback(
      "--verbose", [] { av::h5::set_verbose(true); },
      "with an I/O error, also print HDF5's own error stack");

  av::app::RunOptions ro;
  auto* run = app.add_subcommand("run", "pack, shear and record a scene into an HDF5 run file");
  auto* scene_opt =
      run->add_option("scene", ro.scene_path, "scene TOML file")->check(CLI::ExistingFile);
  auto* restart_opt =
      run->add_option("--restart", ro.restart,
                      "continue this run file from its checkpoint (--set may change "
                      "shear.strain_end, shear.steps and output cadences)")
          ->check(CLI::ExistingFile)
          ->excludes(scene_opt);
  auto* output_opt = run->add_option("-o,--output", ro.output, "run file (overrides output.path)");
  run->add_option("--set", ro.overrides, "override a scene key: section.key=value")->take_all();
  run->add_option("--threads", ro.threads, "worker threads (default: all cores)")
      ->check(CLI::Range(1, 1024));
  auto* overwrite_opt = run->add_flag("--overwrite", ro.overwrite, "replace an existing run file");
  restart_opt->excludes(output_opt)->excludes(overwrite_opt);
  run->add_flag("--quiet", ro.quiet, "no summary lines");
  int run_status = 0;
  run->callback([&] {
    if (ro.scene_path.empty() && ro.restart.empty())
      throw CLI::RequiredError("a scene file or --restart RUN.h5");
    // SIGINT/SIGTERM: checkpoint and stop cleanly; exit with the shell's 128 + signal.
    av::app::install_stop_handlers();
    const av::app::RunSummary sum = av::app::run(ro);
    if (sum.stopped_by_signal)
      run_status = 128 + sum.stopped_by_signal;
  });

  std::string plan_scene;
  std::vector<std::string> plan_overrides;
  auto* plan = app.add_subcommand("plan", "print the systems a scene schedules, in order");
  plan->add_option("scene", plan_scene, "scene TOML file")->required()->check(CLI::ExistingFile);
  plan->add_option("--set", plan_overrides, "override a scene key: section.key=value")->take_all();
  plan->callback([&] {
    const av::SceneConfig s = av::load_scene(plan_scene, plan_overrides);
    std::cout << av::app::plan_text(s);
  });

  auto* keys = app.add_subcommand("keys", "list every scene key with units and default");
  keys->callback([] {
    for (const auto& [k, v] : av::scene_values(av::SceneConfig{})) {
      std::cout << k.section << "." << k.key << " = ";
      std::visit([](const auto& x) { std::cout << x; }, v);
      std::cout << "  (" << k.units << ")  " << k.doc;
      if (k.choices)
        std::cout << " [one of: " << k.choices << "]";
      std::cout << "\n";
    }
  });

  av::app::AccuracyOptions acc;
  std::string acc_ladders;
  auto* accuracy = app.add_subcommand(
      "accuracy", "what accuracy costs: ladders of dt, shear rate, skin and effects against time");
  accuracy->add_option("scene", acc.scene_path, "reference scene TOML")
      ->required()
      ->check(CLI::ExistingFile);
  accuracy->add_option("-o,--output", acc.out_dir, "output directory (CSV, Markdown, PNG)")
      ->required();
  accuracy->add_option("--set", acc.overrides, "override a scene key: section.key=value")
      ->take_all();
  accuracy->add_option("--window", acc.window, "strain sheared per rung")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  accuracy->add_option("--prep-strain", acc.prep_strain, "pre-shear of the common start state")
      ->capture_default_str();
  accuracy->add_option("--ladders", acc_ladders, "comma list of dt,rate,skin,effects,mu0")
      ->default_str("dt,rate,skin,effects,mu0");
  accuracy->add_option("--s-window", acc.s_lo, "lower end of the MLE window for P(S)")
      ->capture_default_str();
  accuracy->add_option("--threads", acc.threads, "worker threads")->capture_default_str();
  accuracy->add_flag("!--no-plot", acc.plot, "skip the PNG");
  accuracy->callback([&] {
    acc.ladders.clear();
    std::stringstream ss(acc_ladders.empty() ? "dt,rate,skin,effects,mu0" : acc_ladders);
    for (std::string item; std::getline(ss, item, ',');)
      if (!item.empty())
        acc.ladders.push_back(item);
    av::app::run_accuracy(acc);
    std::cout << "accuracy: wrote " << acc.out_dir << "/accuracy.{csv,md,png}\n";
  });

  std::vector<std::string> verify_files;
  bool verify_json = false;
  int verify_status = 0;
  auto* verify = app.add_subcommand(
      "verify", "check run files: complete, restartable, every checksum, continuous in steps");
  verify->add_option("runs", verify_files, "run files (HDF5)")->required();
  verify->add_flag("--json", verify_json, "one JSON document with everything instead of lines");
  verify->callback(
      [&] { verify_status = av::app::run_verify(verify_files, verify_json, std::cout); });

  av::analysis::register_commands(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int status = app.exit(e); // prints the help or CLI11's one-line message
    // CLI::RuntimeError carries a subcommand's own status; CLI11's errors (codes 100-114:
    // unknown option, bad value, missing argument) are bad input.
    return status == 0 || dynamic_cast<const CLI::RuntimeError*>(&e) ? status : status_bad_input;
  } catch (const av::SceneError& e) {
    std::fprintf(stderr, "avalanche: scene error: %s\n", e.what());
    return status_bad_input;
  } catch (const av::BlowUp& e) {
    std::fprintf(stderr, "avalanche: stopped: %s\n", e.what());
    return status_blow_up;
  } catch (const av::h5::IoError& e) {
    std::fprintf(stderr, "avalanche: I/O error: %s\n", e.what());
    return status_io_error;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "avalanche: error: out of memory\n");
    return status_error;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "avalanche: error: %s\n", e.what());
    return status_error;
  }
  return run_status != 0 ? run_status : verify_status;
}
