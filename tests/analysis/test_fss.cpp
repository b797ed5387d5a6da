// Finite-size scaling with planted exponents: synthetic runs at five sizes whose <S>, S_c and
// <dgamma> follow known powers of N exactly, through analyze_runs (analysis/analyze.cpp), which
// must give back alpha, chi, d_f and tau = 2 - alpha d / d_f.
#include <doctest/doctest.h>

#include <unistd.h>

#include "analysis/analyze.hpp"
#include "synthetic_run.hpp"

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

using namespace av::analysis;
using av::analysis::testing::SyntheticRun;
using av::analysis::testing::write_synthetic_run;
namespace fs = std::filesystem;

namespace {

// The paper's frictionless exponents (SPEC "Numbers"): <S> ~ N^alpha, <dgamma> ~ N^-chi,
// S_c ~ N^(d_f/d) with d = 2, and the prediction tau = 2 - alpha d/d_f = 0.931.
constexpr double alpha = 0.31, chi = 0.62, d_f = 0.58;
// Lognormal sizes: ln <S> = m + s^2/2 and ln S_c = m + 3 s^2/2, so s^2 = ln(S_c/<S>) and m
// follow from the two planted powers of N. S_c/<S> = e^0.3 (N/1024)^(d_f/2 - alpha).
const double ln_mean0 = std::log(0.05), ln_ratio0 = 0.3;

/// Synthetic frictionless runs at `sizes` whose <S>, S_c and <dgamma> follow the planted powers
/// of N, in a fresh directory named by `tag`; returns their paths (each named by N).
std::vector<std::string> planted_runs(const std::string& tag,
                                      const std::vector<std::int64_t>& sizes, std::size_t events) {
  const fs::path dir = fs::temp_directory_path() /
                       ("avalanche-analysis-test-" + tag + "-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::vector<std::string> runs;
  for (std::int64_t n : sizes) {
    const double ln_n = std::log(static_cast<double>(n) / 1024);
    const double ln_mean = ln_mean0 + alpha * ln_n;
    const double s2 = ln_ratio0 + (d_f / 2 - alpha) * ln_n;
    SyntheticRun c;
    c.mu = 0.0;
    c.n = n;
    c.tangential = false;
    c.spectrum = false;
    c.snapshots = false;
    c.series = false;
    c.events = events;
    c.size_log_sd = std::sqrt(s2);
    c.size_log_mean = ln_mean - s2 / 2;
    c.mean_interval = 1e-3 * std::pow(static_cast<double>(n) / 1024, -chi);
    const fs::path file = dir / (std::to_string(n) + ".h5");
    runs.push_back(write_synthetic_run(file.string(), c));
  }
  return runs;
}

} // namespace

TEST_CASE("finite-size scaling of synthetic runs gives back the planted alpha, chi and d_f") {
  const double tau_pred = 2.0 - alpha * 2.0 / d_f;
  const std::vector<std::int64_t> sizes{1024, 2048, 4096, 8192, 16384};
  const std::vector<std::string> runs = planted_runs("fss", sizes, 50000);
  AnalyzeOptions opt;
  opt.mle.bootstrap = 20;
  opt.mle.scan_xlo = false;
  const AnalysisResult r = analyze_runs(runs, opt);
  REQUIRE(r.fss.size() == 1);
  const FssResult& f = r.fss[0];
  REQUIRE(f.ok);
  REQUIRE(f.n.size() == sizes.size());
  MESSAGE("alpha = " << f.alpha << " [" << f.alpha_lo << ", " << f.alpha_hi << "]  chi = " << f.chi
                     << " [" << f.chi_lo << ", " << f.chi_hi << "]  d_f = " << f.d_f << " ["
                     << f.d_f_lo << ", " << f.d_f_hi << "]  tau_pred = " << f.tau_pred << " ["
                     << f.tau_pred_lo << ", " << f.tau_pred_hi << "]");
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    CAPTURE(k);
    CHECK(f.n[k] == static_cast<double>(sizes[k]));
  }
  // Statistical errors per size: <S> 0.3% (lognormal, s^2 ~ 0.3, 5e4 events), S_c ~0.7%,
  // <dgamma> 0.45% (exponential intervals). Over ln N with standard deviation 0.98 and five
  // points the slopes scatter by 0.0014 (alpha), 0.002 (chi) and 0.003 (d_f / 2: d_f 0.006;
  // the fit's own intervals say 0.0014, 0.0021, 0.0038), and tau_pred by
  // (alpha/b^2) x 0.0019 = 0.009, b = d_f / 2. The bounds are ~4 of those, absolute (they bound
  // exponents).
  CHECK(std::abs(f.alpha - alpha) < 0.006);
  CHECK(std::abs(f.chi - chi) < 0.008);
  CHECK(std::abs(f.d_f - d_f) < 0.016);
  CHECK(std::abs(f.tau_pred - tau_pred) < 0.035);
  // The 95% intervals hold the planted values, and are not wider than the scatter allows.
  CHECK(f.alpha_lo < alpha);
  CHECK(f.alpha_hi > alpha);
  CHECK(f.chi_lo < chi);
  CHECK(f.chi_hi > chi);
  CHECK(f.d_f_lo < d_f);
  CHECK(f.d_f_hi > d_f);
  CHECK(f.tau_pred_lo < tau_pred);
  CHECK(f.tau_pred_hi > tau_pred);
  // Widths: 2 t(0.975, 3 dof) = 6.4 standard errors, with 50% of room for the scatter of the
  // errors themselves.
  CHECK(f.alpha_hi - f.alpha_lo < 0.015);
  CHECK(f.chi_hi - f.chi_lo < 0.02);
  CHECK(f.d_f_hi - f.d_f_lo < 0.036);
  CHECK(f.tau_pred_hi - f.tau_pred_lo < 0.08);
  // The means it fitted are the catalogues' (exact in expectation: 0.3% and 0.7% errors).
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    CAPTURE(k);
    const double ln_n = std::log(f.n[k] / 1024);
    CHECK(f.mean_s[k] ==
          doctest::Approx(std::exp(ln_mean0 + alpha * ln_n)).epsilon(0.015).scale(0));
    CHECK(f.s_c[k] ==
          doctest::Approx(std::exp(ln_mean0 + ln_ratio0 + d_f / 2 * ln_n)).epsilon(0.035).scale(0));
    CHECK(f.mean_dg[k] ==
          doctest::Approx(1e-3 * std::pow(f.n[k] / 1024, -chi)).epsilon(0.025).scale(0));
  }
}

