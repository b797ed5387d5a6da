#include <doctest/doctest.h>

#include <unistd.h>

#include "analysis/analyze.hpp"
#include "analysis/commands.hpp"
#include "analysis/export_xyz.hpp"
#include "engine/h5.hpp"
#include "synthetic_run.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace av::analysis;
using av::analysis::testing::SyntheticRun;
using av::analysis::testing::write_synthetic_run;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  // Per process: suites of several build trees may run at once on one machine.
  const fs::path d = fs::temp_directory_path() /
                     ("avalanche-analysis-test-" + name + "-" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Counts NaN/null leaves of a JSON document under the keys that must be filled.
void collect_nulls(const nlohmann::json& j, const std::string& path,
                   std::vector<std::string>& out) {
  if (j.is_null())
    out.push_back(path);
  else if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it)
      collect_nulls(it.value(), path + "/" + it.key(), out);
  else if (j.is_array())
    for (std::size_t i = 0; i < j.size(); ++i)
      collect_nulls(j[i], path + "/" + std::to_string(i), out);
}

} // namespace

TEST_CASE("end to end: runs -> STATS.h5 + JSON + figures + extxyz") {
  const fs::path dir = scratch("e2e");
  std::vector<std::string> runs;
  // mu = 0 at two sizes (FSS) without tangential avalanches; mu = 0.1 with two seeds pooled,
  // one of which lacks the spectrum.
  for (std::int64_t n : {256, 1024}) {
    SyntheticRun c;
    c.mu = 0.0;
    c.n = n;
    c.tau = 1.0;
    c.tangential = false;
    c.events = 6000;
    c.s_hi = 3.0 * std::sqrt(static_cast<double>(n) / 256);
    c.snapshots = n == 256;
    runs.push_back(write_synthetic_run((dir / ("mu0_n" + std::to_string(n) + ".h5")).string(), c));
  }
  for (std::int64_t seed : {1, 2}) {
    SyntheticRun c;
    c.mu = 0.1;
    c.n = 256;
    c.seed = seed;
    c.events = 6000;
    c.spectrum = seed == 1;
    runs.push_back(
        write_synthetic_run((dir / ("mu0.1_s" + std::to_string(seed) + ".h5")).string(), c));
  }
  AnalyzeOptions opt;
  opt.mle.bootstrap = 200;
  const AnalysisResult r = analyze_runs(runs, opt);
  REQUIRE(r.groups.size() == 3);
  CHECK(r.groups[0].mu == 0.0);
  CHECK(r.groups[0].n == 256);
  CHECK(r.groups[1].n == 1024);
  CHECK(r.groups[2].mu == doctest::Approx(0.1).epsilon(1e-15).scale(0));
  CHECK(r.groups[2].runs.size() == 2); // seeds pooled
  CHECK(r.groups[2].events.at("total") == 12000);
  CHECK(r.groups[0].events.at("tangential") == 0);
  CHECK_FALSE(r.groups[0].fits.at("S_t").mle.ok); // empty: n/a, not a crash

  const GroupStats& g = r.groups[2];
  MESSAGE("mu=0.1: tau_mle = " << g.fits.at("S").mle.tau << " tau_lsq = " << g.fits.at("S").lsq.tau
                               << " T~S^" << g.t_fit.exponent << " beta = " << g.spectrum_fit.beta
                               << " corner = " << g.spectrum_fit.corner);
  CHECK(std::abs(g.fits.at("S").mle.tau - 1.33) < 0.05);
  CHECK(std::abs(g.t_fit.exponent - 0.5) < 0.05);
  CHECK(g.has_spectrum);
  CHECK(g.segments > 0);
  CHECK(g.fluct.present);
  CHECK(g.fluct.corr_u_un > 0.9);            // sigma is dominated by sigma_n
  CHECK(std::abs(g.fluct.corr_un_ut) < 0.2); // independent parts
  // <sigma_t>/<sigma_n> = 0.001/0.010 up to the series' means of AR(1) noise: relative
  // scatter ~1e-2 x 0.03 (their standard errors over 4000 correlated points), so 3e-3 is ~7 SE.
  CHECK(g.fluct.ratio_t_n == doctest::Approx(0.1).epsilon(3e-3).scale(0));
  CHECK(std::isnan(r.groups[0].fluct.corr_u_ut)); // sigma_t = 0 at mu = 0
  REQUIRE(r.fss.size() == 1);
  CHECK(r.fss[0].mu == 0.0);
  CHECK(std::isfinite(r.fss[0].alpha));
  CHECK(std::isfinite(r.fss[0].tau_pred));

  const fs::path stats = dir / "stats.h5";
  write_stats(r, stats.string());
  CHECK(fs::file_size(stats) > 0);

  const nlohmann::json j = summary_json(r);
  for (const auto& grp : j["groups"])
    for (const char* k : {"S", "T", "S_n", "S_t", "spectrum", "T_vs_S", "M_vs_S"}) {
      REQUIRE(grp["fits"].contains(k));
      for (const char* f : {"exponent_lsq", "exponent_mle", "ci95", "window"})
        CHECK(grp["fits"][k].contains(f));
    }
  for (const char* k : {"alpha", "chi", "d_f"})
    for (const char* f : {"exponent_lsq", "exponent_mle", "ci95", "window"})
      CHECK(j["across"][0][k].contains(f));
  // Complete for the frictional group: every fitted exponent and interval is a number.
  for (const char* k : {"S", "T", "S_n", "S_t", "spectrum", "T_vs_S", "M_vs_S"}) {
    std::vector<std::string> nulls;
    const auto& fit = j["groups"][2]["fits"][k];
    collect_nulls(fit["exponent_lsq"], k, nulls);
    collect_nulls(fit["ci95"], k, nulls);
    collect_nulls(fit["window"], k, nulls);
    CHECK_MESSAGE(nulls.empty(), "null in " << k);
  }
  std::ostringstream table;
  print_summary(r, table);
  CHECK(table.str().find("finite-size scaling") != std::string::npos);
  CHECK(table.str().find("nan") == std::string::npos);
  CHECK(j.dump().find("NaN") == std::string::npos);

  // Figures through the same script `avalanche figures` runs.
  const fs::path figs = dir / "figs";
  fs::create_directories(figs);
  REQUIRE_FALSE(figures_script_path().empty());
  CHECK(run_figures({stats.string()}, figs.string(), 60) == 0);
  for (const char* png :
       {"fig1_stress.png", "fig2_pdf_spectrum.png", "fig3_scaling.png", "fig4_fss.png",
        "fig5_mean_vs_mu.png", "fig6_pdf_parts.png", "fig7_mean_vs_mu_n.png", "snapshot.png"}) {
    CHECK_MESSAGE(fs::exists(figs / png), png);
    if (fs::exists(figs / png))
      CHECK(fs::file_size(figs / png) > 5000);
  }

  // Extended XYZ: two frames, header and the Lees-Edwards lattice.
  const fs::path xyz = dir / "snap.xyz";
  CHECK(export_xyz(runs[0], xyz.string(), {}) == 2);
  std::ifstream in(xyz);
  std::string line;
  std::getline(in, line);
  CHECK(line == "256");
  std::getline(in, line);
  CHECK(line.find("Lattice=\"") == 0);
  CHECK(line.find("Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:omega:R:1") !=
        std::string::npos);
  CHECK(line.find("pbc=\"T T F\"") != std::string::npos);
  std::getline(in, line);
  std::istringstream row(line);
  std::string sp;
  double x = 0, y = 0, z = 1;
  row >> sp >> x >> y >> z;
  CHECK((sp == "H" || sp == "He"));
  CHECK(z == 0.0);
  CHECK(x >= 0.0);
  std::size_t lines = 3;
  while (std::getline(in, line))
    ++lines;
  CHECK(lines == 2 * (256 + 2));
}

