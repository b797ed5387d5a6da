#pragma once
/// \file result_fields.hpp
/// The fields of the analysis results, declared once: each result struct's describe() names
/// every field it writes, with its unit where it has one, and hands the value to a visitor. The
/// outputs are visitors: STATS.h5 and the JSON summary (analysis/stats_output.cpp), the Python
/// dicts of `avalanche.analyze` (python/bind_results.cpp), and the path list the tests walk. So
/// a statistic has one name in every output (docs/ANALYSIS.md, "Result fields").
///
/// A visitor V provides
///   value(name, x)            x: double (non-finite: JSON null), std::int64_t, bool,
///                             std::string, Pair, std::vector<std::string>
///   array(name, vector, unit, Bulk)   vector of double or std::int64_t
///   object(name, body, unit = "")     a nested object: body(V&) declares its fields
///   optional(name, present, body)     an object that may be absent (JSON null)
///   list(name, count, name_of, body)  objects in order: body(V&, i); name_of(i) names the
///                                     i-th where the output needs names (HDF5 groups)
/// Scalars are HDF5 attributes, arrays HDF5 datasets (with `units`), objects HDF5 groups.
/// Each describe() names every member of its struct: the static_asserts count the members
/// (aggregate_fields), so a member added to a result cannot be left out of the outputs.
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "analysis/analyze.hpp"
#include "engine/aggregate_fields.hpp"

