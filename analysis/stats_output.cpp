// STATS.h5 writer, JSON summary and text table of the analysis (layout: docs/ANALYSIS.md).
#include "analysis/analyze.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <ostream>
#include <sstream>

namespace av::analysis {

namespace {

using nlohmann::json;

/// Units of sizes and drop rates in a group's size unit (GroupStats::size_unit).
struct Units {
  std::string size, rate;
  explicit Units(const std::string& unit) : size(size_units(unit)), rate(rate_units(unit)) {}
};

/// Units of each PDF's abscissa.
std::string pdf_units(const std::string& name, const Units& u) {
  if (name == "S" || name == "S_n" || name == "S_t")
    return u.size;
  if (name == "M")
    return u.rate;
  return "1"; // T and dgamma are strains
}

json num(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}
json pair(double a, double b) {
  return json::array({num(a), num(b)});
}
json nums(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v)
    a.push_back(num(x));
  return a;
}

void write_pdf(hid_t loc, const std::string& name, const LogPdf& p, const Units& units) {
  h5::Handle g = h5::create_group(loc, name);
  const std::string u = pdf_units(name, units);
  h5::write_dataset<double>(g.get(), "edges", p.edges, u);
  h5::write_dataset<double>(g.get(), "centers", p.centers, u);
  h5::write_dataset<double>(g.get(), "density", p.density, "1/(" + u + ")");
  h5::write_dataset<double>(g.get(), "counts", p.counts, "1");
  h5::write_attr(g.get(), "total", static_cast<std::int64_t>(p.total));
}

void write_fit(hid_t loc, const std::string& name, const ExponentFit& f) {
  h5::Handle g = h5::create_group(loc, name);
  h5::write_attr(g.get(), "law", f.law);
  h5::write_attr(g.get(), "window", std::vector<double>{f.window.lo, f.window.hi});
  h5::write_attr(g.get(), "samples", static_cast<std::int64_t>(f.samples));
  const double nan = std::nan("");
  h5::write_attr(g.get(), "lsq_ok", static_cast<std::int64_t>(f.lsq.ok));
  h5::write_attr(g.get(), "tau_lsq", f.lsq.ok ? f.lsq.tau : nan);
  h5::write_attr(g.get(), "tau_lsq_ci95",
                 std::vector<double>{f.lsq.ok ? f.lsq.ci_lo : nan, f.lsq.ok ? f.lsq.ci_hi : nan});
  h5::write_attr(g.get(), "lsq_bins", static_cast<std::int64_t>(f.lsq.bins));
  h5::write_attr(g.get(), "mle_ok", static_cast<std::int64_t>(f.mle.ok));
  h5::write_attr(g.get(), "tau_mle", f.mle.ok ? f.mle.tau : nan);
  h5::write_attr(g.get(), "tau_mle_ci95",
                 std::vector<double>{f.mle.ok ? f.mle.ci_lo : nan, f.mle.ok ? f.mle.ci_hi : nan});
  h5::write_attr(g.get(), "ks", f.mle.ok ? f.mle.ks : nan);
  h5::write_attr(g.get(), "mle_n", static_cast<std::int64_t>(f.mle.n));
  if (f.mle.scanned) {
    h5::write_attr(g.get(), "scan_xlo", f.mle.scan_xlo);
    h5::write_attr(g.get(), "scan_tau", f.mle.scan_tau);
    h5::write_attr(g.get(), "scan_ks", f.mle.scan_ks);
    h5::write_attr(g.get(), "scan_n", static_cast<std::int64_t>(f.mle.scan_n));
  }
  for (const auto& t : f.mle.tests) {
    const std::string p = t.alternative == "truncated_exponential" ? "lr_exp_" : "lr_lognormal_";
    h5::write_attr(g.get(), p + "R", t.log_ratio);
    h5::write_attr(g.get(), p + "z", t.z);
    h5::write_attr(g.get(), p + "p", t.p_value);
    h5::write_attr(g.get(), p + "favoured", t.favoured);
    h5::write_attr(g.get(), p + "params", t.alt_params);
  }
}

void write_binned(hid_t loc, const std::string& name, const BinnedAverage& b,
                  const std::string& xunits, const std::string& yunits) {
  h5::Handle g = h5::create_group(loc, name);
  h5::write_dataset<double>(g.get(), "edges", b.edges, xunits);
  h5::write_dataset<double>(g.get(), "centers", b.centers, xunits);
  h5::write_dataset<double>(g.get(), "mean", b.mean_y, yunits);
  h5::write_dataset<double>(g.get(), "se", b.se_y, yunits);
  h5::write_dataset<double>(g.get(), "count", b.count, "1");
}

void write_power_fit(hid_t obj, const PowerFit& f, Window w) {
  h5::write_attr(obj, "fit_ok", static_cast<std::int64_t>(f.ok));
  h5::write_attr(obj, "exponent", f.ok ? f.exponent : std::nan(""));
  h5::write_attr(obj, "prefactor", f.ok ? f.prefactor : std::nan(""));
  h5::write_attr(obj, "ci95", std::vector<double>{f.ci_lo, f.ci_hi});
  h5::write_attr(obj, "window", std::vector<double>{w.lo, w.hi});
  h5::write_attr(obj, "points", static_cast<std::int64_t>(f.points));
}

std::string mean_units(const std::string& k, const Units& u) {
  if (k.starts_with("S"))
    return u.size;
  if (k == "M")
    return u.rate;
  return "1";
}

const std::vector<std::string> kMeanKeys = {"S",        "S_n", "S_t", "dgamma", "dgamma_n",
                                            "dgamma_t", "T",   "M",   "S_c"};

void write_group(hid_t root, const GroupStats& g, const AnalyzeOptions& opt) {
  h5::Handle h = h5::create_group(root, "groups/" + g.id);
  h5::write_attr(h.get(), "mu", g.mu);
  h5::write_attr(h.get(), "n", g.n);
  h5::write_attr(h.get(), "box_length", g.box_length);
  h5::write_attr(h.get(), "dt", g.dt);
  h5::write_attr(h.get(), "strain_step", g.strain_step);
  h5::write_attr(h.get(), "steady_strain", g.steady_strain);
  h5::write_attr(h.get(), "complete", static_cast<std::int64_t>(g.all_complete));
  h5::write_attr(h.get(), "scene_key", g.key);
  std::string runs;
  for (const auto& r : g.runs)
    runs += (runs.empty() ? "" : "\n") + r;
  h5::write_attr(h.get(), "runs", runs);
  h5::write_attr(h.get(), "run_count", static_cast<std::int64_t>(g.runs.size()));
  std::string notes;
  for (const auto& n : g.notes)
    notes += (notes.empty() ? "" : "\n") + n;
  h5::write_attr(h.get(), "notes", notes);
  for (const auto& [k, v] : g.events)
    h5::write_attr(h.get(), "events_" + k, static_cast<std::int64_t>(v));
  const Units u(g.size_unit);
  h5::write_attr(h.get(), "size_unit", g.size_unit);
  h5::write_attr(h.get(), "size_scale", g.size_scale);
  for (const auto& [k, v] : g.scale)
    h5::write_attr(h.get(), "scale_" + k, v);

  for (const auto& [name, p] : g.pdfs)
    write_pdf(h.get(), "pdf/" + name, p, u);
  for (const auto& [name, f] : g.fits)
    write_fit(h.get(), "fits/" + name, f);

  h5::Handle sc = h5::create_group(h.get(), "scaling");
  write_binned(sc.get(), "T_vs_S", g.t_vs_s, u.size, "1");
  write_binned(sc.get(), "M_vs_S", g.m_vs_s, u.size, u.rate);
  write_binned(sc.get(), "T_shape", g.t_shape, u.size, "(" + u.size + ")^-1/2");
  write_binned(sc.get(), "M_shape", g.m_shape, u.size, u.rate + " (" + u.size + ")^-1/2");
  {
    h5::Handle a = h5::open_group(sc.get(), "T_vs_S");
    write_power_fit(a.get(), g.t_fit, opt.scaling);
    h5::Handle b = h5::open_group(sc.get(), "M_vs_S");
    write_power_fit(b.get(), g.m_fit, opt.scaling);
  }
  h5::Handle ev = h5::create_group(sc.get(), "events");
  h5::write_dataset<double>(ev.get(), "S", g.scatter_s, u.size);
  h5::write_dataset<double>(ev.get(), "T", g.scatter_t, "1");
  h5::write_dataset<double>(ev.get(), "M", g.scatter_m, u.rate);

  h5::Handle me = h5::create_group(h.get(), "means");
  for (const auto& k : kMeanKeys) {
    const MeanSe& m = g.means.at(k);
    const h5::Handle ds = h5::write_scalar(me.get(), k, m.mean, mean_units(k, u));
    h5::write_attr(ds.get(), "se", m.se);
    h5::write_attr(ds.get(), "count", static_cast<std::int64_t>(m.n));
  }

  if (!g.steady.empty()) {
    h5::Handle st = h5::create_group(h.get(), "steady_state");
    for (const auto& [k, b] : g.steady) {
      const bool stress = k.rfind("sigma", 0) == 0 || k == "pressure";
      const h5::Handle ds = h5::write_scalar(st.get(), k, b.mean, stress ? "m/t0^2" : "1");
      h5::write_attr(ds.get(), "se", b.se);
      h5::write_attr(ds.get(), "blocks", static_cast<std::int64_t>(b.blocks));
    }
  }
  if (g.fluct.present) {
    const Fluctuations& f = g.fluct;
    h5::Handle fl = h5::create_group(h.get(), "fluctuations");
    h5::write_dataset<double>(fl.get(), "strain", f.strain, "1");
    h5::write_dataset<double>(fl.get(), "u", f.u, "1");
    h5::write_dataset<double>(fl.get(), "u_n", f.u_n, "1");
    h5::write_dataset<double>(fl.get(), "u_t", f.u_t, "1");
    h5::write_attr(fl.get(), "mean_sigma", f.mean_sigma);
    h5::write_attr(fl.get(), "mean_sigma_n", f.mean_sigma_n);
    h5::write_attr(fl.get(), "mean_sigma_t", f.mean_sigma_t);
    h5::write_attr(fl.get(), "sd_sigma", f.sd_sigma);
    h5::write_attr(fl.get(), "sd_sigma_n", f.sd_sigma_n);
    h5::write_attr(fl.get(), "sd_sigma_t", f.sd_sigma_t);
    h5::write_attr(fl.get(), "corr_u_un", f.corr_u_un);
    h5::write_attr(fl.get(), "corr_u_ut", f.corr_u_ut);
    h5::write_attr(fl.get(), "corr_un_ut", f.corr_un_ut);
    h5::write_attr(fl.get(), "ratio_sigma_t_sigma_n", f.ratio_t_n);
    h5::write_attr(fl.get(), "samples", static_cast<std::int64_t>(f.samples));
    h5::write_attr(fl.get(), "stress_units", std::string("m/t0^2"));
  }

  if (g.has_spectrum) {
    h5::Handle sp = h5::create_group(h.get(), "spectrum");
    h5::write_dataset<double>(sp.get(), "omega", g.omega, "1/t0");
    h5::write_dataset<double>(sp.get(), "power", g.power, "(m/t0^3)^2 t0^2");
    h5::write_dataset<double>(sp.get(), "omega_binned", g.spectrum_binned.omega, "1/t0");
    h5::write_dataset<double>(sp.get(), "power_binned", g.spectrum_binned.power, "(m/t0^3)^2 t0^2");
    const SpectrumFit& f = g.spectrum_fit;
    h5::write_attr(sp.get(), "segments", g.segments);
    h5::write_attr(sp.get(), "fit_ok", static_cast<std::int64_t>(f.ok));
    h5::write_attr(sp.get(), "beta", f.ok ? f.beta : std::nan(""));
    h5::write_attr(sp.get(), "beta_ci95", std::vector<double>{f.ci_lo, f.ci_hi});
    h5::write_attr(sp.get(), "window", std::vector<double>{opt.spectrum.lo, opt.spectrum.hi});
    h5::write_attr(sp.get(), "corner_frequency", f.corner);
    h5::write_attr(sp.get(), "corner_ok", static_cast<std::int64_t>(f.corner_ok));
    h5::write_attr(sp.get(), "plateau", f.plateau);
  }

  if (g.has_snapshot) {
    const Snapshot& s = g.snapshot;
    h5::Handle sn = h5::create_group(h.get(), "snapshot");
    h5::write_attr(sn.get(), "strain", s.strain);
    h5::write_attr(sn.get(), "box_length", s.box_length);
    h5::write_attr(sn.get(), "box_offset", s.box_offset);
    h5::write_dataset<double>(sn.get(), "x", s.x, "d0");
    h5::write_dataset<double>(sn.get(), "y", s.y, "d0");
    h5::write_dataset<double>(sn.get(), "radius", s.radius, "d0");
    h5::write_dataset<std::int64_t>(sn.get(), "species", s.species, "1");
    h5::write_attr(sn.get(), "has_contacts", static_cast<std::int64_t>(s.has_contacts));
    if (s.has_contacts) {
      h5::write_dataset<std::int64_t>(sn.get(), "contact_i", s.ci, "1");
      h5::write_dataset<std::int64_t>(sn.get(), "contact_j", s.cj, "1");
      h5::write_dataset<double>(sn.get(), "contact_fn", s.fn, "m d0/t0^2");
      h5::write_dataset<double>(sn.get(), "contact_ft", s.ft, "m d0/t0^2");
      h5::write_dataset<std::int64_t>(sn.get(), "contact_sliding", s.sliding, "1");
    }
  }
}

void write_across(hid_t root, const AnalysisResult& r) {
  h5::Handle a = h5::create_group(root, "across");
  h5::Handle t = h5::create_group(a.get(), "mu_table");
  std::vector<double> mu, n;
  std::vector<std::string> ids;
  for (const auto& g : r.groups) {
    mu.push_back(g.mu);
    n.push_back(static_cast<double>(g.n));
  }
  h5::write_dataset<double>(t.get(), "mu", mu, "1");
  h5::write_dataset<double>(t.get(), "n", n, "1");
  // One unit for the table: the groups' if they agree, else the table says "mixed".
  std::string unit = r.groups.empty() ? "stress" : r.groups.front().size_unit;
  for (const auto& g : r.groups)
    if (g.size_unit != unit)
      unit = "mixed";
  h5::write_attr(t.get(), "size_unit", unit);
  const Units u(unit);
  for (const auto& k : kMeanKeys) {
    std::vector<double> m, se;
    for (const auto& g : r.groups) {
      m.push_back(g.means.at(k).mean);
      se.push_back(g.means.at(k).se);
    }
    h5::write_dataset<double>(t.get(), "mean_" + k, m, mean_units(k, u));
    h5::write_dataset<double>(t.get(), "se_" + k, se, mean_units(k, u));
  }
  std::string gid;
  for (const auto& g : r.groups)
    gid += (gid.empty() ? "" : "\n") + g.id;
  h5::write_attr(t.get(), "groups", gid);

  for (std::size_t i = 0; i < r.fss.size(); ++i) {
    const FssResult& f = r.fss[i];
    char name[32];
    std::snprintf(name, sizeof name, "fss/f%03zu", i);
    h5::Handle g = h5::create_group(a.get(), name);
    h5::write_attr(g.get(), "mu", f.mu);
    h5::write_attr(g.get(), "size_unit", f.size_unit);
    const std::string su = size_units(f.size_unit);
    h5::write_dataset<double>(g.get(), "n", f.n, "1");
    h5::write_dataset<double>(g.get(), "mean_S", f.mean_s, su);
    h5::write_dataset<double>(g.get(), "se_S", f.se_s, su);
    h5::write_dataset<double>(g.get(), "S_c", f.s_c, su);
    h5::write_dataset<double>(g.get(), "se_S_c", f.se_s_c, su);
    h5::write_dataset<double>(g.get(), "mean_dgamma", f.mean_dg, "1");
    h5::write_dataset<double>(g.get(), "se_dgamma", f.se_dg, "1");
    h5::write_attr(g.get(), "alpha", f.alpha);
    h5::write_attr(g.get(), "alpha_ci95", std::vector<double>{f.alpha_lo, f.alpha_hi});
    h5::write_attr(g.get(), "alpha_prefactor", f.s_fit.prefactor);
    h5::write_attr(g.get(), "chi", f.chi);
    h5::write_attr(g.get(), "chi_ci95", std::vector<double>{f.chi_lo, f.chi_hi});
    h5::write_attr(g.get(), "chi_prefactor", f.dg_fit.prefactor);
    h5::write_attr(g.get(), "d_f", f.d_f);
    h5::write_attr(g.get(), "d_f_ci95", std::vector<double>{f.d_f_lo, f.d_f_hi});
    h5::write_attr(g.get(), "S_c_prefactor", f.sc_fit.prefactor);
    h5::write_attr(g.get(), "tau_pred", f.tau_pred);
    h5::write_attr(g.get(), "tau_pred_ci95", std::vector<double>{f.tau_pred_lo, f.tau_pred_hi});
    h5::write_attr(g.get(), "tau_fit_mle", f.tau_fit_mle);
    h5::write_attr(g.get(), "tau_fit_mle_ci95",
                   std::vector<double>{f.tau_fit_mle_lo, f.tau_fit_mle_hi});
    h5::write_attr(g.get(), "tau_fit_lsq", f.tau_fit_lsq);
    h5::write_attr(g.get(), "tau_fit_n", f.tau_fit_n);
  }
}

json fit_json(const ExponentFit& f) {
  json j;
  j["law"] = f.law;
  j["window"] = pair(f.window.lo, f.window.hi);
  j["samples"] = f.samples;
  j["exponent_lsq"] = f.lsq.ok ? num(f.lsq.tau) : json(nullptr);
  j["ci95_lsq"] = f.lsq.ok ? pair(f.lsq.ci_lo, f.lsq.ci_hi) : json(nullptr);
  j["lsq_bins"] = f.lsq.bins;
  j["exponent_mle"] = f.mle.ok ? num(f.mle.tau) : json(nullptr);
  j["ci95_mle"] = f.mle.ok ? pair(f.mle.ci_lo, f.mle.ci_hi) : json(nullptr);
  j["ci95"] = f.mle.ok ? j["ci95_mle"] : j["ci95_lsq"];
  j["ks"] = f.mle.ok ? num(f.mle.ks) : json(nullptr);
  j["mle_samples"] = f.mle.n;
  if (f.mle.scanned)
    j["clauset_xlo"] = {{"x_lo", num(f.mle.scan_xlo)},
                        {"exponent_mle", num(f.mle.scan_tau)},
                        {"ks", num(f.mle.scan_ks)},
                        {"samples", f.mle.scan_n}};
  json lr = json::object();
  for (const auto& t : f.mle.tests)
    lr[t.alternative] = {
        {"R", num(t.log_ratio)}, {"z", num(t.z)}, {"p", num(t.p_value)}, {"favoured", t.favoured}};
  j["likelihood_ratio"] = lr;
  return j;
}

json power_json(const std::string& law, const PowerFit& f, Window w) {
  return {{"law", law},
          {"window", pair(w.lo, w.hi)},
          {"exponent_lsq", f.ok ? num(f.exponent) : json(nullptr)},
          {"exponent_mle", nullptr},
          {"ci95", f.ok ? pair(f.ci_lo, f.ci_hi) : json(nullptr)},
          {"points", f.points}};
}

std::string fmt(double v, int prec = 3) {
  if (!std::isfinite(v))
    return "n/a";
  std::ostringstream os;
  os << std::setprecision(prec) << v;
  return os.str();
}

/// "[lo, hi]" (built with a stream: GCC 12 warns falsely on "literal" + std::string&&).
std::string bracket(double lo, double hi) {
  std::ostringstream os;
  os << "[" << fmt(lo, 2) << ", " << fmt(hi, 2) << "]";
  return os.str();
}

std::string fmt_ci(double v, double lo, double hi, bool ok) {
  if (!ok || !std::isfinite(v))
    return "n/a";
  std::ostringstream os;
  os << std::fixed << std::setprecision(3) << v << " [" << lo << ", " << hi << "]";
  return os.str();
}

} // namespace

