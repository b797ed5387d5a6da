#include "analysis/analyze.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

namespace av::analysis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool ignored(const std::string& key, const std::vector<std::string>& ignore) {
  for (const auto& k : ignore) {
    if (!k.empty() && k.back() == '.' ? key.starts_with(k) : key == k)
      return true;
  }
  return false;
}

std::string value_string(const AttrValue& v) {
  std::ostringstream os;
  os.precision(17);
  std::visit([&](const auto& x) { os << x; }, v);
  return os.str();
}

/// The scene identity of a run: every root attribute that is not ignored.
std::string scene_key(const Run& r, const AnalyzeOptions& opt) {
  std::string key;
  for (const auto& [k, v] : r.attrs)
    if (!ignored(k, opt.ignore_keys))
      key += k + "=" + value_string(v) + ";";
  return key;
}

/// Pooled catalogue of one observable over the runs of a group.
struct Pooled {
  std::vector<double> size, duration, max_drop_rate, interval;
  std::size_t events = 0;
};

void append(Pooled& p, const Catalog& c, std::optional<double> steady_from) {
  for (std::size_t i = 0; i < c.size.size(); ++i) {
    if (steady_from && !c.start_strain.empty() && !(c.start_strain[i] > *steady_from))
      continue;
    p.size.push_back(c.size[i]);
    p.duration.push_back(i < c.duration.size() ? c.duration[i] : kNaN);
    p.max_drop_rate.push_back(i < c.max_drop_rate.size() ? c.max_drop_rate[i] : kNaN);
    p.interval.push_back(i < c.interval.size() ? c.interval[i] : kNaN);
    ++p.events;
  }
}

ExponentFit fit_pdf(const std::string& law, const LogPdf& pdf, const std::vector<double>& x,
                    Window w, const MleOptions& mle) {
  ExponentFit f;
  f.law = law;
  f.window = w;
  f.samples = pdf.total;
  f.lsq = fit_pdf_lsq(pdf, w.lo, w.hi);
  f.mle = fit_power_law_mle(x, w.lo, w.hi, mle);
  return f;
}

double correlation(double sxy, double sxx, double syy) {
  return (sxx > 0 && syy > 0) ? sxy / std::sqrt(sxx * syy) : kNaN;
}

// Block averages over the steady state of each run, pooled over the runs of a group.
std::map<std::string, BlockMean> steady_means(const std::vector<const Run*>& runs,
                                              const AnalyzeOptions& opt) {
  std::map<std::string, std::vector<double>> blocks;
  for (const Run* r : runs) {
    const Series& s = r->series;
    if (!s.present || s.strain.empty())
      continue;
    const double from = opt.steady_from.value_or(r->total.present ? r->total.steady_from : 1.0);
    const double n = static_cast<double>(r->n);
    std::map<std::string, std::vector<double>> x;
    for (std::size_t i = 0; i < s.strain.size(); ++i) {
      if (!(s.strain[i] > from))
        continue;
      x["sigma"].push_back(s.sigma[i]);
      x["sigma_n"].push_back(s.sigma_n[i]);
      x["sigma_t"].push_back(s.sigma_t[i]);
      if (i < s.pressure.size())
        x["pressure"].push_back(s.pressure[i]);
      if (i < s.contacts.size() && n > 0)
        x["coordination"].push_back(2.0 * s.contacts[i] / n);
      if (i < s.sliding.size() && i < s.contacts.size() && s.contacts[i] > 0)
        x["sliding_fraction"].push_back(s.sliding[i] / s.contacts[i]);
    }
    for (const auto& [k, v] : x) {
      const auto b = block_means(v, default_blocks);
      blocks[k].insert(blocks[k].end(), b.begin(), b.end());
    }
  }
  std::map<std::string, BlockMean> out;
  for (const auto& [k, b] : blocks)
    if (!b.empty())
      out[k] = pool_blocks(b);
  return out;
}