namespace av::analysis::fields {

/// A 2-vector (a window, an interval); `null` when it does not exist (a fit that failed): JSON
/// null, NaN in STATS.h5.
struct Pair {
  double lo = 0, hi = 0;
  bool null = false;
};
inline Pair pair(double lo, double hi) {
  return {lo, hi, false};
}
inline Pair pair_if(bool ok, double lo, double hi) {
  return {lo, hi, !ok};
}
/// `v` where `ok`, else NaN (JSON null).
inline double value_if(bool ok, double v) {
  return ok ? v : std::numeric_limits<double>::quiet_NaN();
}

/// Whether an array is bulk data (scatter points, series windows, raw spectra, snapshots):
/// STATS.h5 and Python hold it, the JSON summary leaves it out (up to 50000 scatter events, a
/// snapshot's every disk: megabytes of text per group).
enum class Bulk : bool { no = false, yes = true };

/// Units of S, S_n, S_t (size) and of M (rate) in a group's size unit.
struct Units {
  std::string size, rate;
  explicit Units(const std::string& unit) : size(size_units(unit)), rate(rate_units(unit)) {}
  /// Of a PDF's abscissa or a mean by its name: sizes, the rate M, else a strain (1).
  std::string of(const std::string& name) const {
    if (name.starts_with("S"))
      return size;
    return name == "M" ? rate : "1";
  }
};

static_assert(aggregate_fields<LogPdf>() == 5, "LogPdf changed: update its describe()");
template <class V> void describe(V& v, const LogPdf& p, const std::string& unit) {
  v.array("edges", p.edges, unit, Bulk::no);
  v.array("centers", p.centers, unit, Bulk::no);
  v.array("density", p.density, "1/(" + unit + ")", Bulk::no);
  v.array("counts", p.counts, "1", Bulk::no);
  v.value("total", static_cast<std::int64_t>(p.total));
}

static_assert(aggregate_fields<VuongTest>() == 6, "VuongTest changed: update its describe()");
/// One likelihood-ratio test (its `alternative` names the object).
template <class V> void describe(V& v, const VuongTest& t) {
  v.value("R", t.log_ratio);
  v.value("z", t.z);
  v.value("p", t.p_value);
  v.value("favoured", t.favoured);
  v.array("params", t.alt_params, "1", Bulk::no); // exponential {lambda}, lognormal {mu, sigma}
}

static_assert(aggregate_fields<ExponentFit>() == 5 && aggregate_fields<LsqExponent>() == 6 &&
                  aggregate_fields<MleExponent>() == 12,
              "ExponentFit changed: update its describe()");
/// A PDF's exponent, least squares and maximum likelihood. `ci95` is the MLE interval where
/// the MLE exists, else the least-squares one.
template <class V> void describe(V& v, const ExponentFit& f) {
  const LsqExponent& l = f.lsq;
  const MleExponent& m = f.mle;
  v.value("law", f.law);
  v.value("window", pair(f.window.lo, f.window.hi));
  v.value("samples", static_cast<std::int64_t>(f.samples));
  v.value("lsq_ok", l.ok);
  v.value("exponent_lsq", value_if(l.ok, l.tau));
  v.value("ci95_lsq", pair_if(l.ok, l.ci_lo, l.ci_hi));
  v.value("se_lsq", value_if(l.ok, l.se));
  v.value("lsq_bins", static_cast<std::int64_t>(l.bins));
  v.value("mle_ok", m.ok);
  v.value("exponent_mle", value_if(m.ok, m.tau));
  v.value("ci95_mle", pair_if(m.ok, m.ci_lo, m.ci_hi));
  v.value("ci95", m.ok ? pair(m.ci_lo, m.ci_hi) : pair_if(l.ok, l.ci_lo, l.ci_hi));
  v.value("ks", value_if(m.ok, m.ks));
  v.value("mle_samples", static_cast<std::int64_t>(m.n));
  v.optional("clauset_xlo", m.scanned, [&](V& c) {
    c.value("x_lo", m.scan_xlo);
    c.value("exponent_mle", m.scan_tau);
    c.value("ks", m.scan_ks);
    c.value("samples", static_cast<std::int64_t>(m.scan_n));
  });
  v.object("likelihood_ratio", [&](V& lr) {
    for (const VuongTest& t : m.tests)
      lr.object(t.alternative, [&](V& w) { describe(w, t); });
  });
}

static_assert(aggregate_fields<PowerFit>() == 8, "PowerFit changed: update its describe()");
/// A binned power law <y>(x) ~ x^exponent (least squares only: exponent_mle is null); where
/// the fit failed, what it would have given is NaN (null).
template <class V> void describe(V& v, const std::string& law, const PowerFit& f, Window w) {
  v.value("law", law);
  v.value("window", pair(w.lo, w.hi));
  v.value("fit_ok", f.ok);
  v.value("exponent_lsq", value_if(f.ok, f.exponent));
  v.value("exponent_mle", value_if(false, 0));
  v.value("ci95", pair_if(f.ok, f.ci_lo, f.ci_hi));
  v.value("se", value_if(f.ok, f.se));
  v.value("prefactor", value_if(f.ok, f.prefactor));
  v.value("points", static_cast<std::int64_t>(f.points));
  v.value("chi2_reduced", value_if(f.ok, f.chi2_reduced));
}

static_assert(aggregate_fields<BinnedAverage>() == 5, "BinnedAverage changed: update describe()");
template <class V>
void describe(V& v, const BinnedAverage& b, const std::string& xunit, const std::string& yunit) {
  v.array("edges", b.edges, xunit, Bulk::no);
  v.array("centers", b.centers, xunit, Bulk::no);
  v.array("mean", b.mean_y, yunit, Bulk::no);
  v.array("se", b.se_y, yunit, Bulk::no);
  v.array("count", b.count, "1", Bulk::no);
}

static_assert(aggregate_fields<SpectrumFit>() == 9, "SpectrumFit changed: update its describe()");
/// F(omega) ~ omega^-beta (exponent_lsq is beta) and the corner frequency; null without a
/// spectrum.
template <class V> void describe_spectrum_fit(V& v, const GroupStats& g, Window w) {
  const SpectrumFit& s = g.spectrum_fit;
  const bool ok = g.has_spectrum && s.ok, corner = g.has_spectrum && s.corner_ok;
  v.value("law", std::string("F(omega) ~ omega^-beta"));
  v.value("window", pair(w.lo, w.hi));
  v.value("fit_ok", ok);
  v.value("exponent_lsq", value_if(ok, s.beta));
  v.value("exponent_mle", value_if(false, 0));
  v.value("ci95", pair_if(ok, s.ci_lo, s.ci_hi));
  v.value("se", value_if(ok, s.se));
  v.value("points", static_cast<std::int64_t>(s.points));
  v.value("corner_ok", corner);
  v.value("corner_frequency", value_if(corner, s.corner)); // 1/t0
  v.value("plateau", value_if(corner, s.plateau));         // (m/t0^3)^2 t0^2
  v.value("segments", g.segments);
}

static_assert(aggregate_fields<MeanSe>() == 3 && aggregate_fields<BlockMean>() == 3,
              "MeanSe or BlockMean changed: update their describe()");
template <class V> void describe(V& v, const MeanSe& m) {
  v.value("mean", m.mean);
  v.value("se", m.se);
  v.value("count", static_cast<std::int64_t>(m.n));
}

template <class V> void describe(V& v, const BlockMean& b) {
  v.value("mean", b.mean);
  v.value("se", b.se);
  v.value("blocks", static_cast<std::int64_t>(b.blocks));
}

/// One object per key of `values`, each with the unit `unit_of(key)` (HDF5 `units`).
template <class V, class Map, class UnitOf>
void describe_keyed(V& v, const Map& values, UnitOf&& unit_of) {
  for (const auto& [k, x] : values)
    v.object(
        k, [&](V& w) { describe(w, x); }, unit_of(k));
}

static_assert(aggregate_fields<Fluctuations>() == 16, "Fluctuations changed: update describe()");
/// Stress fluctuations u = (sigma - <sigma>)/sd(sigma), stresses in m/t0^2 (`present` says
/// whether the object is there).
template <class V> void describe(V& v, const Fluctuations& f) {
  v.value("mean_sigma", f.mean_sigma);
  v.value("mean_sigma_n", f.mean_sigma_n);
  v.value("mean_sigma_t", f.mean_sigma_t);
  v.value("sd_sigma", f.sd_sigma);
  v.value("sd_sigma_n", f.sd_sigma_n);
  v.value("sd_sigma_t", f.sd_sigma_t);
  v.value("corr_u_un", f.corr_u_un);
  v.value("corr_u_ut", f.corr_u_ut);
  v.value("corr_un_ut", f.corr_un_ut);
  v.value("ratio_sigma_t_sigma_n", f.ratio_t_n);
  v.value("samples", static_cast<std::int64_t>(f.samples));
  v.array("strain", f.strain, "1", Bulk::yes); // the window of figure 1
  v.array("u", f.u, "1", Bulk::yes);
  v.array("u_n", f.u_n, "1", Bulk::yes);
  v.array("u_t", f.u_t, "1", Bulk::yes);
}

static_assert(aggregate_fields<Snapshot>() == 18, "Snapshot changed: update its describe()");
template <class V> void describe(V& v, const Snapshot& s) {
  v.value("strain", s.strain);
  v.value("step", s.step);
  v.value("time", s.time);             // t0
  v.value("box_length", s.box_length); // d0
  v.value("box_offset", s.box_offset); // d0
  v.value("has_contacts", s.has_contacts);
  v.array("x", s.x, "d0", Bulk::yes);
  v.array("y", s.y, "d0", Bulk::yes);
  v.array("vx", s.vx, "d0/t0", Bulk::yes);
  v.array("vy", s.vy, "d0/t0", Bulk::yes);
  v.array("omega", s.omega, "1/t0", Bulk::yes);
  v.array("radius", s.radius, "d0", Bulk::yes);
  v.array("species", s.species, "1", Bulk::yes);
  if (s.has_contacts) {
    v.array("contact_i", s.ci, "1", Bulk::yes);
    v.array("contact_j", s.cj, "1", Bulk::yes);
    v.array("contact_fn", s.fn, "m d0/t0^2", Bulk::yes);
    v.array("contact_ft", s.ft, "m d0/t0^2", Bulk::yes);
    v.array("contact_sliding", s.sliding, "1", Bulk::yes);
  }
}

static_assert(aggregate_fields<GroupStats>() == 37 && aggregate_fields<BinnedSpectrum>() == 2,
              "GroupStats changed: update its describe()");
template <class V> void describe(V& v, const GroupStats& g, const AnalyzeOptions& opt) {
  const Units u(g.size_unit);
  v.value("id", g.id);
  v.value("mu", g.mu);
  v.value("n", g.n);
  v.value("box_length", g.box_length); // d0
  v.value("dt", g.dt);                 // t0
  v.value("strain_step", g.strain_step);
  v.value("steady_strain", g.steady_strain);
  v.value("complete", g.all_complete);
  v.value("scene_key", g.key);
  v.value("runs", g.runs);
  v.value("notes", g.notes);
  v.value("size_unit", g.size_unit);
  v.value("size_scale", g.size_scale);
  v.object("events", [&](V& e) {
    for (const auto& [k, n] : g.events)
      e.value(k, static_cast<std::int64_t>(n));
  });
  v.object("scale_checks", [&](V& c) {
    for (const auto& [k, x] : g.scale)
      c.value(k, x);
  });
  v.object("pdfs", [&](V& p) {
    for (const auto& [name, pdf] : g.pdfs)
      p.object(name, [&](V& w) { describe(w, pdf, u.of(name)); });
  });
  v.object("binned", [&](V& b) {
    b.object("T_vs_S", [&](V& w) { describe(w, g.t_vs_s, u.size, "1"); });
    b.object("M_vs_S", [&](V& w) { describe(w, g.m_vs_s, u.size, u.rate); });
    b.object("T_shape", [&](V& w) { describe(w, g.t_shape, u.size, "(" + u.size + ")^-1/2"); });
    b.object("M_shape",
             [&](V& w) { describe(w, g.m_shape, u.size, u.rate + " (" + u.size + ")^-1/2"); });
  });
  v.object("fits", [&](V& f) {
    for (const auto& [name, fit] : g.fits)
      f.object(name, [&](V& w) { describe(w, fit); });
    f.object("spectrum", [&](V& w) { describe_spectrum_fit(w, g, opt.spectrum); });
    f.object("T_vs_S", [&](V& w) { describe(w, "<T>(S) ~ S^x", g.t_fit, opt.scaling); });
    f.object("M_vs_S", [&](V& w) { describe(w, "<M>(S) ~ S^x", g.m_fit, opt.scaling); });
  });
  v.object("scatter", [&](V& s) { // every k-th event, at most AnalyzeOptions::max_scatter_points
    s.array("S", g.scatter_s, u.size, Bulk::yes);
    s.array("T", g.scatter_t, "1", Bulk::yes);
    s.array("M", g.scatter_m, u.rate, Bulk::yes);
  });
  v.object("means", [&](V& w) { describe_keyed(w, g.means, [&](auto& k) { return u.of(k); }); });
  v.object("steady_state", [&](V& w) {
    describe_keyed(w, g.steady, [](const std::string& k) {
      return k.starts_with("sigma") || k == "pressure" ? "m/t0^2" : "1";
    });
  });
  v.optional("fluctuations", g.fluct.present, [&](V& w) { describe(w, g.fluct); });
  v.optional("spectrum", g.has_spectrum, [&](V& w) {
    w.array("omega", g.omega, "1/t0", Bulk::yes);
    w.array("power", g.power, "(m/t0^3)^2 t0^2", Bulk::yes);
    w.array("omega_binned", g.spectrum_binned.omega, "1/t0", Bulk::no);
    w.array("power_binned", g.spectrum_binned.power, "(m/t0^3)^2 t0^2", Bulk::no);
  });
  v.optional("snapshot", g.has_snapshot, [&](V& w) { describe(w, g.snapshot); });
}

/// One exponent of the finite-size scaling (alpha, chi or d_f, from the log-log slope of
/// `fit` over the N range as its law says), the slope's fit beside it.
template <class V>
void describe_fss_exponent(V& v, const char* law, const FssResult& f, const PowerFit& fit, double x,
                           double lo, double hi) {
  v.value("law", std::string(law));
  v.value("window", pair(f.n.front(), f.n.back()));
  v.value("fit_ok", fit.ok);
  v.value("exponent_lsq", x);
  v.value("exponent_mle", value_if(false, 0));
  v.value("ci95", pair(lo, hi));
  v.value("slope", fit.exponent);
  v.value("slope_ci95", pair(fit.ci_lo, fit.ci_hi));
  v.value("slope_se", fit.se);
  v.value("prefactor", fit.prefactor);
  v.value("points", static_cast<std::int64_t>(fit.points));
  v.value("chi2_reduced", fit.chi2_reduced);
}

static_assert(aggregate_fields<FssResult>() == 30, "FssResult changed: update its describe()");
template <class V> void describe(V& v, const FssResult& f) {
  const std::string su = size_units(f.size_unit);
  v.value("mu", f.mu);
  v.value("size_unit", f.size_unit);
  v.array("n", f.n, "1", Bulk::no);
  v.array("mean_S", f.mean_s, su, Bulk::no);
  v.array("se_S", f.se_s, su, Bulk::no);
  v.array("S_c", f.s_c, su, Bulk::no);
  v.array("se_S_c", f.se_s_c, su, Bulk::no);
  v.array("mean_dgamma", f.mean_dg, "1", Bulk::no);
  v.array("se_dgamma", f.se_dg, "1", Bulk::no);
  v.object("alpha", [&](V& w) {
    describe_fss_exponent(w, "<S> ~ N^alpha", f, f.s_fit, f.alpha, f.alpha_lo, f.alpha_hi);
  });
  v.object("chi", [&](V& w) {
    describe_fss_exponent(w, "<dgamma> ~ N^-chi", f, f.dg_fit, f.chi, f.chi_lo, f.chi_hi);
  });
  v.object("d_f", [&](V& w) {
    describe_fss_exponent(w, "S_c ~ N^(d_f/2)", f, f.sc_fit, f.d_f, f.d_f_lo, f.d_f_hi);
  });
  v.object("tau_pred", [&](V& w) {
    w.value("law", std::string("tau = 2 - alpha d/d_f"));
    w.value("ok", f.ok);
    w.value("value", f.tau_pred);
    w.value("ci95", pair(f.tau_pred_lo, f.tau_pred_hi));
  });
  v.object("tau_fit", [&](V& w) { // the fitted tau of P(S) at the largest N
    w.value("n", f.tau_fit_n);
    w.value("exponent_lsq", f.tau_fit_lsq);
    w.value("exponent_mle", f.tau_fit_mle);
    w.value("ci95", pair(f.tau_fit_mle_lo, f.tau_fit_mle_hi));
  });
}

/// The HDF5 group name of the i-th entry of a list ("f000").
inline std::string list_name(char prefix, std::size_t i) {
  char name[32];
  std::snprintf(name, sizeof name, "%c%03zu", prefix, i);
  return name;
}

static_assert(aggregate_fields<AnalyzeOptions>() == 15 && aggregate_fields<MleOptions>() == 5,
              "AnalyzeOptions changed: update describe(AnalysisResult)");
/// The options that shaped the results (`avalanche analyze`'s flags), at the root.
template <class V> void describe(V& v, const AnalyzeOptions& o) {
  v.value("window_S", pair(o.s.lo, o.s.hi));
  v.value("window_T", pair(o.t.lo, o.t.hi));
  v.value("window_scaling", pair(o.scaling.lo, o.scaling.hi));
  v.value("window_spectrum", pair(o.spectrum.lo, o.spectrum.hi));
  v.value("pdf_bins_per_decade", std::int64_t{o.pdf_bins_per_decade});
  v.value("avg_bins_per_decade", std::int64_t{o.avg_bins_per_decade});
  v.value("spectrum_bins_per_decade", std::int64_t{o.spectrum_bins_per_decade});
  v.value("bootstrap", static_cast<std::int64_t>(o.mle.bootstrap));
  v.value("bootstrap_seed", static_cast<std::int64_t>(o.mle.seed));
  v.value("xlo_scan", o.mle.scan_xlo);
  v.value("xlo_scan_min_tail", static_cast<std::int64_t>(o.mle.min_tail));
  v.value("xlo_scan_candidates", static_cast<std::int64_t>(o.mle.max_candidates));
  v.value("ignore_keys", o.ignore_keys);
  v.value("steady_from", o.steady_from.value_or(std::numeric_limits<double>::quiet_NaN()));
  v.value("size_unit", o.size_unit.value_or("")); // "": each run's own
  v.value("max_series_points", static_cast<std::int64_t>(o.max_series_points));
  v.value("max_scatter_points", static_cast<std::int64_t>(o.max_scatter_points));
  v.value("series_window",
          pair(o.series_window_start, o.series_window_start + o.series_window_span));
}

static_assert(aggregate_fields<AnalysisResult>() == 4, "AnalysisResult changed: update describe()");
/// The whole result: the options that shape it, one entry per group, one per FSS mu.
template <class V> void describe(V& v, const AnalysisResult& r) {
  describe(v, r.options);
  v.value("notes", r.notes);
  v.list(
      "groups", r.groups.size(), [&](std::size_t i) { return r.groups[i].id; },
      [&](V& w, std::size_t i) { describe(w, r.groups[i], r.options); });
  v.list(
      "across", r.fss.size(), [](std::size_t i) { return list_name('f', i); },
      [&](V& w, std::size_t i) { describe(w, r.fss[i]); });
}

} // namespace av::analysis::fields
