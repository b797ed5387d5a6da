// RunFile and analyze(): the one run-file reader (engine/run_reader.hpp) and the analysis
// pipeline (analysis/analyze.hpp) from Python, their vectors handed to numpy without a copy.
#include <cmath>
#include <fstream>

#include <pybind11/stl.h>

#include <hdf5.h>

#include "analysis/analyze.hpp"
#include "analysis/commands.hpp"
#include "analysis/events.hpp"
#include "analysis/result_fields.hpp"
#include "engine/h5.hpp"
#include "engine/run_reader.hpp"
#include "python/bindings.hpp"

namespace av::python {
namespace {

using av::Catalog;

py::object attr_value(const av::AttrValue& v) {
  return std::visit([](const auto& x) -> py::object { return py::cast(x); }, v);
}

py::dict catalog_dict(Catalog&& c) {
  py::dict out;
  out["start_strain"] = to_numpy(std::move(c.start_strain));
  out["size"] = to_numpy(std::move(c.size));
  out["duration"] = to_numpy(std::move(c.duration));
  out["max_drop_rate"] = to_numpy(std::move(c.max_drop_rate));
  out["interval"] = to_numpy(std::move(c.interval));
  out["present"] = c.present;
  out["observable"] = c.observable;
  out["steady_from"] = c.steady_from;
  out["steady_strain"] = c.steady_strain;
  out["dt"] = c.dt;
  out["strain_step"] = c.strain_step;
  out["box_length"] = c.box_length;
  return out;
}

Catalog& part_of(av::Run& r, const std::string& part) {
  if (part == "total")
    return r.total;
  if (part == "normal")
    return r.normal;
  if (part == "tangential")
    return r.tangential;
  throw py::value_error("no avalanche catalogue '" + part + "' (total, normal or tangential)");
}

av::Run read(const std::string& path) {
  py::gil_scoped_release release;
  return av::read_run(path);
}

/// Every /series column the file has, as numpy (integer columns, step among them, as int64).
py::dict read_series(const std::string& path) {
  py::dict out;
  std::vector<std::pair<std::string, std::vector<std::int64_t>>> ints;
  std::vector<std::pair<std::string, std::vector<double>>> reals;
  {
    py::gil_scoped_release release;
    const h5::Handle f = h5::open_file(path);
    if (!h5::exists(f.get(), "series"))
      return out;
    const h5::Handle g = h5::open_group(f.get(), "series");
    for (const std::string& name : h5::children(g.get())) {
      const h5::Handle d = h5::open_dataset(g.get(), name);
      const hid_t type = H5Dget_type(d.get());
      const bool integer = type >= 0 && H5Tget_class(type) == H5T_INTEGER;
      if (type >= 0)
        H5Tclose(type);
      if (integer)
        ints.emplace_back(name, h5::read_dataset<std::int64_t>(g.get(), name));
      else
        reals.emplace_back(name, h5::read_dataset<double>(g.get(), name));
    }
  }
  // The clock first, then the columns in name order.
  auto put = [&](auto& columns, bool clock) {
    for (auto& [name, values] : columns)
      if ((name == "step" || name == "strain" || name == "time") == clock)
        out[py::str(name)] = to_numpy(std::move(values));
  };
  for (const bool clock : {true, false}) {
    put(ints, clock);
    put(reals, clock);
  }
  return out;
}

/// A run file read once; its arrays are numpy arrays owned by this object.
struct PyRunFile {
  std::string path;
  py::dict attrs, series, catalogs;
  py::object spectrum = py::none();
  std::vector<std::string> snapshots, event_names;
  std::vector<double> radius; ///< /events/radius
  bool complete = false;
  double mu = 0, box_length = 0;
  std::int64_t n = 0;