Fluctuations fluctuations(const std::vector<const Run*>& runs, const AnalyzeOptions& opt) {
  Fluctuations fl;
  double sum_s = 0, sum_sn = 0, sum_st = 0;
  double suu = 0, snn = 0, stt = 0, sun = 0, sut = 0, snt = 0;
  double var_s = 0, var_n = 0, var_t = 0;
  bool first = true;
  for (const Run* r : runs) {
    const Series& s = r->series;
    if (!s.present || s.sigma.empty() || s.sigma_n.size() != s.sigma.size() ||
        s.sigma_t.size() != s.sigma.size() || s.strain.size() != s.sigma.size())
      continue;
    const double from = opt.steady_from.value_or(r->total.present ? r->total.steady_from : 1.0);
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < s.strain.size(); ++i)
      if (s.strain[i] > from)
        idx.push_back(i);
    if (idx.size() < 3)
      continue;
    const double n = static_cast<double>(idx.size());
    double m = 0, mn = 0, mt = 0;
    for (auto i : idx) {
      m += s.sigma[i];
      mn += s.sigma_n[i];
      mt += s.sigma_t[i];
    }
    m /= n;
    mn /= n;
    mt /= n;
    double vs = 0, vn = 0, vt = 0;
    for (auto i : idx) {
      vs += (s.sigma[i] - m) * (s.sigma[i] - m);
      vn += (s.sigma_n[i] - mn) * (s.sigma_n[i] - mn);
      vt += (s.sigma_t[i] - mt) * (s.sigma_t[i] - mt);
    }
    // Pooled correlation: cross products of each run's own fluctuations.
    for (auto i : idx) {
      const double a = s.sigma[i] - m, b = s.sigma_n[i] - mn, c = s.sigma_t[i] - mt;
      sun += a * b;
      sut += a * c;
      snt += b * c;
    }
    suu += vs;
    snn += vn;
    stt += vt;
    var_s += vs;
    var_n += vn;
    var_t += vt;
    sum_s += m * n;
    sum_sn += mn * n;
    sum_st += mt * n;
    fl.samples += idx.size();
    if (first) {
      first = false;
      const double sds = std::sqrt(vs / n), sdn = std::sqrt(vn / n), sdt = std::sqrt(vt / n);
      // The paper's window 1.4 <= gamma <= 1.5 if the run has it, else the start of steady state.
      double start = opt.series_window_start;
      if (s.strain[idx.back()] < start + opt.series_window_span || s.strain[idx.front()] > start)
        start = s.strain[idx.front()];
      std::vector<std::size_t> win;
      for (auto i : idx)
        if (s.strain[i] >= start && s.strain[i] <= start + opt.series_window_span)
          win.push_back(i);
      const std::size_t stride = std::max<std::size_t>(1, win.size() / opt.max_series_points + 1);
      for (std::size_t k = 0; k < win.size(); k += stride) {
        const auto i = win[k];
        fl.strain.push_back(s.strain[i]);
        fl.u.push_back(sds > 0 ? (s.sigma[i] - m) / sds : kNaN);
        fl.u_n.push_back(sdn > 0 ? (s.sigma_n[i] - mn) / sdn : kNaN);
        fl.u_t.push_back(sdt > 0 ? (s.sigma_t[i] - mt) / sdt : kNaN);
      }
    }
  }
  if (fl.samples == 0)
    return fl;
  fl.present = true;
  const double n = static_cast<double>(fl.samples);
  fl.mean_sigma = sum_s / n;
  fl.mean_sigma_n = sum_sn / n;
  fl.mean_sigma_t = sum_st / n;
  fl.sd_sigma = std::sqrt(var_s / n);
  fl.sd_sigma_n = std::sqrt(var_n / n);
  fl.sd_sigma_t = std::sqrt(var_t / n);
  // A part that is constant to rounding (sigma_t at mu = 0) has no defined correlation.
  const double tiny = 1e-24 * std::max(1.0, suu);
  fl.corr_u_un = correlation(sun, suu, snn > tiny ? snn : 0.0);
  fl.corr_u_ut = correlation(sut, suu, stt > tiny ? stt : 0.0);
  fl.corr_un_ut = correlation(snt, snn, stt > tiny ? stt : 0.0);
  fl.ratio_t_n = fl.mean_sigma_n != 0 ? fl.mean_sigma_t / fl.mean_sigma_n : kNaN;
  return fl;
}

