#pragma once
/// \file analyze.hpp
/// The analysis pipeline: group runs by scene, pool their avalanche catalogues, compute every
/// statistic of the paper, and serialize to STATS.h5, a JSON summary and a text table.

#include <cstdint>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/block_average.hpp"
#include "analysis/power_law.hpp"
#include "analysis/scaling.hpp"
#include "analysis/spectrum_fit.hpp"
#include "engine/run_reader.hpp"

namespace av::analysis {

/// A closed fitting window [lo, hi].
struct Window {
  double lo = 0, hi = 0;
};

/// Everything the user can tune; the defaults are the paper's scaling regimes.
struct AnalyzeOptions {
  Window s{1e-4, 1.0};        ///< P(S), P(S_n), P(S_t) (m d0^2/t0^2)
  Window t{1e-6, 1e-4};       ///< P(T) (strain)
  Window scaling{1e-2, 1e2};  ///< T ~ S^x, M ~ S^x
  Window spectrum{1e-1, 1.0}; ///< F(omega) ~ omega^-beta (1/t0)
  int pdf_bins_per_decade = 10;
  int avg_bins_per_decade = 5;
  int spectrum_bins_per_decade = 20;
  MleOptions mle;
  /// Root attributes ignored when deciding whether two runs are the same scene; an entry ending
  /// in '.' is a prefix. Everything else (contact.mu, particles.n, ...) must match to pool.
  std::vector<std::string> ignore_keys{
      "particles.seed", "output.",        "run.",           "checkpoint.", "derived.",
      "format",         "format_version", "engine_version", "complete",    "scene_toml"};
  std::optional<double> steady_from; ///< overrides the catalogues' steady_from
  /// Unit of S and M (analysis.size_unit): "stress" (S = L^2 Delta sigma, m d0^2/t0^2),
  /// "k_n" (Delta sigma / k_n) or "pressure" (Delta sigma / <p>); unset = each run's own.
  std::optional<std::string> size_unit;
  std::size_t max_series_points = 20000;  ///< u(gamma) points kept for figure 1
  std::size_t max_scatter_points = 50000; ///< (S, T, M) events kept for the scatter plots
  double series_window_start = 1.4, series_window_span = 0.1; ///< the paper's 1.4 <= gamma <= 1.5
};

/// One exponent fit of a PDF, both ways.
struct ExponentFit {
  std::string law;
  Window window;
  std::size_t samples = 0; ///< all positive samples of the observable
  LsqExponent lsq;
  MleExponent mle;
};

/// Stress fluctuations u = delta sigma / sqrt(<delta sigma^2>) and friends, pooled over runs.
struct Fluctuations {
  bool present = false;
  double mean_sigma = 0, mean_sigma_n = 0, mean_sigma_t = 0;
  double sd_sigma = 0, sd_sigma_n = 0, sd_sigma_t = 0;
  double corr_u_un = 0, corr_u_ut = 0, corr_un_ut = 0; ///< NaN if a part does not fluctuate
  double ratio_t_n = 0;                                ///< <sigma_t>/<sigma_n>
  std::size_t samples = 0;
  std::vector<double> strain, u, u_n, u_t; ///< window of the first run, for figure 1
};

/// Statistics of one group of runs of the same scene.
struct GroupStats {
  std::string id, key;
  double mu = 0;
  std::int64_t n = 0;
  double box_length = 0;
  double dt = 0, strain_step = 0; ///< from the catalogue (t0, strain per step)
  double steady_strain = 0;
  bool all_complete = true;
  std::vector<std::string> runs;
  std::map<std::string, std::size_t> events; ///< total, normal, tangential
  std::map<std::string, LogPdf> pdfs;        ///< S, T, M, dgamma, S_n, S_t
  std::map<std::string, ExponentFit> fits;   ///< S, T, S_n, S_t
  BinnedAverage t_vs_s, m_vs_s, t_shape, m_shape;
  PowerFit t_fit, m_fit;
  std::vector<double> scatter_s, scatter_t, scatter_m;
  std::map<std::string, MeanSe> means; ///< S, S_n, S_t, dgamma, dgamma_n, dgamma_t, T, M, S_c
  Fluctuations fluct;
  /// Steady-state means with block-average errors: sigma, sigma_n, sigma_t, pressure (m/t0^2),
  /// coordination (2 contacts / N) and sliding_fraction (sliding / contacts).
  std::map<std::string, BlockMean> steady;
  bool has_spectrum = false;
  std::vector<double> omega, power;
  double segments = 0;
  BinnedSpectrum spectrum_binned;
  SpectrumFit spectrum_fit;
  bool has_snapshot = false;
  Snapshot snapshot;
  std::string size_unit = "stress"; ///< unit of S, S_n, S_t and M (AnalyzeOptions::size_unit)
  double size_scale = 1;            ///< S = size_scale * L^2 Delta sigma in SPEC units
  /// Where the events fall against the paper's statements of scale, in this unit: counts in
  /// its windows, the largest S, the S at which <T>(S) reaches the P(T) window's edges, and
  /// M L^2 dt / S of one-step events (1 when S and M share their unit). See scale_checks().
  std::map<std::string, double> scale;
  std::vector<std::string> notes;
};

/// Finite-size scaling at one mu: <S> ~ N^alpha, <dgamma> ~ N^-chi, S_c ~ N^(d_f/d), d = 2.
struct FssResult {
  double mu = 0;
  std::string size_unit = "stress"; ///< of the groups' sizes (GroupStats::size_unit)
  std::vector<double> n, mean_s, se_s, s_c, se_s_c, mean_dg, se_dg;
  PowerFit s_fit, dg_fit, sc_fit; ///< raw log-log slopes
  double alpha = 0, alpha_lo = 0, alpha_hi = 0;
  double chi = 0, chi_lo = 0, chi_hi = 0;
  double d_f = 0, d_f_lo = 0, d_f_hi = 0;
  double tau_pred = 0, tau_pred_lo = 0, tau_pred_hi = 0; ///< 2 - alpha d / d_f (delta method)
  double tau_fit_lsq = 0, tau_fit_mle = 0;               ///< fitted tau at the largest N
  double tau_fit_mle_lo = 0, tau_fit_mle_hi = 0;
  std::int64_t tau_fit_n = 0;
  bool ok = false;
};

struct AnalysisResult {
  AnalyzeOptions options;
  std::vector<GroupStats> groups;
  std::vector<FssResult> fss;
  std::vector<std::string> notes;
};

/// The factor that turns S = L^2 Delta sigma (SPEC units) into `unit`: 1, 1/k_n or 1/<p>.
/// Throws std::runtime_error on an unknown unit or a missing k_n or pressure.
double size_scale(const std::string& unit, double k_n, double mean_pressure);
/// Units of S and of M in `unit` ("m d0^2/t0^2" and "m/t0^3" for stress, else d0^2, 1/t0).
std::string size_units(const std::string& unit);
std::string rate_units(const std::string& unit);

/// Reads and analyses the runs; throws std::runtime_error on unreadable input.
AnalysisResult analyze_runs(const std::vector<std::string>& paths, const AnalyzeOptions& opt);

/// Finite-size scaling at every mu with at least two system sizes among `groups` (the first
/// group of each (mu, N) in their order; those with a finite <S>): what analyze_runs fits over
/// its groups. Throws std::runtime_error when the sizes of one mu are in different units.
std::vector<FssResult> finite_size_scaling(const std::vector<GroupStats>& groups);
/// The note of a result with no such fit (campaigns/collect.py matches its start).
inline constexpr const char* fss_none_note =
    "finite-size scaling n/a: no mu with two or more system sizes N";

/// The groups of a JSON summary (summary_json) with the fields finite_size_scaling reads: mu,
/// N, the size unit, the means of S, S_c and dgamma, and the fit of P(S). The fits of grids
/// analysed apart (the waves of a campaign) are then those of one analysis of all their runs,
/// since a group's numbers depend on its own runs only. `name` names the summary in errors;
/// throws std::runtime_error on another format or a missing field.
std::vector<GroupStats> groups_for_fss(const nlohmann::json& summary, const std::string& name);

/// The JSON summary's (and the Python dicts') format name and version: 1 is still what readers
/// get, the fields of analysis/result_fields.hpp under the names version 1 always had.
inline constexpr const char* summary_format = "avalanche-summary";
inline constexpr int summary_format_version = 1;
/// STATS.h5's: 2 since the result fields (analysis/result_fields.hpp) name it; 1 before, which
/// analysis/figures.py reads through its alias table.
inline constexpr const char* stats_format = "avalanche-stats";
inline constexpr int stats_format_version = 2;

/// Writes STATS.h5 (layout in docs/ANALYSIS.md).
void write_stats(const AnalysisResult& r, const std::string& path);
/// The JSON summary: the result fields without the bulk arrays; per group `fits` and per mu
/// `across`, each fitted quantity with exponent_lsq, exponent_mle (or null), ci95, window.
nlohmann::json summary_json(const AnalysisResult& r);
/// The readable table printed by `avalanche analyze`, read from the summary by its names.
void print_summary(const AnalysisResult& r, std::ostream& os);

} // namespace av::analysis
