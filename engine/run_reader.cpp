#include "engine/run_reader.hpp"

#include <algorithm>
#include <charconv>
#include <stdexcept>

namespace av {
namespace {

std::vector<double> doubles_or_empty(hid_t loc, const std::string& path) {
  return h5::exists(loc, path) ? h5::read_dataset<double>(loc, path) : std::vector<double>{};
}

std::vector<std::int64_t> ints_or_empty(hid_t loc, const std::string& path) {
  return h5::exists(loc, path) ? h5::read_dataset<std::int64_t>(loc, path)
                               : std::vector<std::int64_t>{};
}

Catalog read_catalog(hid_t file, const std::string& path) {
  Catalog c;
  if (!h5::exists(file, path))
    return c;
  h5::Handle g = h5::open_group(file, path);
  c.present = true;
  c.observable = h5::attr_string(g.get(), "observable").value_or("");
  c.steady_from = h5::attr_double(g.get(), "steady_from").value_or(1.0);
  c.steady_strain = h5::attr_double(g.get(), "steady_strain").value_or(0.0);
  c.dt = h5::attr_double(g.get(), "dt").value_or(0.0);
  c.strain_step = h5::attr_double(g.get(), "strain_step").value_or(0.0);
  c.box_length = h5::attr_double(g.get(), "box_length").value_or(0.0);
  c.start_strain = doubles_or_empty(g.get(), "start_strain");
  c.size = doubles_or_empty(g.get(), "size");
  c.duration = doubles_or_empty(g.get(), "duration");
  c.max_drop_rate = doubles_or_empty(g.get(), "max_drop_rate");
  c.interval = doubles_or_empty(g.get(), "interval");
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

// Snapshot groups are named by their index; anything else under /snapshots is not one.
// The numbered children of `group` (/snapshots, /events) in numeric order.
std::vector<std::string> numbered_children(hid_t file, const std::string& group) {
  if (!h5::exists(file, group))
    return {};
  h5::Handle g = h5::open_group(file, group);
  std::vector<std::pair<long, std::string>> named;
  for (std::string& name : h5::children(g.get())) {
    long idx = 0;
    const auto [end, ec] = std::from_chars(name.data(), name.data() + name.size(), idx);
    if (ec == std::errc() && end == name.data() + name.size())
      named.emplace_back(idx, std::move(name));
  }
  std::sort(named.begin(), named.end());
  std::vector<std::string> out;
  for (auto& [idx, name] : named)
    out.push_back(std::move(name));
  return out;
}

} // namespace

RunHeader read_header(hid_t file) {
  RunHeader h;
  h5::Handle root = h5::open_group(file, "/");
  h.attrs = h5::read_attributes(root.get());
  auto text = [&](const char* key) -> std::string {
    const auto it = h.attrs.find(key);
    return it != h.attrs.end() && std::holds_alternative<std::string>(it->second)
               ? std::get<std::string>(it->second)
               : std::string();
  };
  auto integer = [&](const char* key) -> std::int64_t {
    const auto it = h.attrs.find(key);
    return it != h.attrs.end() && std::holds_alternative<std::int64_t>(it->second)
               ? std::get<std::int64_t>(it->second)
               : 0;
  };
  if (text("format") != "avalanche-run")
    throw std::runtime_error(h5::file_name(file) +
                             " is not an avalanche run file (its format attribute is not "
                             "\"avalanche-run\")");
  h.scene_toml = text("scene_toml");
  h.complete = integer("complete") != 0;
  h.failure = text("failure");
  h.restarts = integer("run.restarts");
  return h;
}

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
  h5::Handle f = h5::open_file(path);
  const RunHeader header = read_header(f.get());
  r.attrs = header.attrs;
  r.complete = header.complete;
  r.mu = attr_number(r, "contact.mu", 0.0);
  r.n = static_cast<std::int64_t>(attr_number(r, "particles.n", 0.0));
  r.box_length = attr_number(r, "derived.box_length", 0.0);

  if (h5::exists(f.get(), "/series")) {
    r.series.present = true;
    for (auto [name, column] : {std::pair{"strain", &r.series.strain},
                                {"time", &r.series.time},
                                {"sigma", &r.series.sigma},
                                {"sigma_n", &r.series.sigma_n},
                                {"sigma_t", &r.series.sigma_t},
                                {"pressure", &r.series.pressure},
                                {"contacts", &r.series.contacts},
                                {"sliding", &r.series.sliding}})
      *column = doubles_or_empty(f.get(), std::string("/series/") + name);
  }
  r.total = read_catalog(f.get(), "/avalanches/total");
  r.normal = read_catalog(f.get(), "/avalanches/normal");
  r.tangential = read_catalog(f.get(), "/avalanches/tangential");
  if (r.box_length <= 0)
    r.box_length = r.total.box_length;