/// Deterministic subsample of event indices (every k-th) for the scatter plots.
std::vector<std::size_t> subsample(std::size_t n, std::size_t max) {
  std::vector<std::size_t> idx;
  const std::size_t stride =
      std::max<std::size_t>(1, (n + max - 1) / std::max<std::size_t>(1, max));
  for (std::size_t i = 0; i < n; i += stride)
    idx.push_back(i);
  return idx;
}

/// A string root attribute of a run, or `fallback` (old files lack analysis.size_unit).
std::string run_string(const Run& r, const std::string& key, const std::string& fallback) {
  const auto it = r.attrs.find(key);
  if (it == r.attrs.end())
    return fallback;
  const auto* v = std::get_if<std::string>(&it->second);
  return v ? *v : fallback;
}

/// Median of the durations of the events whose size lies in [lo, hi), NaN if none.
double median_duration(const Pooled& p, double lo, double hi) {
  std::vector<double> t;
  for (std::size_t i = 0; i < p.events; ++i)
    if (p.size[i] >= lo && p.size[i] < hi && std::isfinite(p.duration[i]))
      t.push_back(p.duration[i]);
  if (t.empty())
    return kNaN;
  std::nth_element(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(t.size() / 2), t.end());
  return t[t.size() / 2];
}

/// The smallest size (bin centre, 5 bins a decade) from which the median duration of the
/// events reaches `t`: where the paper's duration scale `t` sits on its size axis.
double size_at_duration(const Pooled& p, double t) {
  for (int k = -60; k < 40; ++k) {
    const double lo = std::pow(10.0, k / 5.0), hi = std::pow(10.0, (k + 1) / 5.0);
    const double m = median_duration(p, lo, hi);
    if (std::isfinite(m) && m >= t)
      return std::sqrt(lo * hi);
  }
  return kNaN;
}

std::size_t count_in(const std::vector<double>& x, double lo, double hi) {
  return static_cast<std::size_t>(
      std::count_if(x.begin(), x.end(), [&](double v) { return v >= lo && v <= hi; }));
}

/// Events against the paper's statements of scale (SPEC "Numbers"; the paper's Secs. III B-C):
/// P(S) power law in [1e-4, 1] and a bump above 1, T ~ S^1/2 in [1e-2, 1e2], P(T) power law in
/// [1e-6, 1e-4] strain with T >= strain step, and M = S / (L^2 dt) for one-step events.
std::map<std::string, double> scale_checks(const Pooled& tot, const GroupStats& g,
                                           const AnalyzeOptions& opt) {
  std::map<std::string, double> c;
  const auto n = static_cast<double>(tot.events);
  c["events"] = n;
  c["s_max"] = tot.size.empty() ? kNaN : *std::max_element(tot.size.begin(), tot.size.end());
  c["frac_s_in_window"] = n > 0 ? count_in(tot.size, opt.s.lo, opt.s.hi) / n : kNaN;
  c["frac_s_above_window"] = n > 0 ? count_in(tot.size, opt.s.hi, HUGE_VAL) / n : kNaN;
  c["frac_s_below_window"] = n > 0 ? count_in(tot.size, 0.0, opt.s.lo) / n : kNaN;
  c["events_in_scaling_window"] =
      static_cast<double>(count_in(tot.size, opt.scaling.lo, opt.scaling.hi));
  c["frac_t_in_window"] = n > 0 ? count_in(tot.duration, opt.t.lo, opt.t.hi) / n : kNaN;
  c["frac_t_above_window"] = n > 0 ? count_in(tot.duration, opt.t.hi, HUGE_VAL) / n : kNaN;
  c["t_min"] =
      tot.duration.empty() ? kNaN : *std::min_element(tot.duration.begin(), tot.duration.end());
  c["s_at_t_window_lo"] = size_at_duration(tot, opt.t.lo);
  c["s_at_t_window_hi"] = size_at_duration(tot, opt.t.hi);
  // One-step events: M = Delta sigma / dt, so M L^2 dt / S = 1 if S and M share their unit.
  double ratio = 0;
  std::size_t one = 0;
  for (std::size_t i = 0; i < tot.events; ++i)
    if (tot.duration[i] <= 1.5 * g.strain_step && tot.size[i] > 0) {
      ratio += tot.max_drop_rate[i] * g.box_length * g.box_length * g.dt / tot.size[i];
      ++one;
    }
  c["one_step_events"] = static_cast<double>(one);
  c["one_step_m_ratio"] = one ? ratio / static_cast<double>(one) : kNaN;
  return c;
}