void write_stats(const AnalysisResult& r, const std::string& path) {
  // Written under a temporary name and renamed when complete: a write that fails (a full disk)
  // leaves no STATS.h5 that looks finished.
  const std::string partial = path + ".partial";
  try {
    h5::Handle f = h5::create_file(partial, true);
    h5::Handle root = h5::open_group(f.get(), "/");
    h5::write_attr(root.get(), "format", std::string("avalanche-stats"));
    h5::write_attr(root.get(), "format_version", std::int64_t{1});
    const AnalyzeOptions& o = r.options;
    h5::write_attr(root.get(), "window_S", std::vector<double>{o.s.lo, o.s.hi});
    h5::write_attr(root.get(), "window_T", std::vector<double>{o.t.lo, o.t.hi});
    h5::write_attr(root.get(), "window_scaling", std::vector<double>{o.scaling.lo, o.scaling.hi});
    h5::write_attr(root.get(), "window_spectrum",
                   std::vector<double>{o.spectrum.lo, o.spectrum.hi});
    h5::write_attr(root.get(), "bootstrap", static_cast<std::int64_t>(o.mle.bootstrap));
    h5::write_attr(root.get(), "bootstrap_seed", static_cast<std::int64_t>(o.mle.seed));
    std::string notes;
    for (const auto& n : r.notes)
      notes += (notes.empty() ? "" : "\n") + n;
    h5::write_attr(root.get(), "notes", notes);
    h5::create_group(root.get(), "groups");
    for (const auto& g : r.groups)
      write_group(root.get(), g, o);
    write_across(root.get(), r);
    root.reset();
    f.close();
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(partial, ec);
    throw;
  }
  std::filesystem::rename(partial, path);
}