  explicit PyRunFile(const std::string& p) : path(p) {
    av::Run r = read(p);
    for (auto& [k, v] : r.attrs)
      attrs[py::str(k)] = attr_value(v);
    complete = r.complete, mu = r.mu, n = r.n, box_length = r.box_length;
    series = read_series(p);
    for (const char* part : {"total", "normal", "tangential"})
      catalogs[part] = catalog_dict(std::move(part_of(r, part)));
    if (r.spectrum.present) {
      py::dict sp;
      sp["omega"] = to_numpy(std::move(r.spectrum.omega));
      sp["power"] = to_numpy(std::move(r.spectrum.power));
      sp["segments"] = r.spectrum.segments;
      sp["segment_length"] = r.spectrum.segment_length;
      sp["sample_dt"] = r.spectrum.sample_dt;
      spectrum = sp;
    }
    snapshots = std::move(r.snapshots);
    event_names = std::move(r.events);
    radius = std::move(r.radius);
  }

  /// A group name: `which` itself if a string, else its position in `names` (negative from
  /// the end); IndexError naming `what` past the end.
  std::string pick(const std::vector<std::string>& names, const py::object& which, const char* arg,
                   const char* what) const {
    if (py::isinstance<py::str>(which))
      return which.cast<std::string>();
    const long long k = as_integer(which, arg);
    const long long count = static_cast<long long>(names.size());
    if (k >= count || k < -count)
      throw py::index_error(path + ": no " + what + " " + std::to_string(k) + " (it holds " +
                            std::to_string(count) + ")");
    return names[static_cast<std::size_t>(k < 0 ? count + k : k)];
  }

  py::dict event(const py::object& which) const {
    const std::string name = pick(event_names, which, "event", "captured event");
    av::CapturedEvent e;
    {
      py::gil_scoped_release release;
      const h5::Handle f = h5::open_file(path);
      e = av::read_event(f.get(), name);
    }
    const auto frame = [](av::EventFrame&& fr) {
      py::dict d;
      d["step"] = fr.step, d["strain"] = fr.strain, d["time"] = fr.time;
      d["box_offset"] = fr.box_offset;
      d["x"] = to_numpy(std::move(fr.x));
      d["y"] = to_numpy(std::move(fr.y));
      d["vx"] = to_numpy(std::move(fr.vx));
      d["vy"] = to_numpy(std::move(fr.vy));
      d["omega"] = to_numpy(std::move(fr.omega));
      py::dict c;
      c["i"] = to_numpy(std::move(fr.ci));
      c["j"] = to_numpy(std::move(fr.cj));
      c["sliding"] = to_numpy(std::move(fr.sliding));
      d["contacts"] = c;
      return d;
    };
    py::dict out;
    out["name"] = name;
    out["start_strain"] = e.start_strain, out["size"] = e.size, out["duration"] = e.duration;
    out["box_length"] = e.box_length;
    out["radius"] = to_numpy(std::vector<double>(radius));
    out["start"] = frame(std::move(e.start));
    out["end"] = frame(std::move(e.end));
    py::dict slid;
    slid["i"] = to_numpy(std::move(e.slid_i));
    slid["j"] = to_numpy(std::move(e.slid_j));
    out["slid"] = slid;
    return out;
  }

  py::dict snapshot(const py::object& which) const {
    const std::string name = pick(snapshots, which, "snapshot", "snapshot");
    av::Snapshot s;
    {
      py::gil_scoped_release release;
      const h5::Handle f = h5::open_file(path);
      s = av::read_snapshot(f.get(), name);
    }
    py::dict out;
    out["name"] = name;
    out["strain"] = s.strain, out["step"] = static_cast<std::int64_t>(s.step), out["time"] = s.time;
    out["box_length"] = s.box_length, out["box_offset"] = s.box_offset;
    out["x"] = to_numpy(std::move(s.x));
    out["y"] = to_numpy(std::move(s.y));
    out["vx"] = to_numpy(std::move(s.vx));
    out["vy"] = to_numpy(std::move(s.vy));
    out["omega"] = to_numpy(std::move(s.omega));
    out["radius"] = to_numpy(std::move(s.radius));
    out["species"] = to_numpy(std::move(s.species));
    if (s.has_contacts) {
      py::dict c;
      c["i"] = to_numpy(std::move(s.ci));
      c["j"] = to_numpy(std::move(s.cj));
      c["fn"] = to_numpy(std::move(s.fn));
      c["ft"] = to_numpy(std::move(s.ft));
      c["sliding"] = to_numpy(std::move(s.sliding));
      out["contacts"] = c;
    } else {
      out["contacts"] = py::none();
    }
    return out;
  }
};

/// A fit window (lo, hi), checked here so that the message names the keyword, not the CLI's
/// flag (the same rule as analysis/commands.cpp's).
std::vector<double> window(const py::object& w, const char* name) {
  if (w.is_none())
    return {};
  std::vector<double> out;
  for (const auto& x : w)
    out.push_back(as_real(x, "a window bound"));
  if (out.size() != 2 || !(out[0] > 0) || !(out[1] > out[0]))
    throw py::value_error(std::string(name) + " needs two values 0 < lo < hi, got " +
                          std::string(py::repr(w)));
  return out;
}

/// The Python dicts of the results: the JSON summary's structure and names, with every array
/// (bulk ones too: scatter, series windows, spectra, snapshots) as numpy and NaN as None.
class DictWriter {
public:
  explicit DictWriter(py::dict root) { open_.push_back(std::move(root)); }