void rescale(Pooled& p, double f) {
  for (double& s : p.size)
    s *= f;
  for (double& m : p.max_drop_rate)
    m *= f;
}

GroupStats analyze_group(const std::vector<const Run*>& runs, const AnalyzeOptions& opt) {
  GroupStats g;
  const Run& r0 = *runs.front();
  g.mu = r0.mu;
  g.n = r0.n;
  g.box_length = r0.box_length;
  g.dt = r0.total.dt;
  g.strain_step = r0.total.strain_step;
  Pooled tot, nor, tan;
  for (const Run* r : runs) {
    g.runs.push_back(r->path);
    g.all_complete = g.all_complete && r->complete;
    append(tot, r->total, opt.steady_from);
    append(nor, r->normal, opt.steady_from);
    append(tan, r->tangential, opt.steady_from);
    g.steady_strain += r->total.steady_strain;
    if (!r->total.present)
      g.notes.push_back(r->path + ": no /avalanches/total");
  }
  g.events = {{"total", tot.events}, {"normal", nor.events}, {"tangential", tan.events}};

  // Sizes and drop rates in the unit asked for (the catalogues hold SPEC units).
  g.steady = steady_means(runs, opt);
  g.size_unit = opt.size_unit.value_or(run_string(r0, "analysis.size_unit", "stress"));
  const auto p = g.steady.find("pressure");
  // Under the Hertz law k_n is a force per area (engine/contact_model.cpp): no strain unit.
  if (g.size_unit == "k_n" && run_string(r0, "contact.normal_law", "linear") != "linear")
    throw std::runtime_error("size unit k_n: " + r0.path + " uses contact.normal_law = \"" +
                             run_string(r0, "contact.normal_law", "linear") +
                             "\", whose k_n is not a stress (use stress or pressure)");
  g.size_scale = size_scale(g.size_unit, attr_number(r0, "derived.k_n", kNaN),
                            p != g.steady.end() ? p->second.mean : kNaN);
  if (g.size_scale != 1.0) {
    rescale(tot, g.size_scale);
    rescale(nor, g.size_scale);
    rescale(tan, g.size_scale);
  }
  const int b = opt.pdf_bins_per_decade;
  g.pdfs["S"] = log_pdf(tot.size, b);
  g.pdfs["T"] = log_pdf(tot.duration, b);
  g.pdfs["M"] = log_pdf(tot.max_drop_rate, b);
  g.pdfs["dgamma"] = log_pdf(tot.interval, b);
  g.pdfs["S_n"] = log_pdf(nor.size, b);
  g.pdfs["S_t"] = log_pdf(tan.size, b);
  g.fits["S"] = fit_pdf("P(S) ~ S^-tau", g.pdfs["S"], tot.size, opt.s, opt.mle);
  g.fits["T"] = fit_pdf("P(T) ~ T^-kappa", g.pdfs["T"], tot.duration, opt.t, opt.mle);
  g.fits["S_n"] = fit_pdf("P(S_n) ~ S_n^-tau", g.pdfs["S_n"], nor.size, opt.s, opt.mle);
  g.fits["S_t"] = fit_pdf("P(S_t) ~ S_t^-tau", g.pdfs["S_t"], tan.size, opt.s, opt.mle);

  // Scaling laws T ~ S^1/2, M ~ S^1/2 and the shape indexes.
  const int ab = opt.avg_bins_per_decade;
  g.t_vs_s = binned_average(tot.size, tot.duration, ab);
  g.m_vs_s = binned_average(tot.size, tot.max_drop_rate, ab);
  std::vector<double> ts(tot.events), ms(tot.events);
  for (std::size_t i = 0; i < tot.events; ++i) {
    const double r = tot.size[i] > 0 ? std::sqrt(tot.size[i]) : kNaN;
    ts[i] = tot.duration[i] / r;
    ms[i] = tot.max_drop_rate[i] / r;
  }
  g.t_shape = binned_average(tot.size, ts, ab);
  g.m_shape = binned_average(tot.size, ms, ab);
  g.t_fit = fit_binned(g.t_vs_s, opt.scaling.lo, opt.scaling.hi);
  g.m_fit = fit_binned(g.m_vs_s, opt.scaling.lo, opt.scaling.hi);
  for (auto i : subsample(tot.events, opt.max_scatter_points)) {
    g.scatter_s.push_back(tot.size[i]);
    g.scatter_t.push_back(tot.duration[i]);
    g.scatter_m.push_back(tot.max_drop_rate[i]);
  }

  g.means["S"] = mean_se(tot.size);
  g.means["S_n"] = mean_se(nor.size);
  g.means["S_t"] = mean_se(tan.size);
  g.means["dgamma"] = mean_se(tot.interval);
  g.means["dgamma_n"] = mean_se(nor.interval);
  g.means["dgamma_t"] = mean_se(tan.interval);
  g.means["T"] = mean_se(tot.duration);
  g.means["M"] = mean_se(tot.max_drop_rate);
  g.means["S_c"] = cutoff_size(tot.size);

  g.scale = scale_checks(tot, g, opt);

  g.fluct = fluctuations(runs, opt);
  if (!g.fluct.present)
    g.notes.push_back("no usable /series: stress fluctuations n/a");

  // Spectrum: segment-weighted mean over runs with the same segmentation.
  for (const Run* r : runs) {
    const RunSpectrum& s = r->spectrum;
    if (!s.present)
      continue;
    if (!g.has_spectrum) {
      g.has_spectrum = true;
      g.omega = s.omega;
      g.power.assign(s.power.size(), 0.0);
    } else if (s.omega != g.omega) {
      g.notes.push_back(r->path + ": spectrum on other frequencies, not pooled");
      continue;
    }
    for (std::size_t k = 0; k < s.power.size(); ++k)
      g.power[k] += s.power[k] * s.segments;
    g.segments += s.segments;
  }
  if (g.has_spectrum) {
    for (double& p : g.power)
      p /= g.segments;
    g.spectrum_binned = bin_spectrum(g.omega, g.power, opt.spectrum_bins_per_decade);
    g.spectrum_fit = fit_spectrum(g.spectrum_binned, opt.spectrum.lo, opt.spectrum.hi);
  } else {
    const bool asked = attr_number(r0, "analysis.spectrum", 0.0) != 0.0;
    g.notes.push_back(
        asked ? "no /spectrum in these runs although the scene sets analysis.spectrum"
              : "no /spectrum in these runs (the scene does not set analysis.spectrum)");
  }

  // The last snapshot of the first run that has one, for the force-network figure.
  for (const Run* r : runs) {
    if (r->snapshots.empty())
      continue;
    h5::Handle f = h5::open_file(r->path);
    g.snapshot = read_snapshot(f.get(), r->snapshots.back());
    g.has_snapshot = true;
    break;
  }
  if (!g.all_complete)
    g.notes.push_back("some runs are incomplete (complete = 0): statistics cover what was written");
  return g;
}