TEST_CASE("a file that is not a run is rejected with a message") {
  const fs::path dir = scratch("bad");
  const fs::path p = dir / "not_a_run.h5";
  { av::h5::Handle f = av::h5::create_file(p.string(), true); }
  CHECK_THROWS_WITH_AS(analyze_runs({p.string()}, {}), doctest::Contains("not an avalanche run"),
                       std::runtime_error);
  CHECK_THROWS_AS(analyze_runs({(dir / "missing.h5").string()}, {}), std::runtime_error);
}

TEST_CASE("the CLI subcommands analyze and export run through CLI11") {
  const fs::path dir = scratch("cli");
  SyntheticRun c;
  c.events = 3000;
  c.n = 128;
  const std::string run = write_synthetic_run((dir / "run.h5").string(), c);
  const std::string stats = (dir / "stats.h5").string(), js = (dir / "summary.json").string();
  {
    CLI::App app("avalanche");
    register_commands(app);
    std::vector<std::string> args{"analyze", run,           "-o",           stats, "--json",
                                  js,        "--bootstrap", "50",           "-q",  "--s-window",
                                  "1e-4",    "1",           "--no-xlo-scan"};
    std::reverse(args.begin(), args.end()); // CLI11 parses a reversed vector
    CHECK_NOTHROW(app.parse(args));
  }
  CHECK(fs::exists(stats));
  std::ifstream in(js);
  const auto j = nlohmann::json::parse(in);
  CHECK(j["groups"][0]["fits"]["S"]["window"][0] == doctest::Approx(1e-4).epsilon(1e-15).scale(0));
  CHECK(j["groups"][0]["fits"]["S"]["exponent_mle"].is_number());
  {
    CLI::App app("avalanche");
    register_commands(app);
    std::vector<std::string> args{"export",     run, "--format", "xyz",
                                  "--snapshot", "1", "-o",       (dir / "one.xyz").string()};
    std::reverse(args.begin(), args.end());
    CHECK_NOTHROW(app.parse(args));
  }
  CHECK(fs::exists(dir / "one.xyz"));
  {
    CLI::App app("avalanche");
    register_commands(app);
    std::vector<std::string> args{"export", run,  "--snapshot",
                                  "7",      "-o", (dir / "bad.xyz").string()};
    std::reverse(args.begin(), args.end());
    CHECK_THROWS_AS(app.parse(args), CLI::RuntimeError); // out of range: message + exit 1
  }
}