json summary_json(const AnalysisResult& r) {
  json out;
  out["format"] = "avalanche-summary";
  out["format_version"] = 1;
  json groups = json::array();
  for (const auto& g : r.groups) {
    json j;
    j["id"] = g.id;
    j["mu"] = g.mu;
    j["n"] = g.n;
    j["runs"] = g.runs;
    j["complete"] = g.all_complete;
    j["events"] = g.events;
    j["size_unit"] = g.size_unit;
    j["size_scale"] = num(g.size_scale);
    json checks = json::object();
    for (const auto& [k, v] : g.scale)
      checks[k] = num(v);
    j["scale_checks"] = checks;
    // The binned curves behind the figures, so that reports can draw and read them without
    // STATS.h5: PDFs (centers, density, counts) and the binned scaling averages.
    json pdfs = json::object();
    for (const auto& [name, pdf] : g.pdfs)
      pdfs[name] = {{"centers", nums(pdf.centers)},
                    {"density", nums(pdf.density)},
                    {"counts", nums(pdf.counts)}};
    j["pdfs"] = pdfs;
    json binned = json::object();
    for (const auto& [name, b] : {std::pair<const char*, const BinnedAverage*>{"T_vs_S", &g.t_vs_s},
                                  {"M_vs_S", &g.m_vs_s},
                                  {"T_shape", &g.t_shape},
                                  {"M_shape", &g.m_shape}})
      binned[name] = {{"centers", nums(b->centers)},
                      {"mean", nums(b->mean_y)},
                      {"se", nums(b->se_y)},
                      {"count", nums(b->count)}};
    j["binned"] = binned;
    j["steady_strain"] = num(g.steady_strain);
    json fits;
    for (const auto& [name, f] : g.fits)
      fits[name] = fit_json(f);
    const SpectrumFit& s = g.spectrum_fit;
    fits["spectrum"] = {
        {"law", "F(omega) ~ omega^-beta"},
        {"window", pair(r.options.spectrum.lo, r.options.spectrum.hi)},
        {"exponent_lsq", g.has_spectrum && s.ok ? num(s.beta) : json(nullptr)},
        {"exponent_mle", nullptr},
        {"ci95", g.has_spectrum && s.ok ? pair(s.ci_lo, s.ci_hi) : json(nullptr)},
        {"corner_frequency", g.has_spectrum && s.corner_ok ? num(s.corner) : json(nullptr)},
        {"segments", g.segments}};
    fits["T_vs_S"] = power_json("<T>(S) ~ S^x", g.t_fit, r.options.scaling);
    fits["M_vs_S"] = power_json("<M>(S) ~ S^x", g.m_fit, r.options.scaling);
    j["fits"] = fits;
    json means;
    for (const auto& [k, m] : g.means)
      means[k] = {{"mean", num(m.mean)}, {"se", num(m.se)}, {"count", m.n}};
    j["means"] = means;
    const Fluctuations& f = g.fluct;
    j["fluctuations"] = f.present ? json{{"corr_u_un", num(f.corr_u_un)},
                                         {"corr_u_ut", num(f.corr_u_ut)},
                                         {"corr_un_ut", num(f.corr_un_ut)},
                                         {"mean_sigma", num(f.mean_sigma)},
                                         {"mean_sigma_n", num(f.mean_sigma_n)},
                                         {"mean_sigma_t", num(f.mean_sigma_t)},
                                         {"ratio_sigma_t_sigma_n", num(f.ratio_t_n)}}
                                  : json(nullptr);
    j["notes"] = g.notes;
    json steady = json::object();
    for (const auto& [k, b] : g.steady)
      steady[k] = {{"mean", num(b.mean)}, {"se", num(b.se)}, {"blocks", b.blocks}};
    j["steady_state"] = steady;
    groups.push_back(j);
  }
  out["groups"] = groups;
  json across = json::array();
  for (const auto& f : r.fss) {
    const json win = pair(f.n.front(), f.n.back());
    across.push_back({{"mu", f.mu},
                      {"n", f.n},
                      {"alpha",
                       {{"law", "<S> ~ N^alpha"},
                        {"window", win},
                        {"exponent_lsq", num(f.alpha)},
                        {"exponent_mle", nullptr},
                        {"ci95", pair(f.alpha_lo, f.alpha_hi)}}},
                      {"chi",
                       {{"law", "<dgamma> ~ N^-chi"},
                        {"window", win},
                        {"exponent_lsq", num(f.chi)},
                        {"exponent_mle", nullptr},
                        {"ci95", pair(f.chi_lo, f.chi_hi)}}},
                      {"d_f",
                       {{"law", "S_c ~ N^(d_f/2)"},
                        {"window", win},
                        {"exponent_lsq", num(f.d_f)},
                        {"exponent_mle", nullptr},
                        {"ci95", pair(f.d_f_lo, f.d_f_hi)}}},
                      {"tau_pred",
                       {{"law", "tau = 2 - alpha d/d_f"},
                        {"value", num(f.tau_pred)},
                        {"ci95", pair(f.tau_pred_lo, f.tau_pred_hi)}}},
                      {"tau_fit",
                       {{"n", f.tau_fit_n},
                        {"exponent_lsq", num(f.tau_fit_lsq)},
                        {"exponent_mle", num(f.tau_fit_mle)},
                        {"ci95", pair(f.tau_fit_mle_lo, f.tau_fit_mle_hi)}}}});
  }
  out["across"] = across;
  out["notes"] = r.notes;
  return out;
}

