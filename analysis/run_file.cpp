#include "analysis/run_file.hpp"

#include <algorithm>
#include <stdexcept>

namespace av::analysis {

namespace {

Catalog read_catalog(hid_t file, const std::string& path) {
  Catalog c;
  if (!h5_exists(file, path))
    return c;
  H5Id g = open_group(file, path);
  c.present = true;
  c.observable = attr_string(g.get(), "observable").value_or("");
  c.steady_from = attr_double(g.get(), "steady_from").value_or(1.0);
  c.steady_strain = attr_double(g.get(), "steady_strain").value_or(0.0);
  c.dt = attr_double(g.get(), "dt").value_or(0.0);
  c.strain_step = attr_double(g.get(), "strain_step").value_or(0.0);
  c.box_length = attr_double(g.get(), "box_length").value_or(0.0);
  c.start_strain = read_doubles(g.get(), "start_strain");
  c.size = read_doubles(g.get(), "size");
  c.duration = read_doubles(g.get(), "duration");
  c.max_drop_rate = read_doubles(g.get(), "max_drop_rate");
  c.interval = read_doubles(g.get(), "interval");
  // A truncated write can leave datasets of unequal length: keep the common prefix.
  std::size_t n = c.size.size();
  for (auto* v : {&c.start_strain, &c.duration, &c.max_drop_rate, &c.interval})
    if (!v->empty())
      n = std::min(n, v->size());
  for (auto* v : {&c.start_strain, &c.size, &c.duration, &c.max_drop_rate, &c.interval})
    if (v->size() > n)
      v->resize(n);
  return c;
}

} // namespace

double attr_number(const Run& run, const std::string& key, double fallback) {
  auto it = run.attrs.find(key);
  if (it == run.attrs.end())
    return fallback;
  if (auto* d = std::get_if<double>(&it->second))
    return *d;
  if (auto* i = std::get_if<std::int64_t>(&it->second))
    return static_cast<double>(*i);
  return fallback;
}

Run read_run(const std::string& path) {
  Run r;
  r.path = path;
  H5Id f = open_file_read(path);
  H5Id root = open_group(f.get(), "/");
  r.attrs = read_attributes(root.get());
  auto fmt = r.attrs.find("format");
  if (fmt == r.attrs.end() || !std::holds_alternative<std::string>(fmt->second) ||
      std::get<std::string>(fmt->second) != "avalanche-run")
    throw std::runtime_error("'" + path + "' is not an avalanche run file (format attribute)");
  r.mu = attr_number(r, "contact.mu", 0.0);
  r.n = static_cast<std::int64_t>(attr_number(r, "particles.n", 0.0));
  r.complete = attr_number(r, "complete", 0.0) != 0.0;
  r.box_length = attr_number(r, "derived.box_length", 0.0);

  if (h5_exists(f.get(), "/series")) {
    r.series.present = true;
    r.series.strain = read_doubles(f.get(), "/series/strain");
    r.series.time = read_doubles(f.get(), "/series/time");
    r.series.sigma = read_doubles(f.get(), "/series/sigma");
    r.series.sigma_n = read_doubles(f.get(), "/series/sigma_n");
    r.series.sigma_t = read_doubles(f.get(), "/series/sigma_t");
    if (h5_exists(f.get(), "/series/pressure"))
      r.series.pressure = read_doubles(f.get(), "/series/pressure");
    if (h5_exists(f.get(), "/series/contacts"))
      r.series.contacts = read_doubles(f.get(), "/series/contacts");
    if (h5_exists(f.get(), "/series/sliding"))
      r.series.sliding = read_doubles(f.get(), "/series/sliding");
  }
  r.total = read_catalog(f.get(), "/avalanches/total");
  r.normal = read_catalog(f.get(), "/avalanches/normal");
  r.tangential = read_catalog(f.get(), "/avalanches/tangential");
  if (r.box_length <= 0)
    r.box_length = r.total.box_length;

  if (h5_exists(f.get(), "/spectrum/power")) {
    H5Id g = open_group(f.get(), "/spectrum");
    r.spectrum.present = true;
    r.spectrum.omega = read_doubles(g.get(), "omega");
    r.spectrum.power = read_doubles(g.get(), "power");
    r.spectrum.segments = attr_double(g.get(), "segments").value_or(0.0);
    r.spectrum.segment_length = attr_double(g.get(), "segment_length").value_or(0.0);
    r.spectrum.sample_dt = attr_double(g.get(), "sample_dt").value_or(0.0);
    if (r.spectrum.segments <= 0 || r.spectrum.omega.size() != r.spectrum.power.size())
      r.spectrum.present = false; // nothing averaged yet
  }

  if (h5_exists(f.get(), "/snapshots")) {
    H5Id g = open_group(f.get(), "/snapshots");
    H5G_info_t info;
    H5Gget_info(g.get(), &info);
    std::vector<std::pair<long, std::string>> names;
    for (hsize_t i = 0; i < info.nlinks; ++i) {
      const ssize_t len =
          H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
      std::string name(static_cast<std::size_t>(len), '\0');
      H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(),
                         static_cast<std::size_t>(len) + 1, H5P_DEFAULT);
      long idx = 0;
      try {
        idx = std::stol(name);
      } catch (const std::exception&) {
        continue; // not a snapshot index
      }
      names.emplace_back(idx, name);
    }
    std::sort(names.begin(), names.end());
    for (auto& [i, n] : names)
      r.snapshots.push_back(n);
  }
  return r;
}

Snapshot read_snapshot(hid_t file, const std::string& name) {
  Snapshot s;
  const std::string p = "/snapshots/" + name;
  H5Id g = open_group(file, p);
  s.strain = attr_double(g.get(), "strain").value_or(0.0);
  s.step = attr_double(g.get(), "step").value_or(0.0);
  s.time = attr_double(g.get(), "time").value_or(0.0);
  s.box_length = attr_double(g.get(), "box_length").value_or(0.0);
  s.box_offset = attr_double(g.get(), "box_offset").value_or(0.0);
  s.x = read_doubles(g.get(), "x");
  s.y = read_doubles(g.get(), "y");
  s.vx = read_doubles(g.get(), "vx");
  s.vy = read_doubles(g.get(), "vy");
  s.omega = read_doubles(g.get(), "omega");
  s.radius = read_doubles(g.get(), "radius");
  s.species = read_int64(g.get(), "species");
  const std::size_t n = s.x.size();
  if (s.y.size() != n || s.radius.size() != n)
    throw std::runtime_error("snapshot " + name + ": x, y and radius differ in length");
  for (auto* v : {&s.vx, &s.vy, &s.omega})
    v->resize(n, 0.0); // mu = 0 runs may not need omega; zeros are the honest value
  s.species.resize(n, 0);
  if (h5_exists(g.get(), "contacts/i")) {
    s.has_contacts = true;
    s.ci = read_int64(g.get(), "contacts/i");
    s.cj = read_int64(g.get(), "contacts/j");
    s.fn = read_doubles(g.get(), "contacts/fn");
    s.ft = read_doubles(g.get(), "contacts/ft");
    s.sliding = read_int64(g.get(), "contacts/sliding");
    const std::size_t m = s.ci.size();
    s.cj.resize(m, 0);
    s.fn.resize(m, 0.0);
    s.ft.resize(m, 0.0);
    s.sliding.resize(m, 0);
  }
  return s;
}

} // namespace av::analysis
