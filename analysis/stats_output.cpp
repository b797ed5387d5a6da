// STATS.h5 and the JSON summary, written by visiting the result fields
// (analysis/result_fields.hpp), and the text table of `avalanche analyze`, read from the summary by
// those names.
#include "analysis/analyze.hpp"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "analysis/result_fields.hpp"

namespace av::analysis {

namespace {

using fields::Bulk;
using fields::Pair;
using nlohmann::json;

/// STATS.h5: objects are groups, scalars attributes, arrays datasets with `units`.
class Hdf5Writer {
public:
  explicit Hdf5Writer(hid_t root) { open_.push_back(root); }

  void value(const std::string& name, double x) { h5::write_attr(at(), name, x); }
  void value(const std::string& name, std::int64_t x) { h5::write_attr(at(), name, x); }
  void value(const std::string& name, bool x) {
    h5::write_attr(at(), name, static_cast<std::int64_t>(x));
  }
  void value(const std::string& name, const std::string& x) { h5::write_attr(at(), name, x); }
  void value(const std::string& name, Pair p) {
    const double nan = std::nan("");
    h5::write_attr(at(), name, std::vector<double>{p.null ? nan : p.lo, p.null ? nan : p.hi});
  }
  /// A list of strings is one attribute, newline separated.
  void value(const std::string& name, const std::vector<std::string>& x) {
    std::string joined;
    for (const auto& s : x)
      joined += (joined.empty() ? "" : "\n") + s;
    h5::write_attr(at(), name, joined);
  }
  template <class T>
  void array(const std::string& name, const std::vector<T>& x, const std::string& unit, Bulk) {
    h5::write_dataset<T>(at(), name, x, unit);
  }
  template <class F> void object(const std::string& name, F&& body, const std::string& unit = "") {
    h5::Handle g = h5::create_group(at(), name);
    if (!unit.empty())
      h5::write_attr(g.get(), "units", unit);
    open_.push_back(g.get());
    body(*this);
    open_.pop_back();
  }
  template <class F> void optional(const std::string& name, bool present, F&& body) {
    if (present)
      object(name, body);
  }
  template <class N, class F>
  void list(const std::string& name, std::size_t count, N&& name_of, F&& body) {
    object(name, [&](Hdf5Writer& w) {
      for (std::size_t i = 0; i < count; ++i)
        w.object(name_of(i), [&](Hdf5Writer& e) { body(e, i); });
    });
  }

private:
  hid_t at() const { return open_.back(); }
  std::vector<hid_t> open_; ///< the groups being written, innermost last (owned by object())
};

json num(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

/// The JSON summary: objects are objects, lists arrays, non-finite numbers null; bulk arrays
/// are left out, and so is an object that holds nothing else (the scatter points).
class JsonWriter {
public:
  explicit JsonWriter(json& root) { open_.push_back(&root); }

  void value(const std::string& name, double x) { at()[name] = num(x); }
  void value(const std::string& name, std::int64_t x) { at()[name] = x; }
  void value(const std::string& name, bool x) { at()[name] = x; }
  void value(const std::string& name, const std::string& x) { at()[name] = x; }
  void value(const std::string& name, Pair p) {
    at()[name] = p.null ? json(nullptr) : json::array({num(p.lo), num(p.hi)});
  }
  void value(const std::string& name, const std::vector<std::string>& x) { at()[name] = x; }
  void array(const std::string& name, const std::vector<double>& x, const std::string&, Bulk b) {
    if (b == Bulk::yes) {
      skipped_.back() = true;
      return;
    }
    json a = json::array();
    for (double e : x)
      a.push_back(num(e));
    at()[name] = std::move(a);
  }
  void array(const std::string& name, const std::vector<std::int64_t>& x, const std::string&,
             Bulk b) {
    if (b == Bulk::no)
      at()[name] = x;
    else
      skipped_.back() = true;
  }
  template <class F> void object(const std::string& name, F&& body, const std::string& = "") {
    json& o = at()[name] = json::object();
    open_.push_back(&o);
    skipped_.push_back(false);
    body(*this);
    const bool bulk_only = skipped_.back() && o.empty();
    skipped_.pop_back();
    open_.pop_back();
    if (bulk_only)
      at().erase(name);
  }
  template <class F> void optional(const std::string& name, bool present, F&& body) {
    if (present)
      object(name, body);
    else
      at()[name] = nullptr;
  }
  template <class N, class F> void list(const std::string& name, std::size_t count, N&&, F&& body) {
    json& a = at()[name] = json::array();
    for (std::size_t i = 0; i < count; ++i) {
      json& e = a.emplace_back(json::object());
      open_.push_back(&e);
      skipped_.push_back(false);
      body(*this, i);
      skipped_.pop_back();
      open_.pop_back();
    }
  }

private:
  json& at() { return *open_.back(); }
  std::vector<json*> open_;
  std::vector<bool> skipped_{false}; ///< per open object: a bulk array was left out of it
};

// ---- the text table, from the summary's names (.at(): a name that is not there throws) -----

std::string fmt(const json& v, int prec = 3) {
  if (!v.is_number())
    return "n/a";
  std::ostringstream os;
  os << std::setprecision(prec) << v.get<double>();
  return os.str();
}

/// "[lo, hi]" of a window.
std::string bracket(const json& w) {
  std::ostringstream os;
  os << "[" << fmt(w.at(0), 2) << ", " << fmt(w.at(1), 2) << "]";
  return os.str();
}

/// "v [lo, hi]" with three decimals, "n/a" without a value (or when `ok` is false).
std::string fmt_ci(const json& v, const json& ci, bool ok = true) {
  if (!ok || !v.is_number())
    return "n/a";
  std::ostringstream os;
  const auto fixed = [](const json& x) {
    std::ostringstream o;
    if (x.is_number())
      o << std::fixed << std::setprecision(3) << x.get<double>();
    else
      o << "n/a";
    return o.str();
  };
  std::string out = fixed(v);
  if (ci.is_array())
    out += " [" + fixed(ci.at(0)) + ", " + fixed(ci.at(1)) + "]";
  return out;
}

void print_group(const json& g, std::ostream& os) {
  const json& ev = g.at("events");
  os << "== " << g.at("id").get<std::string>() << "  mu = " << fmt(g.at("mu"), 4)
     << "  N = " << g.at("n").get<std::int64_t>() << "  runs = " << g.at("runs").size()
     << "  events (total/normal/tangential) = " << ev.at("total") << "/" << ev.at("normal") << "/"
     << ev.at("tangential") << (g.at("complete").get<bool>() ? "" : "  [incomplete runs]") << "\n";
  os << std::left << std::setw(10) << "quantity" << std::setw(24) << "LSQ [95%]" << std::setw(24)
     << "MLE [95% bootstrap]" << std::setw(8) << "KS" << std::setw(20) << "window"
     << "LR vs exp / lognormal\n";
  const json& fits = g.at("fits");
  for (const char* k : {"S", "T", "S_n", "S_t"}) {
    const json& f = fits.at(k);
    std::string lr;
    for (const auto& [alt, t] : f.at("likelihood_ratio").items())
      lr += (lr.empty() ? "" : " / ") + t.at("favoured").get<std::string>();
    os << std::setw(10) << k << std::setw(24) << fmt_ci(f.at("exponent_lsq"), f.at("ci95_lsq"))
       << std::setw(24) << fmt_ci(f.at("exponent_mle"), f.at("ci95_mle")) << std::setw(8)
       << fmt(f.at("ks"), 2) << std::setw(20) << bracket(f.at("window"))
       << (lr.empty() ? "n/a" : lr) << "\n";
  }
  const json& s = fits.at("spectrum");
  os << std::setw(10) << "spectrum" << std::setw(24) << fmt_ci(s.at("exponent_lsq"), s.at("ci95"))
     << std::setw(24) << "-" << std::setw(8) << "-" << std::setw(20) << bracket(s.at("window"))
     << "corner omega_c = " << fmt(s.at("corner_frequency")) << "\n";
  for (const char* k : {"T_vs_S", "M_vs_S"}) {
    const json& p = fits.at(k);
    os << std::setw(10) << k << std::setw(24) << fmt_ci(p.at("exponent_lsq"), p.at("ci95"))
       << std::setw(24) << "-" << std::setw(8) << "-" << std::setw(20) << bracket(p.at("window"))
       << "\n";
  }
  os << "  means: ";
  for (const auto& [k, m] : g.at("means").items())
    os << "<" << k << ">=" << fmt(m.at("mean")) << " ";
  os << "\n";
  const json& fl = g.at("fluctuations");
  if (fl.is_object())
    os << "  fluctuations: corr(u,u_n) = " << fmt(fl.at("corr_u_un"))
       << "  corr(u,u_t) = " << fmt(fl.at("corr_u_ut"))
       << "  corr(u_n,u_t) = " << fmt(fl.at("corr_un_ut"))
       << "  <sigma_t>/<sigma_n> = " << fmt(fl.at("ratio_sigma_t_sigma_n")) << "\n";
  else
    os << "  fluctuations: n/a\n";
  if (!g.at("steady_state").empty()) {
    os << "  steady state (block averages):";
    for (const auto& [k, b] : g.at("steady_state").items())
      os << " " << k << " = " << fmt(b.at("mean")) << " +- " << fmt(b.at("se"));
    os << "\n";
  }
  for (const auto& n : g.at("notes"))
    os << "  note: " << n.get<std::string>() << "\n";
}

void print_fss(const json& f, std::ostream& os) {
  const json& n = f.at("n");
  os << "== finite-size scaling, mu = " << fmt(f.at("mu"), 4) << ", N = " << fmt(n.front(), 6)
     << ".." << fmt(n.back(), 6) << " (" << n.size() << " sizes)\n";
  const auto exponent = [&](const char* k) {
    const json& e = f.at(k);
    return fmt_ci(e.at("exponent_lsq"), e.at("ci95"), e.at("fit_ok").get<bool>());
  };
  os << "  alpha = " << exponent("alpha") << "   chi = " << exponent("chi")
     << "   d_f = " << exponent("d_f") << "\n";
  const json &tp = f.at("tau_pred"), &tf = f.at("tau_fit");
  os << "  tau = 2 - alpha d/d_f = "
     << fmt_ci(tp.at("value"), tp.at("ci95"), tp.at("ok").get<bool>())
     << "   fitted tau (N = " << tf.at("n") << "): LSQ " << fmt(tf.at("exponent_lsq")) << ", MLE "
     << fmt_ci(tf.at("exponent_mle"), tf.at("ci95")) << "\n";
}

} // namespace

void write_stats(const AnalysisResult& r, const std::string& path) {
  // Written under a temporary name and renamed when complete: a write that fails (a full disk)
  // leaves no STATS.h5 that looks finished.
  const std::string partial = path + ".partial";
  try {
    h5::Handle f = h5::create_file(partial, true);
    h5::Handle root = h5::open_group(f.get(), "/");
    h5::write_attr(root.get(), "format", std::string(stats_format));
    h5::write_attr(root.get(), "format_version", std::int64_t{stats_format_version});
    Hdf5Writer w(root.get());
    fields::describe(w, r);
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
  out["format"] = summary_format;
  out["format_version"] = summary_format_version;
  JsonWriter w(out);
  fields::describe(w, r);
  return out;
}

void print_summary(const AnalysisResult& r, std::ostream& os) {
  const json j = summary_json(r);
  for (const auto& g : j.at("groups"))
    print_group(g, os);
  for (const auto& f : j.at("across"))
    print_fss(f, os);
  for (const auto& n : j.at("notes"))
    os << "note: " << n.get<std::string>() << "\n";
}

} // namespace av::analysis