TEST_CASE("the finite-size fits of grids analysed apart, from their JSON summaries, are those of "
          "one analysis of all their runs (avalanche fss)") {
  // A campaign's waves: sizes 1024, 4096 and 16384 in one grid, 2048 and 8192 in another (as
  // paper-full's wave mu0 holds N = 8192 and wave sizes the others), each analysed on its own.
  const std::vector<std::string> runs =
      planted_runs("fss-apart", {1024, 2048, 4096, 8192, 16384}, 4000);
  AnalyzeOptions opt;
  opt.mle.bootstrap = 20;
  opt.mle.scan_xlo = false;
  const AnalysisResult all = analyze_runs(runs, opt);
  REQUIRE(all.fss.size() == 1);
  const AnalysisResult a = analyze_runs({runs[0], runs[2], runs[4]}, opt);
  const AnalysisResult b = analyze_runs({runs[1], runs[3]}, opt);
  std::vector<GroupStats> groups;
  for (const AnalysisResult* r : {&b, &a}) { // N = 2048, 8192, then 1024, 4096, 16384: unsorted
    // Through the text of the summary, as `avalanche fss` reads the files.
    const nlohmann::json j = nlohmann::json::parse(summary_json(*r).dump(2));
    for (GroupStats& g : groups_for_fss(j, "wave.json"))
      groups.push_back(std::move(g));
  }
  AnalysisResult apart;
  apart.fss = finite_size_scaling(groups);
  REQUIRE(apart.fss.size() == 1);
  CHECK(apart.fss[0].n == std::vector<double>{1024, 2048, 4096, 8192, 16384});
  // The same fits to the last bit: the JSON's 17 digits carry every double exactly.
  CHECK(summary_json(apart).at("across") == summary_json(all).at("across"));
  CHECK(apart.fss[0].alpha == all.fss[0].alpha);
  CHECK(apart.fss[0].tau_fit_mle == all.fss[0].tau_fit_mle); // the N = 16384 group's fit
  // Each grid alone fits its own sizes only (three here), not the five.
  CHECK(a.fss.at(0).n.size() == 3);

  // What is not a summary is refused, naming the file.
  CHECK_THROWS_WITH_AS(groups_for_fss(nlohmann::json{{"format", "other"}}, "x.json"),
                       doctest::Contains("x.json: not a JSON summary"), std::runtime_error);
  nlohmann::json cut = summary_json(a);
  cut["groups"][0]["means"].erase("S_c");
  CHECK_THROWS_WITH_AS(groups_for_fss(cut, "cut.json"), doctest::Contains("cut.json: "),
                       std::runtime_error);
}