void interval_from(const PowerFit& f, double scale, double& v, double& lo, double& hi) {
  v = scale * f.exponent;
  lo = std::min(scale * f.ci_lo, scale * f.ci_hi);
  hi = std::max(scale * f.ci_lo, scale * f.ci_hi);
}

} // namespace

double size_scale(const std::string& unit, double k_n, double mean_pressure) {
  if (unit == "stress")
    return 1.0;
  if (unit == "k_n") {
    if (!(k_n > 0))
      throw std::runtime_error("size unit k_n: the run file has no derived.k_n");
    return 1.0 / k_n;
  }
  if (unit == "pressure") {
    if (!(mean_pressure > 0))
      throw std::runtime_error(
          "size unit pressure: no steady-state pressure in /series (set output.series_every)");
    return 1.0 / mean_pressure;
  }
  throw std::runtime_error("unknown size unit \"" + unit + "\" (stress, k_n or pressure)");
}

std::string size_units(const std::string& unit) {
  return unit == "stress" ? "m d0^2/t0^2" : unit == "mixed" ? "mixed" : "d0^2";
}
std::string rate_units(const std::string& unit) {
  return unit == "stress" ? "m/t0^3" : unit == "mixed" ? "mixed" : "1/t0";
}

std::vector<FssResult> finite_size_scaling(const std::vector<GroupStats>& groups) {
  std::vector<FssResult> out;
  std::set<double> mus;
  for (const auto& g : groups)
    mus.insert(g.mu);
  for (double mu : mus) {
    std::vector<const GroupStats*> at;
    std::set<std::int64_t> seen;
    for (const auto& g : groups)
      if (g.mu == mu && seen.insert(g.n).second && std::isfinite(g.means.at("S").mean))
        at.push_back(&g);
    if (at.size() < 2)
      continue;
    std::stable_sort(at.begin(), at.end(),
                     [](const GroupStats* a, const GroupStats* b) { return a->n < b->n; });
    FssResult f;
    f.mu = mu;
    f.size_unit = at.front()->size_unit;
    for (const auto* g : at)
      if (g->size_unit != f.size_unit)
        throw std::runtime_error("finite-size scaling at mu = " + std::to_string(mu) +
                                 ": runs with different analysis.size_unit; set --size-unit");
    for (const auto* g : at) {
      f.n.push_back(static_cast<double>(g->n));
      f.mean_s.push_back(g->means.at("S").mean);
      f.se_s.push_back(g->means.at("S").se);
      f.s_c.push_back(g->means.at("S_c").mean);
      f.se_s_c.push_back(g->means.at("S_c").se);
      f.mean_dg.push_back(g->means.at("dgamma").mean);
      f.se_dg.push_back(g->means.at("dgamma").se);
    }
    f.s_fit = fit_power_means(f.n, f.mean_s, f.se_s);
    f.dg_fit = fit_power_means(f.n, f.mean_dg, f.se_dg);
    f.sc_fit = fit_power_means(f.n, f.s_c, f.se_s_c);
    interval_from(f.s_fit, 1.0, f.alpha, f.alpha_lo, f.alpha_hi);
    interval_from(f.dg_fit, -1.0, f.chi, f.chi_lo, f.chi_hi);
    interval_from(f.sc_fit, 2.0, f.d_f, f.d_f_lo, f.d_f_hi); // S_c ~ N^(d_f/d), d = 2
    f.ok = f.s_fit.ok && f.sc_fit.ok;
    if (f.ok && f.sc_fit.exponent != 0) {
      // tau = 2 - alpha d/d_f = 2 - alpha / b with b the S_c slope; delta method, independent
      // errors (the two slopes come from the same runs, so this is an approximation).
      const double a = f.s_fit.exponent, bb = f.sc_fit.exponent;
      f.tau_pred = 2.0 - a / bb;
      const double sa = (f.s_fit.ci_hi - f.s_fit.ci_lo) / 2,
                   sb = (f.sc_fit.ci_hi - f.sc_fit.ci_lo) / 2;
      const double half = std::hypot(sa / bb, a * sb / (bb * bb));
      f.tau_pred_lo = f.tau_pred - half;
      f.tau_pred_hi = f.tau_pred + half;
    } else {
      f.tau_pred = f.tau_pred_lo = f.tau_pred_hi = kNaN;
    }
    const GroupStats* big = at.back();
    const ExponentFit& fs = big->fits.at("S");
    f.tau_fit_n = big->n;
    f.tau_fit_lsq = fs.lsq.ok ? fs.lsq.tau : kNaN;
    f.tau_fit_mle = fs.mle.ok ? fs.mle.tau : kNaN;
    f.tau_fit_mle_lo = fs.mle.ok ? fs.mle.ci_lo : kNaN;
    f.tau_fit_mle_hi = fs.mle.ok ? fs.mle.ci_hi : kNaN;
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<GroupStats> groups_for_fss(const nlohmann::json& summary, const std::string& name) {
  if (!summary.is_object() || summary.value("format", std::string()) != summary_format)
    throw std::runtime_error(name + ": not a JSON summary of avalanche analyze (format '" +
                             std::string(summary_format) + "')");
  const auto number = [](const nlohmann::json& v) { // null: what the summary writes for NaN
    return v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN();
  };
  std::vector<GroupStats> out;
  try {
    for (const auto& g : summary.at("groups")) {
      GroupStats s;
      s.id = g.at("id").get<std::string>();
      s.mu = g.at("mu").get<double>();
      s.n = g.at("n").get<std::int64_t>();
      s.size_unit = g.at("size_unit").get<std::string>();
      for (const char* k : {"S", "S_c", "dgamma"}) {
        const auto& m = g.at("means").at(k);
        s.means[k] =
            MeanSe{number(m.at("mean")), number(m.at("se")), m.at("count").get<std::size_t>()};
      }
      const auto& f = g.at("fits").at("S");
      ExponentFit& e = s.fits["S"];
      e.lsq.ok = f.at("lsq_ok").get<bool>();
      e.lsq.tau = number(f.at("exponent_lsq"));
      e.mle.ok = f.at("mle_ok").get<bool>();
      e.mle.tau = number(f.at("exponent_mle"));
      if (e.mle.ok) {
        e.mle.ci_lo = number(f.at("ci95_mle").at(0));
        e.mle.ci_hi = number(f.at("ci95_mle").at(1));
      }
      out.push_back(std::move(s));
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(name + ": " + e.what());
  }
  return out;
}

AnalysisResult analyze_runs(const std::vector<std::string>& paths, const AnalyzeOptions& opt) {
  AnalysisResult res;
  res.options = opt;
  if (paths.empty())
    throw std::runtime_error("no run files given");
  std::vector<Run> runs;
  runs.reserve(paths.size());
  for (const auto& p : paths)
    runs.push_back(read_run(p));

  // Group by scene identity, keeping the order of first appearance, then sort by (mu, N).
  std::vector<std::pair<std::string, std::vector<const Run*>>> groups;
  for (const Run& r : runs) {
    const std::string key = scene_key(r, opt);
    auto it = std::find_if(groups.begin(), groups.end(), [&](auto& g) { return g.first == key; });
    if (it == groups.end())
      groups.push_back({key, {&r}});
    else
      it->second.push_back(&r);
  }
  std::stable_sort(groups.begin(), groups.end(), [](const auto& a, const auto& b) {
    const Run &x = *a.second.front(), &y = *b.second.front();
    return x.mu != y.mu ? x.mu < y.mu : x.n < y.n;
  });
  for (std::size_t i = 0; i < groups.size(); ++i) {
    GroupStats g = analyze_group(groups[i].second, opt);
    g.key = groups[i].first;
    char id[32];
    std::snprintf(id, sizeof id, "g%03zu", i);
    g.id = id;
    res.groups.push_back(std::move(g));
  }

  // Finite-size scaling at every mu with at least two system sizes.
  res.fss = finite_size_scaling(res.groups);
  if (res.fss.empty())
    res.notes.push_back(fss_none_note);
  return res;
}

} // namespace av::analysis