  void value(const std::string& name, double x) { put(name, real(x)); }
  void value(const std::string& name, std::int64_t x) { put(name, py::int_(x)); }
  void value(const std::string& name, bool x) { put(name, py::bool_(x)); }
  void value(const std::string& name, const std::string& x) { put(name, py::str(x)); }
  void value(const std::string& name, analysis::fields::Pair p) {
    if (p.null)
      put(name, py::none());
    else
      put(name, py::list(py::make_tuple(real(p.lo), real(p.hi))));
  }
  void value(const std::string& name, const std::vector<std::string>& x) { put(name, py::cast(x)); }
  template <class T>
  void array(const std::string& name, const std::vector<T>& x, const std::string&,
             analysis::fields::Bulk) {
    put(name, to_numpy(std::vector<T>(x)));
  }
  template <class F> void object(const std::string& name, F&& body, const std::string& = "") {
    py::dict d;
    put(name, d);
    open_.push_back(d);
    body(*this);
    open_.pop_back();
  }
  template <class F> void optional(const std::string& name, bool present, F&& body) {
    if (present)
      object(name, body);
    else
      put(name, py::none());
  }
  template <class N, class F> void list(const std::string& name, std::size_t count, N&&, F&& body) {
    py::list items;
    for (std::size_t i = 0; i < count; ++i) {
      py::dict d;
      items.append(d);
      open_.push_back(d);
      body(*this, i);
      open_.pop_back();
    }
    put(name, items);
  }

private:
  static py::object real(double x) {
    return std::isfinite(x) ? py::object(py::float_(x)) : py::none();
  }
  void put(const std::string& name, py::object v) { open_.back()[py::str(name)] = std::move(v); }
  std::vector<py::dict> open_;
};

py::object analyze(const py::object& runs, const py::object& s_window, const py::object& t_window,
                   const py::object& scaling_window, const py::object& spectrum_window,
                   const py::object& bootstrap, const py::object& seed, bool xlo_scan,
                   const py::object& pdf_bins, const py::object& avg_bins,
                   const py::object& steady_from, const py::object& stats,
                   const py::object& json_path) {
  analysis::AnalyzeArgs a;
  if (py::isinstance<py::str>(runs) || py::hasattr(runs, "__fspath__"))
    a.runs = {fspath(runs)};
  else
    for (const auto& r : runs)
      a.runs.push_back(fspath(r));
  for (const std::string& r : a.runs)
    require_file(r, "run file");
  a.s_window = window(s_window, "s_window");
  a.t_window = window(t_window, "t_window");
  a.scaling_window = window(scaling_window, "scaling_window");
  a.spectrum_window = window(spectrum_window, "spectrum_window");
  if (!bootstrap.is_none())
    a.bootstrap = static_cast<std::size_t>(std::max(0LL, as_integer(bootstrap, "bootstrap")));
  if (!seed.is_none())
    a.seed = static_cast<std::uint64_t>(as_integer(seed, "seed"));
  a.no_scan = !xlo_scan;
  if (!pdf_bins.is_none())
    a.pdf_bins = static_cast<int>(as_integer(pdf_bins, "pdf_bins"));
  if (!avg_bins.is_none())
    a.avg_bins = static_cast<int>(as_integer(avg_bins, "avg_bins"));
  if (!steady_from.is_none())
    a.steady_from = as_real(steady_from, "steady_from");
  if (a.pdf_bins < 1 || a.pdf_bins > 100 || a.avg_bins < 1 || a.avg_bins > 100)
    throw py::value_error("pdf_bins and avg_bins must be in [1, 100]");
  if (!stats.is_none())
    a.out = fspath(stats);
  if (!json_path.is_none())
    a.json = fspath(json_path);

  analysis::AnalysisResult r;
  {
    py::gil_scoped_release release;
    r = analysis::analyze_runs(a.runs, analysis::analyze_options(a));
    if (!a.out.empty())
      analysis::write_stats(r, a.out);
    if (!a.json.empty()) {
      std::ofstream js(a.json);
      if (!js)
        throw std::runtime_error("cannot write '" + a.json + "'");
      js << analysis::summary_json(r).dump(2) << "\n";
    }
  }
  py::dict out;
  out["format"] = analysis::summary_format;
  out["format_version"] = analysis::summary_format_version;
  DictWriter w(out);
  analysis::fields::describe(w, r);
  return out;
}

} // namespace

py::dict avalanches_of(const std::string& path, const std::string& part) {
  av::Run r = read(path);
  return catalog_dict(std::move(part_of(r, part)));
}

py::dict analyze_events(const py::object& run, double radius, const py::object& threshold,
                        double floor_fraction, double floor_quantile) {
  av::analysis::EventOptions o;
  o.radius = radius;
  o.threshold = threshold.is_none() ? -1.0 : threshold.cast<double>();
  if (!threshold.is_none() && !(o.threshold >= 0))
    throw py::value_error("threshold must be >= 0 (d0^2) or None (the noise floor)");
  if (!(radius > 0))
    throw py::value_error("radius must be > 0 (d0)");
  if (!(floor_fraction > 0 && floor_fraction <= 1) || !(floor_quantile >= 0 && floor_quantile <= 1))
    throw py::value_error("floor_fraction must lie in (0, 1] and floor_quantile in [0, 1]");
  o.smallest_fraction = floor_fraction;
  o.noise_quantile = floor_quantile;
  const std::string file = fspath(run);
  require_file(file, "run file");
  av::analysis::EventsReport r;
  {
    py::gil_scoped_release release;
    r = av::analysis::analyze_events(file, o, true);
  }
  py::dict out;
  out["path"] = r.path, out["n"] = r.n, out["box_length"] = r.box_length;
  out["radius"] = r.radius, out["threshold"] = r.threshold;
  out["threshold_rule"] = r.threshold_rule, out["floor_events"] = r.floor_events;
  py::list events;
  for (std::size_t k = 0; k < r.events.size(); ++k) {
    const av::analysis::EventSummary& s = r.events[k];
    av::analysis::DiskField& f = r.fields[k];
    py::dict e;
    e["name"] = s.name, e["start_strain"] = s.start_strain, e["size"] = s.size;
    e["duration"] = s.duration;
    e["participating"] = s.extent.count, e["rg"] = s.extent.rg, e["major"] = s.extent.major;
    e["minor"] = s.extent.minor, e["angle"] = s.extent.angle;
    e["centre"] = py::make_tuple(s.extent.cx, s.extent.cy);
    py::dict cl;
    cl["count"] = s.cluster.count, cl["rg"] = s.cluster.rg, cl["major"] = s.cluster.major;
    cl["minor"] = s.cluster.minor, cl["angle"] = s.cluster.angle;
    e["cluster"] = cl;
    e["contacts_start"] = s.contacts.at_start, e["contacts_end"] = s.contacts.at_end;
    e["opened"] = s.contacts.opened, e["closed"] = s.contacts.closed;
    e["slid"] = s.contacts.slid;
    e["d2min_median"] = s.d2min_median, e["d2min_max"] = s.d2min_max;
    std::vector<std::int64_t> in(f.d2min.size());
    for (std::size_t q = 0; q < in.size(); ++q)
      in[q] = f.d2min[q] > r.threshold ? 1 : 0;
    e["is_participating"] = to_numpy(std::move(in));
    e["ux"] = to_numpy(std::move(f.ux));
    e["uy"] = to_numpy(std::move(f.uy));
    e["d2min"] = to_numpy(std::move(f.d2min));
    std::vector<std::int64_t> nb(f.neighbours.begin(), f.neighbours.end());
    e["neighbours"] = to_numpy(std::move(nb));
    events.append(e);
  }
  out["events"] = events;
  return out;
}

void bind_results(py::module_& m) {
  py::class_<PyRunFile> run(m, "RunFile", R"(A run file read back (docs/HDF5_LAYOUT.md).

RunFile(path) reads the root attributes, /series, the three avalanche catalogues and /spectrum
at once (missing groups come back empty); snapshots are read on demand. Arrays are numpy
arrays this object owns.)");
  def_init(run, "__init__(self, path: str | os.PathLike[str]) -> None",
           py::init([](const py::object& path) {
             const std::string file = fspath(path);
             require_file(file, "run file");
             return PyRunFile(file);
           }),
           "Reads the run file at `path` (FileNotFoundError if it is missing).", py::arg("path"));
  property(
      run, "path: str", [](const PyRunFile& r) { return r.path; }, "The file read.");
  property(
      run, "attrs: dict[str, Any]", [](const PyRunFile& r) { return r.attrs; },
      "Root attributes: every scene key, derived.*, complete, engine_version, ...");
  property(
      run, "complete: bool", [](const PyRunFile& r) { return r.complete; },
      "True when the run reached its end.");
  property(
      run, "mu: float", [](const PyRunFile& r) { return r.mu; }, "contact.mu of the run.");
  property(
      run, "n: int", [](const PyRunFile& r) { return r.n; }, "particles.n of the run.");
  property(
      run, "box_length: float", [](const PyRunFile& r) { return r.box_length; },
      "The box side L (d0).");
  property(
      run, "series: dict[str, npt.NDArray[Any]]", [](const PyRunFile& r) { return r.series; },
      "/series as numpy arrays, every column the file has: step (int64), strain, time, "
      "sigma, sigma_n, sigma_t, pressure (m/t0^2), kinetic_energy (m d0^2/t0^2), contacts, "
      "sliding (int64); empty without a series.");
  def(
      run, "avalanches(self, part: str = 'total') -> dict[str, Any]",
      [](const PyRunFile& r, const std::string& part) {
        if (!r.catalogs.contains(py::str(part)))
          throw py::value_error("no avalanche catalogue '" + part +
                                "' (total, normal or tangential)");
        return r.catalogs[py::str(part)];
      },
      "/avalanches/<part> (total, normal, tangential): numpy arrays start_strain, size "
      "(m d0^2/t0^2), duration (strain), max_drop_rate (m/t0^3), interval (strain), and the "
      "catalogue's present, observable, steady_from, steady_strain, dt, strain_step, "
      "box_length.",
      py::arg("part") = "total");
  property(
      run, "spectrum: dict[str, Any] | None", [](const PyRunFile& r) { return r.spectrum; },
      "/spectrum (omega 1/t0, power, segments, segment_length, sample_dt) or None.");
  property(
      run, "snapshots: list[str]", [](const PyRunFile& r) { return r.snapshots; },
      "Snapshot names in strain order.");
  def(run, "snapshot(self, which: int | str = -1) -> dict[str, Any]", &PyRunFile::snapshot,
      "A snapshot by position in `snapshots` (negative from the end) or by name: strain, "
      "step (int), time, box_length, box_offset, x, y, vx, vy, omega, radius, species (in tag "
      "order), and contacts {i, j, fn, ft, sliding} (touching pairs, by tag) or None.",
      py::arg("which") = -1);
  property(
      run, "event_names: list[str]", [](const PyRunFile& r) { return r.event_names; },
      "Names of the captured events (/events, analysis.capture_min_size) in order.");
  def(run, "event(self, which: int | str = 0) -> dict[str, Any]", &PyRunFile::event,
      "A captured event by position in `event_names` (negative from the end) or by name: "
      "start_strain, size (m d0^2/t0^2), duration (strain), box_length, radius (tag order), "
      "start and end frames {step, strain, time, box_offset, x, y, vx, vy, omega (tag order; "
      "the end frame's positions the images nearest the start), contacts {i, j, sliding} "
      "(touching pairs by tag, i < j)}, and slid {i, j}: the pairs that slid at one step of "
      "the drop at least.",
      py::arg("which") = 0);
  property(
      run, "events: list[dict[str, Any]]",
      [](const PyRunFile& r) {
        py::list out;
        for (const std::string& name : r.event_names)
          out.append(r.event(py::str(name)));
        return out;
      },
      "Every captured event as event() returns it (read from the file at each access).");
  property(
      run, "scene: Scene",
      [](const PyRunFile& r) {
        if (!r.attrs.contains("scene_toml"))
          throw std::runtime_error(r.path + ": no scene_toml attribute");
        return parse_scene(r.attrs["scene_toml"].cast<std::string>(), {}, r.path + " (scene_toml)");
      },
      "The scene the run was started with.");
  run.def("__repr__", [](const PyRunFile& r) {
    return "RunFile(" + r.path + ", N=" + std::to_string(r.n) +
           (r.complete ? ", complete" : ", incomplete") + ")";
  });

  def(m,
      "analyze(runs: str | os.PathLike[str] | Sequence[str | os.PathLike[str]], *, s_window: "
      "tuple[float, float] | None = None, t_window: tuple[float, float] | None = None, "
      "scaling_window: tuple[float, float] | None = None, spectrum_window: tuple[float, float] "
      "| None = None, bootstrap: int | None = None, seed: int | None = None, xlo_scan: bool = "
      "True, pdf_bins: int | None = None, avg_bins: int | None = None, steady_from: float | "
      "None = None, stats: str | os.PathLike[str] | None = None, json: str | "
      "os.PathLike[str] | None = None) -> dict[str, Any]",
      &analyze,
      R"(The statistics of `avalanche analyze RUN... [--json]`, as dicts.

Returns the results under the names and paths of the JSON summary and STATS.h5 (format
avalanche-summary, docs/ANALYSIS.md "Result fields": per group pdfs, binned, fits, means,
fluctuations, steady_state, ...; per mu the finite-size scaling `across`), every array as numpy,
the bulk arrays the JSON file leaves out too (scatter, the fluctuations window, the raw
spectrum, the snapshot), non-finite numbers and missing optional parts as None. Keywords
mirror the CLI's flags (windows are (lo, hi) pairs; defaults as the CLI's); stats= and json=
also write STATS.h5 and the JSON file.)",
      py::arg("runs"), py::kw_only(), py::arg("s_window") = py::none(),
      py::arg("t_window") = py::none(), py::arg("scaling_window") = py::none(),
      py::arg("spectrum_window") = py::none(), py::arg("bootstrap") = py::none(),
      py::arg("seed") = py::none(), py::arg("xlo_scan") = true, py::arg("pdf_bins") = py::none(),
      py::arg("avg_bins") = py::none(), py::arg("steady_from") = py::none(),
      py::arg("stats") = py::none(), py::arg("json") = py::none());

  def(m,
      "analyze_events(run: str | os.PathLike[str], *, radius: float = 2.5, threshold: float | "
      "None = None, floor_fraction: float = 0.1, floor_quantile: float = 0.99) -> dict[str, "
      "Any]",
      &analyze_events,
      R"(The per-event analysis of `avalanche events RUN.h5`, as dicts (analysis/events.hpp).

D2_min (Falk and Langer 1998, not divided by the neighbour count) within `radius` d0 of each
disk at the start, the non-affine displacement (ux, uy: the box's affine shear dgamma y removed),
the participating set (D2_min > threshold; None: the quantile floor_quantile of D2_min over the
smallest floor_fraction of the captured events by S), its count, radius of gyration, principal
axes (major, minor in d0, angle of the major axis from x in degrees) and centre, the same for
the largest set of participating disks linked by contacts at the start (cluster: count, rg,
major, minor, angle), and the contacts opened, closed and slid. Returns path, n, box_length, radius, threshold, threshold_rule,
floor_events and events: one dict per event with those numbers and the per-disk numpy arrays
d2min, ux, uy, is_participating (0/1), neighbours (tag order).)",
      py::arg("run"), py::kw_only(), py::arg("radius") = 2.5, py::arg("threshold") = py::none(),
      py::arg("floor_fraction") = 0.1, py::arg("floor_quantile") = 0.99);
}

} // namespace av::python
