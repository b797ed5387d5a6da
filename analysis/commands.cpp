#include "analysis/commands.hpp"

#include "analysis/analyze.hpp"
#include "analysis/events.hpp"
#include "analysis/export_xyz.hpp"
#include "engine/h5.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

extern char** environ;

namespace av::analysis {

namespace fs = std::filesystem;

namespace {

Window window_from(const std::vector<double>& v, Window fallback, const char* what) {
  if (v.empty())
    return fallback;
  if (v.size() != 2 || !(v[0] > 0) || !(v[1] > v[0]))
    throw std::runtime_error(std::string(what) + " needs two values 0 < lo < hi");
  return {v[0], v[1]};
}

struct FssArgs {
  std::vector<std::string> summaries;
  std::string out, json;
  bool quiet = false;
};

/// `avalanche fss`: the finite-size fits over the groups of several JSON summaries, as one
/// analysis of all their runs would fit them (analysis::groups_for_fss).
void do_fss(const FssArgs& a) {
  std::vector<GroupStats> groups;
  for (const std::string& path : a.summaries) {
    std::ifstream in(path);
    if (!in)
      throw std::runtime_error("cannot read '" + path + "'");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(path + ": not JSON: " + e.what());
    }
    for (GroupStats& g : groups_for_fss(j, path))
      groups.push_back(std::move(g));
  }
  // In the summaries' order: finite_size_scaling orders each mu's sizes itself, and of a (mu, N)
  // in two summaries it takes the first's.
  AnalysisResult r;
  r.fss = finite_size_scaling(groups);
  if (r.fss.empty())
    r.notes.push_back(fss_none_note);
  if (!a.out.empty())
    write_stats(r, a.out);
  if (!a.json.empty()) {
    const nlohmann::json full = summary_json(r);
    nlohmann::json j = {{"format", full.at("format")},
                        {"format_version", full.at("format_version")},
                        {"across", full.at("across")},
                        {"notes", full.at("notes")}};
    std::ofstream js(a.json);
    if (!js)
      throw std::runtime_error("cannot write '" + a.json + "'");
    js << j.dump(2) << "\n";
  }
  if (!a.quiet)
    print_summary(r, std::cout);
}

struct FiguresArgs {
  std::vector<std::string> stats;
  std::string out_dir;
  int dpi = 150;
};

struct ExportArgs {
  std::string run, format = "xyz", out;
  std::vector<std::size_t> indices;
  std::vector<std::string> species{"H", "He"};
};

[[noreturn]] void fail(const std::string& cmd, const std::exception& e) {
  std::cerr << "avalanche " << cmd << ": error: " << e.what() << "\n";
  throw CLI::RuntimeError(1);
}

/// A subcommand's callback: runs body; CLI errors (their own status) and h5::IoError (the CLI's
/// I/O status, 4) pass through, any other error is reported by fail() (status 1).
template <class Body> auto guarded(const char* cmd, Body body) {
  return [cmd, body] {
    try {
      body();
    } catch (const CLI::Error&) {
      throw;
    } catch (const h5::IoError&) {
      throw;
    } catch (const std::exception& e) {
      fail(cmd, e);
    }
  };
}

void do_analyze(const AnalyzeArgs& a) {
  const AnalysisResult r = analyze_runs(a.runs, analyze_options(a));
  write_stats(r, a.out);
  if (!a.json.empty()) {
    std::ofstream js(a.json);
    if (!js)
      throw std::runtime_error("cannot write '" + a.json + "'");
    js << summary_json(r).dump(2) << "\n";
  }
  if (!a.quiet)
    print_summary(r, std::cout);
}

fs::path exe_dir() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : p.parent_path();
}

} // namespace

AnalyzeOptions analyze_options(const AnalyzeArgs& a) {
  AnalyzeOptions o;
  o.s = window_from(a.s_window, o.s, "--s-window");
  o.t = window_from(a.t_window, o.t, "--t-window");
  o.scaling = window_from(a.scaling_window, o.scaling, "--scaling-window");
  o.spectrum = window_from(a.spectrum_window, o.spectrum, "--spectrum-window");
  o.mle.bootstrap = a.bootstrap;
  o.mle.seed = a.seed;
  o.mle.scan_xlo = !a.no_scan;
  o.pdf_bins_per_decade = a.pdf_bins;
  o.avg_bins_per_decade = a.avg_bins;
  if (a.steady_from >= 0)
    o.steady_from = a.steady_from;
  if (!a.size_unit.empty())
    o.size_unit = a.size_unit;
  return o;
}