TEST_CASE("a run with no events, series, spectrum or snapshots is reported as n/a, not a crash") {
  const fs::path dir = scratch("empty");
  SyntheticRun c;
  c.events = 0;
  c.tangential = false;
  c.spectrum = false;
  c.snapshots = false;
  c.series = false;
  const std::string run = write_synthetic_run((dir / "empty.h5").string(), c);
  AnalyzeOptions opt;
  opt.mle.bootstrap = 10;
  const AnalysisResult r = analyze_runs({run}, opt);
  REQUIRE(r.groups.size() == 1);
  const GroupStats& g = r.groups[0];
  CHECK(g.events.at("total") == 0);
  CHECK_FALSE(g.fits.at("S").mle.ok);
  CHECK_FALSE(g.fits.at("S").lsq.ok);
  CHECK_FALSE(g.t_fit.ok);
  CHECK_FALSE(g.fluct.present);
  CHECK_FALSE(g.has_spectrum);
  CHECK(r.fss.empty());
  const fs::path stats = dir / "stats.h5";
  CHECK_NOTHROW(write_stats(r, stats.string()));
  std::ostringstream table;
  print_summary(r, table);
  CHECK(table.str().find("n/a") != std::string::npos);
  CHECK(summary_json(r)["groups"][0]["fits"]["S"]["exponent_mle"].is_null());
  CHECK(run_figures({stats.string()}, (dir / "figs").string(), 40) == 0);
  CHECK(fs::exists(dir / "figs" / "fig2_pdf_spectrum.png"));
  CHECK(fs::exists(dir / "figs" / "snapshot.png"));
  CHECK_THROWS_AS(export_xyz(run, (dir / "x.xyz").string(), {}), std::runtime_error);
}

TEST_CASE("avalanche sizes in another unit: S and M scale by 1/k_n or 1/<p>, T does not") {
  const fs::path dir = scratch("units");
  SyntheticRun c;
  c.events = 3000;
  const std::string run = write_synthetic_run((dir / "run.h5").string(), c);
  AnalyzeOptions opt;
  opt.mle.bootstrap = 20;
  const AnalysisResult stress = analyze_runs({run}, opt);
  opt.size_unit = "k_n";
  const AnalysisResult kn = analyze_runs({run}, opt);
  opt.size_unit = "pressure";
  const AnalysisResult p = analyze_runs({run}, opt);
  const GroupStats &a = stress.groups.at(0), &b = kn.groups.at(0), &q = p.groups.at(0);
  CHECK(a.size_unit == "stress");
  CHECK(a.size_scale == 1.0);
  CHECK(b.size_scale == doctest::Approx(1.0 / 0.0254515));
  CHECK(q.size_scale == doctest::Approx(1.0 / 0.02)); // the synthetic pressure
  for (const char* k : {"S", "S_n", "S_t", "M", "S_c"}) {
    CAPTURE(k);
    CHECK(b.means.at(k).mean ==
          doctest::Approx(a.means.at(k).mean * b.size_scale).epsilon(1e-12).scale(0));
    CHECK(q.means.at(k).mean ==
          doctest::Approx(a.means.at(k).mean * q.size_scale).epsilon(1e-12).scale(0));
  }
  CHECK(b.means.at("T").mean == a.means.at("T").mean);
  CHECK(b.scale.at("s_max") ==
        doctest::Approx(a.scale.at("s_max") * b.size_scale).epsilon(1e-12).scale(0));
  CHECK(b.scale.at("frac_t_in_window") == a.scale.at("frac_t_in_window"));
  // The scale checks read what the catalogue holds: fractions in the windows add up.
  CHECK(a.scale.at("frac_s_in_window") + a.scale.at("frac_s_above_window") +
            a.scale.at("frac_s_below_window") ==
        doctest::Approx(1.0));
  opt.size_unit = "volts";
  CHECK_THROWS_AS(analyze_runs({run}, opt), std::runtime_error);
}