void print_summary(const AnalysisResult& r, std::ostream& os) {
  for (const auto& g : r.groups) {
    os << "== " << g.id << "  mu = " << fmt(g.mu, 4) << "  N = " << g.n
       << "  runs = " << g.runs.size()
       << "  events (total/normal/tangential) = " << g.events.at("total") << "/"
       << g.events.at("normal") << "/" << g.events.at("tangential")
       << (g.all_complete ? "" : "  [incomplete runs]") << "\n";
    os << std::left << std::setw(10) << "quantity" << std::setw(24) << "LSQ [95%]" << std::setw(24)
       << "MLE [95% bootstrap]" << std::setw(8) << "KS" << std::setw(20) << "window"
       << "LR vs exp / lognormal\n";
    for (const char* k : {"S", "T", "S_n", "S_t"}) {
      const ExponentFit& f = g.fits.at(k);
      std::string lr = "n/a";
      if (f.mle.tests.size() == 2)
        lr = f.mle.tests[0].favoured + " / " + f.mle.tests[1].favoured;
      os << std::setw(10) << k << std::setw(24)
         << fmt_ci(f.lsq.tau, f.lsq.ci_lo, f.lsq.ci_hi, f.lsq.ok) << std::setw(24)
         << fmt_ci(f.mle.tau, f.mle.ci_lo, f.mle.ci_hi, f.mle.ok) << std::setw(8)
         << (f.mle.ok ? fmt(f.mle.ks, 2) : "n/a") << std::setw(20)
         << bracket(f.window.lo, f.window.hi) << lr << "\n";
    }
    const SpectrumFit& s = g.spectrum_fit;
    os << std::setw(10) << "spectrum" << std::setw(24)
       << (g.has_spectrum ? fmt_ci(s.beta, s.ci_lo, s.ci_hi, s.ok) : "n/a") << std::setw(24) << "-"
       << std::setw(8) << "-" << std::setw(20)
       << bracket(r.options.spectrum.lo, r.options.spectrum.hi)
       << "corner omega_c = " << (g.has_spectrum && s.corner_ok ? fmt(s.corner) : "n/a") << "\n";
    const Window w = r.options.scaling;
    const std::string ws = bracket(w.lo, w.hi);
    os << std::setw(10) << "T_vs_S" << std::setw(24)
       << fmt_ci(g.t_fit.exponent, g.t_fit.ci_lo, g.t_fit.ci_hi, g.t_fit.ok) << std::setw(24) << "-"
       << std::setw(8) << "-" << std::setw(20) << ws << "\n";
    os << std::setw(10) << "M_vs_S" << std::setw(24)
       << fmt_ci(g.m_fit.exponent, g.m_fit.ci_lo, g.m_fit.ci_hi, g.m_fit.ok) << std::setw(24) << "-"
       << std::setw(8) << "-" << std::setw(20) << ws << "\n";
    os << "  means: ";
    for (const char* k : {"S", "S_n", "S_t", "dgamma", "dgamma_n", "dgamma_t", "T", "M", "S_c"})
      os << "<" << k << ">=" << fmt(g.means.at(k).mean) << " ";
    os << "\n";
    if (g.fluct.present)
      os << "  fluctuations: corr(u,u_n) = " << fmt(g.fluct.corr_u_un)
         << "  corr(u,u_t) = " << fmt(g.fluct.corr_u_ut)
         << "  corr(u_n,u_t) = " << fmt(g.fluct.corr_un_ut)
         << "  <sigma_t>/<sigma_n> = " << fmt(g.fluct.ratio_t_n) << "\n";
    else
      os << "  fluctuations: n/a\n";
    if (!g.steady.empty()) {
      os << "  steady state (block averages):";
      for (const auto& [k, b] : g.steady)
        os << " " << k << " = " << fmt(b.mean) << " +- " << fmt(b.se);
      os << "\n";
    }
    for (const auto& n : g.notes)
      os << "  note: " << n << "\n";
  }
  for (const auto& f : r.fss) {
    os << "== finite-size scaling, mu = " << fmt(f.mu, 4) << ", N = " << fmt(f.n.front(), 6) << ".."
       << fmt(f.n.back(), 6) << " (" << f.n.size() << " sizes)\n";
    os << "  alpha = " << fmt_ci(f.alpha, f.alpha_lo, f.alpha_hi, f.s_fit.ok)
       << "   chi = " << fmt_ci(f.chi, f.chi_lo, f.chi_hi, f.dg_fit.ok)
       << "   d_f = " << fmt_ci(f.d_f, f.d_f_lo, f.d_f_hi, f.sc_fit.ok) << "\n";
    os << "  tau = 2 - alpha d/d_f = " << fmt_ci(f.tau_pred, f.tau_pred_lo, f.tau_pred_hi, f.ok)
       << "   fitted tau (N = " << f.tau_fit_n << "): LSQ " << fmt(f.tau_fit_lsq) << ", MLE "
       << fmt_ci(f.tau_fit_mle, f.tau_fit_mle_lo, f.tau_fit_mle_hi, std::isfinite(f.tau_fit_mle))
       << "\n";
  }
  for (const auto& n : r.notes)
    os << "note: " << n << "\n";
}

} // namespace av::analysis