  if (h5::exists(f.get(), "/spectrum/power")) {
    h5::Handle g = h5::open_group(f.get(), "/spectrum");
    r.spectrum.present = true;
    r.spectrum.omega = doubles_or_empty(g.get(), "omega");
    r.spectrum.power = doubles_or_empty(g.get(), "power");
    r.spectrum.segments = h5::attr_double(g.get(), "segments").value_or(0.0);
    r.spectrum.segment_length = h5::attr_double(g.get(), "segment_length").value_or(0.0);
    r.spectrum.sample_dt = h5::attr_double(g.get(), "sample_dt").value_or(0.0);
    if (r.spectrum.segments <= 0 || r.spectrum.omega.size() != r.spectrum.power.size())
      r.spectrum.present = false; // nothing averaged yet
  }
  r.snapshots = numbered_children(f.get(), "/snapshots");
  r.events = numbered_children(f.get(), "/events");
  if (h5::exists(f.get(), "/events/radius"))
    r.radius = doubles_or_empty(f.get(), "/events/radius");
  return r;
}

Snapshot read_snapshot(hid_t file, const std::string& name) {
  Snapshot s;
  h5::Handle g = h5::open_group(file, "/snapshots/" + name);
  s.strain = h5::attr_double(g.get(), "strain").value_or(0.0);
  s.step = h5::attr_double(g.get(), "step").value_or(0.0);
  s.time = h5::attr_double(g.get(), "time").value_or(0.0);
  s.box_length = h5::attr_double(g.get(), "box_length").value_or(0.0);
  s.box_offset = h5::attr_double(g.get(), "box_offset").value_or(0.0);
  s.x = doubles_or_empty(g.get(), "x");
  s.y = doubles_or_empty(g.get(), "y");
  s.vx = doubles_or_empty(g.get(), "vx");
  s.vy = doubles_or_empty(g.get(), "vy");
  s.omega = doubles_or_empty(g.get(), "omega");
  s.radius = doubles_or_empty(g.get(), "radius");
  s.species = ints_or_empty(g.get(), "species");
  const std::size_t n = s.x.size();
  if (s.y.size() != n || s.radius.size() != n)
    throw std::runtime_error("snapshot " + name + " of " + h5::file_name(file) +
                             ": x, y and radius differ in length");
  for (auto* v : {&s.vx, &s.vy, &s.omega})
    v->resize(n, 0.0); // mu = 0 runs may not need omega; zeros are the honest value
  s.species.resize(n, 0);
  if (h5::exists(g.get(), "contacts/i")) {
    s.has_contacts = true;
    s.ci = ints_or_empty(g.get(), "contacts/i");
    s.cj = ints_or_empty(g.get(), "contacts/j");
    s.fn = doubles_or_empty(g.get(), "contacts/fn");
    s.ft = doubles_or_empty(g.get(), "contacts/ft");
    s.sliding = ints_or_empty(g.get(), "contacts/sliding");
    const std::size_t m = s.ci.size();
    s.cj.resize(m, 0);
    s.fn.resize(m, 0.0);
    s.ft.resize(m, 0.0);
    s.sliding.resize(m, 0);
  }
  return s;
}

namespace {
EventFrame read_frame(hid_t event, const std::string& name, const std::string& what) {
  EventFrame fr;
  h5::Handle g = h5::open_group(event, name);
  fr.step = h5::read_attr_int(g.get(), "step");
  fr.strain = h5::read_attr_double(g.get(), "strain");
  fr.time = h5::read_attr_double(g.get(), "time");
  fr.box_offset = h5::read_attr_double(g.get(), "box_offset");
  for (auto [col, v] :
       {std::pair{"x", &fr.x}, {"y", &fr.y}, {"vx", &fr.vx}, {"vy", &fr.vy}, {"omega", &fr.omega}})
    *v = h5::read_dataset<double>(g.get(), col);
  fr.ci = h5::read_dataset<std::int64_t>(g.get(), "contacts/i");
  fr.cj = h5::read_dataset<std::int64_t>(g.get(), "contacts/j");
  fr.sliding = h5::read_dataset<std::int64_t>(g.get(), "contacts/sliding");
  const std::size_t n = fr.x.size(), m = fr.ci.size();
  for (const auto* v : {&fr.y, &fr.vx, &fr.vy, &fr.omega})
    if (v->size() != n)
      throw std::runtime_error(what + "/" + name + ": its particle columns differ in length");
  if (fr.cj.size() != m || fr.sliding.size() != m)
    throw std::runtime_error(what + "/" + name + ": its contact columns differ in length");
  return fr;
}
} // namespace

CapturedEvent read_event(hid_t file, const std::string& name) {
  const std::string what = "/events/" + name + " of " + h5::file_name(file);
  h5::Handle g = h5::open_group(file, "/events/" + name);
  CapturedEvent e;
  e.start_strain = h5::read_attr_double(g.get(), "start_strain");
  e.size = h5::read_attr_double(g.get(), "size");
  e.duration = h5::read_attr_double(g.get(), "duration");
  e.box_length = h5::read_attr_double(g.get(), "box_length");
  e.start = read_frame(g.get(), "start", what);
  e.end = read_frame(g.get(), "end", what);
  e.slid_i = h5::read_dataset<std::int64_t>(g.get(), "slid/i");
  e.slid_j = h5::read_dataset<std::int64_t>(g.get(), "slid/j");
  if (e.end.x.size() != e.start.x.size() || e.slid_j.size() != e.slid_i.size())
    throw std::runtime_error(what + ": its frames or slid pairs differ in length");
  return e;
}

} // namespace av
