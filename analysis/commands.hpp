#pragma once
/// \file commands.hpp
/// The analysis subcommands of the `avalanche` CLI: analyze, fss, figures, export, events.

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "analysis/analyze.hpp"

namespace av::analysis {

/// The arguments of `avalanche analyze` (and the keywords of the Python module's analyze()).
struct AnalyzeArgs {
  std::vector<std::string> runs;
  std::string out, json;
  std::vector<double> s_window, t_window, scaling_window, spectrum_window; ///< empty or {lo, hi}
  std::size_t bootstrap = 1000;
  std::uint64_t seed = 20240601;
  bool no_scan = false, quiet = false;
  int pdf_bins = 10, avg_bins = 5;
  double steady_from = -1; ///< < 0: the runs' own steady_from
  std::string size_unit;   ///< empty: the runs' own analysis.size_unit
};

/// The analysis options the arguments ask for; throws std::runtime_error on a bad window
/// (naming its flag).
AnalyzeOptions analyze_options(const AnalyzeArgs& a);

/// Adds `analyze`, `fss`, `figures`, `export` and `events` to the app. Each callback prints a clear
/// message on stderr and throws CLI::RuntimeError(1) on failure.
void register_commands(CLI::App& app);

/// Runs analysis/figures.py on the stats files with `/usr/bin/python3`; returns its exit status.
/// The script is $AVALANCHE_FIGURES_SCRIPT if set, else the source tree's copy (compile
/// definition), else <exe dir>/../share/avalanche/figures.py; the interpreter is
/// $AVALANCHE_PYTHON if set.
int run_figures(const std::vector<std::string>& stats, const std::string& out_dir, int dpi);

/// A helper script shipped in analysis/ (`name`), or the file named by the environment variable
/// `env_override` when set; empty if none is found.
std::string script_path(const std::string& name, const char* env_override = nullptr);
/// Runs `script` with the figures interpreter (AVALANCHE_PYTHON, else /usr/bin/python3);
/// returns its exit status.
int run_python(const std::string& script, const std::vector<std::string>& args);
/// The figures script that run_figures() would use (empty if none is found).
std::string figures_script_path();

} // namespace av::analysis