std::string script_path(const std::string& name, const char* env_override) {
  if (const char* env = env_override ? std::getenv(env_override) : nullptr; env && *env)
    return fs::exists(env) ? std::string(env) : std::string();
#ifdef AVALANCHE_ANALYSIS_SOURCE_DIR
  if (const fs::path p = fs::path(AVALANCHE_ANALYSIS_SOURCE_DIR) / name; fs::exists(p))
    return p.string();
#endif
  if (const fs::path p = exe_dir() / ".." / "share" / "avalanche" / name; fs::exists(p))
    return p.string();
  return {};
}

std::string figures_script_path() {
  return script_path("figures.py", "AVALANCHE_FIGURES_SCRIPT");
}

int run_python(const std::string& script, const std::vector<std::string>& script_args) {
  const char* py_env = std::getenv("AVALANCHE_PYTHON");
  // Debian's interpreter has matplotlib/h5py/numpy; the python3 on PATH may not.
  const std::string python = py_env && *py_env ? py_env : "/usr/bin/python3";
  std::vector<std::string> args{python, script};
  args.insert(args.end(), script_args.begin(), script_args.end());
  std::vector<char*> argv;
  for (auto& s : args)
    argv.push_back(s.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, python.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
    throw std::runtime_error("cannot start " + python);
  int status = 0;
  if (waitpid(pid, &status, 0) < 0)
    throw std::runtime_error("waitpid failed");
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

int run_figures(const std::vector<std::string>& stats, const std::string& out_dir, int dpi) {
  const std::string script = figures_script_path();
  if (script.empty())
    throw std::runtime_error("figures.py not found (set AVALANCHE_FIGURES_SCRIPT)");
  std::vector<std::string> args{"-o", out_dir, "--dpi", std::to_string(dpi)};
  args.insert(args.end(), stats.begin(), stats.end());
  return run_python(script, args);
}

void register_commands(CLI::App& app) {
  // The argument structs outlive parsing: the callbacks run after app.parse().
  auto aa = std::make_shared<AnalyzeArgs>();
  CLI::App* an = app.add_subcommand("analyze", "Statistics of one or many runs into STATS.h5");
  an->add_option("runs", aa->runs, "run files (HDF5)")->required()->check(CLI::ExistingFile);
  an->add_option("-o,--output", aa->out, "output STATS.h5")->required();
  an->add_option("--json", aa->json, "also write a JSON summary here");
  an->add_option("--s-window", aa->s_window, "fit window for S, S_n, S_t (default 1e-4 1)")
      ->expected(2);
  an->add_option("--t-window", aa->t_window, "fit window for T (default 1e-6 1e-4)")->expected(2);
  an->add_option("--scaling-window", aa->scaling_window,
                 "window of T ~ S^x, M ~ S^x (default 1e-2 1e2)")
      ->expected(2);
  an->add_option("--spectrum-window", aa->spectrum_window,
                 "omega window of the spectrum slope (default 0.1 1)")
      ->expected(2);
  an->add_option("--bootstrap", aa->bootstrap, "bootstrap resamples of the MLE (default 1000)");
  an->add_option("--seed", aa->seed, "bootstrap seed (default 20240601)");
  an->add_flag("--no-xlo-scan", aa->no_scan, "skip the Clauset x_lo scan");
  an->add_option("--pdf-bins", aa->pdf_bins, "PDF bins per decade (default 10)")
      ->check(CLI::Range(1, 100));
  an->add_option("--avg-bins", aa->avg_bins, "binned-average bins per decade (default 5)")
      ->check(CLI::Range(1, 100));
  an->add_option("--steady-from", aa->steady_from,
                 "only events starting after this strain (default: the run's steady_from)");
  an->add_option("--size-unit", aa->size_unit,
                 "unit of S and M: stress (L^2 Delta sigma, SPEC), k_n (/k_n) or pressure "
                 "(/<p>); default: each run's analysis.size_unit")
      ->check(CLI::IsMember({"stress", "k_n", "pressure"}));
  an->add_flag("-q,--quiet", aa->quiet, "no summary table on stdout");
  an->callback(guarded("analyze", [aa] { do_analyze(*aa); }));

  auto fsa = std::make_shared<FssArgs>();
  CLI::App* fss = app.add_subcommand(
      "fss", "Finite-size scaling over the groups of JSON summaries of analyses made apart");
  fss->add_option("summaries", fsa->summaries, "JSON summaries of `avalanche analyze --json`")
      ->required()
      ->check(CLI::ExistingFile);
  fss->add_option("-o,--output", fsa->out,
                  "also write the fits as a STATS.h5 with no groups (for `avalanche figures`)");
  fss->add_option("--json", fsa->json,
                  "write the fits here: the summary's 'across' and 'notes', as analyze names them");
  fss->add_flag("-q,--quiet", fsa->quiet, "no table on stdout");
  fss->callback(guarded("fss", [fsa] { do_fss(*fsa); }));

  auto fa = std::make_shared<FiguresArgs>();
  CLI::App* fi = app.add_subcommand("figures", "PNG figures 1-7 and a snapshot from STATS.h5");
  fi->add_option("stats", fa->stats, "STATS.h5 files")->required()->check(CLI::ExistingFile);
  fi->add_option("-o,--output", fa->out_dir, "output directory")->required();
  fi->add_option("--dpi", fa->dpi, "resolution (default 150)")->check(CLI::Range(30, 1200));
  fi->callback(guarded("figures", [fa] {
    fs::create_directories(fa->out_dir);
    const int rc = run_figures(fa->stats, fa->out_dir, fa->dpi);
    if (rc == 4) // figures.py said which dataset of which file is damaged, in one line
      throw CLI::RuntimeError(4);
    if (rc != 0)
      throw std::runtime_error("figures.py exited with status " + std::to_string(rc));
  }));

  auto ea = std::make_shared<ExportArgs>();
  CLI::App* ex = app.add_subcommand("export", "Write run snapshots in another format");
  ex->add_option("run", ea->run, "run file")->required()->check(CLI::ExistingFile);
  ex->add_option("--format", ea->format, "output format")->check(CLI::IsMember({"xyz"}));
  ex->add_option("-o,--output", ea->out, "output file (default RUN with .xyz)");
  ex->add_option("--snapshot", ea->indices, "snapshot indices to export (default all)");
  ex->add_option("--species-names", ea->species,
                 "species column for species 0,1 (default H He, symbols ASE accepts)")
      ->expected(2);
  ex->callback(guarded("export", [ea] {
    const std::string out =
        ea->out.empty() ? fs::path(ea->run).replace_extension(".xyz").string() : ea->out;
    const std::size_t n = export_xyz(ea->run, out, ea->indices, ea->species);
    std::cout << "wrote " << n << " frame(s) to " << out << "\n";
  }));
  auto eo = std::make_shared<EventOptions>();
  auto ev_run = std::make_shared<std::string>();
  auto ev_json = std::make_shared<std::string>();
  CLI::App* evc = app.add_subcommand(
      "events", "per-event analysis of captured avalanches: D2_min, participating disks, extent, "
                "contacts opened, closed and slid");
  evc->add_option("run", *ev_run, "run file with /events")->required()->check(CLI::ExistingFile);
  evc->add_option("--radius", eo->radius, "D2_min neighbourhood radius in d0 (default 2.5)")
      ->check(CLI::PositiveNumber);
  evc->add_option("--threshold", eo->threshold,
                  "participating when D2_min exceeds this (d0^2; default: the noise floor)")
      ->check(CLI::NonNegativeNumber);
  evc->add_option("--floor-fraction", eo->smallest_fraction,
                  "the smallest events (fraction by S) that set the noise floor (default 0.1)")
      ->check(CLI::Range(0.0, 1.0));
  evc->add_option("--floor-quantile", eo->noise_quantile,
                  "the quantile of their D2_min taken as the floor (default 0.99)")
      ->check(CLI::Range(0.0, 1.0));
  evc->add_option("--json", *ev_json, "also write the report as JSON to this file");
  evc->callback(guarded("events", [eo, ev_run, ev_json] {
    const EventsReport r = analyze_events(*ev_run, *eo, false);
    std::cout << events_table(r);
    if (!ev_json->empty()) {
      std::ofstream os(*ev_json);
      os << events_json(r) << "\n";
      if (!os)
        throw std::runtime_error("cannot write " + *ev_json);
    }
  }));
}

} // namespace av::analysis
