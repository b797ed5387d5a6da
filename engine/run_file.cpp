#include "engine/run_file.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "avalanche/version.hpp"
#include "engine/checkpoint.hpp"
#include "engine/h5.hpp"

namespace av {

struct RunFile::Impl {
  h5::Handle file;
  h5::Handle series_group;
  struct Series {
    h5::Appendable<std::int64_t> step, contacts, sliding;
    h5::Appendable<double> strain, time, sigma, sigma_n, sigma_t, pressure, kinetic_energy;
  };
  Series series;
  bool has_series = false;
  std::vector<std::int64_t> b_step, b_contacts, b_sliding;
  std::vector<double> b_strain, b_time, b_sigma, b_sigma_n, b_sigma_t, b_pressure, b_ke;

  struct Events {
    h5::Handle group;
    h5::Appendable<double> start_strain, size, duration, max_drop_rate, interval;
    std::vector<AvalancheRecord> pending;
    std::int64_t count = 0;
  };
  std::array<Events, 3> events;
  bool has_events = false;
  double steady_from = 0;

  void ensure_series() {
    if (has_series)
      return;
    series_group = h5::create_group(file.get(), "series");
    const hid_t g = series_group.get();
    series.step = {g, "step", "1"};
    series.strain = {g, "strain", "1"};
    series.time = {g, "time", "t0"};
    series.sigma = {g, "sigma", "m/t0^2"};
    series.sigma_n = {g, "sigma_n", "m/t0^2"};
    series.sigma_t = {g, "sigma_t", "m/t0^2"};
    series.pressure = {g, "pressure", "m/t0^2"};
    series.contacts = {g, "contacts", "1"};
    series.sliding = {g, "sliding", "1"};
    series.kinetic_energy = {g, "kinetic_energy", "m d0^2/t0^2"};
    has_series = true;
  }
};

RunFile::RunFile(const std::string& path, bool overwrite)
    : impl_(std::make_unique<Impl>()), path_(path) {
  namespace fs = std::filesystem;
  if (fs::exists(path) && !overwrite)
    throw std::runtime_error(path + ": output file exists (pass --overwrite to replace it)");
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent))
    throw std::runtime_error(path + ": output directory " + parent.string() + " does not exist");
  H5E_BEGIN_TRY {
    impl_->file = h5::Handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                             H5Fclose, "create");
  }
  H5E_END_TRY;
}

RunFile::RunFile(const std::string& path, Reopen) : impl_(std::make_unique<Impl>()), path_(path) {
  if (!std::filesystem::exists(path))
    throw std::runtime_error(path + ": no such run file");
  H5E_BEGIN_TRY {
    impl_->file = h5::Handle(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose,
                             "open " + path + " for restart");
  }
  H5E_END_TRY;
}

RunFile::~RunFile() = default;

void RunFile::write_header(const SceneConfig& scene, const Derived& d) {
  const hid_t f = impl_->file.get();
  h5::write_attr(f, "format", std::string("avalanche-run"));
  h5::write_attr(f, "format_version", std::int64_t{1});
  h5::write_attr(f, "engine_version", std::string(engine_version));
  h5::write_attr(f, "complete", std::int64_t{0});
  h5::write_attr(f, "scene_toml", to_toml(scene));
  h5::write_attr(f, "units",
                 std::string("mass m=1, time t0=eta_n/k_n, length d0=mean diameter; "
                             "2D stress in m/t0^2"));
  for (const auto& [key, value] : scene_values(scene)) {
    const std::string name = std::string(key.section) + "." + key.key;
    std::visit(
        [&](const auto& v) {
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, bool>)
            h5::write_attr(f, name, std::int64_t{v ? 1 : 0});
          else
            h5::write_attr(f, name, v);
        },
        value);
  }
  h5::write_attr(f, "derived.box_length", d.box_length);
  h5::write_attr(f, "derived.k_n", d.k_n);
  h5::write_attr(f, "derived.eta_n", d.eta_n);
  h5::write_attr(f, "derived.k_t", d.k_t);
  h5::write_attr(f, "derived.eta_t", d.eta_t);
  h5::write_attr(f, "derived.d_small", d.d_small);
  h5::write_attr(f, "derived.d_large", d.d_large);
  h5::write_attr(f, "derived.collision_time", d.collision_time);
  H5Fflush(f, H5F_SCOPE_GLOBAL);
}

void RunFile::append_series(const Box& box, const Observables& o) {
  Impl& m = *impl_;
  m.b_step.push_back(box.step);
  m.b_strain.push_back(box.strain);
  m.b_time.push_back(box.time);
  m.b_sigma.push_back(o.sigma);
  m.b_sigma_n.push_back(o.sigma_n);
  m.b_sigma_t.push_back(o.sigma_t);
  m.b_pressure.push_back(o.pressure);
  m.b_contacts.push_back(o.contacts);
  m.b_sliding.push_back(o.sliding);
  m.b_ke.push_back(o.kinetic_energy);
}

void RunFile::set_avalanche_info(double steady_from, double strain_step, double dt,
                                 double box_length) {
  Impl& m = *impl_;
  if (m.has_events)
    return;
  h5::Handle top = h5::create_group(m.file.get(), "avalanches");
  static const char* observables[] = {"sigma", "sigma_n", "sigma_t"};
  for (int k = 0; k < 3; ++k) {
    auto& e = m.events[k];
    e.group = h5::create_group(top.get(), observable_groups[k]);
    const hid_t g = e.group.get();
    h5::write_attr(g, "observable", std::string(observables[k]));
    h5::write_attr(g, "steady_from", steady_from);
    h5::write_attr(g, "strain_step", strain_step);
    h5::write_attr(g, "dt", dt);
    h5::write_attr(g, "box_length", box_length);
    h5::write_attr(g, "steady_strain", 0.0);
    h5::write_attr(g, "count", std::int64_t{0});
    e.start_strain = {g, "start_strain", "1"};
    e.size = {g, "size", "m d0^2/t0^2"};
    e.duration = {g, "duration", "1"};
    e.max_drop_rate = {g, "max_drop_rate", "m/t0^3"};
    e.interval = {g, "interval", "1"};
  }
  m.steady_from = steady_from;
  m.has_events = true;
}

void RunFile::append_avalanches(Observable which, std::span<const AvalancheRecord> events) {
  auto& p = impl_->events[static_cast<int>(which)].pending;
  p.insert(p.end(), events.begin(), events.end());
}

void RunFile::write_snapshot(const World& w) {
  const hid_t f = impl_->file.get();
  h5::Handle top = h5::exists(f, "snapshots") ? h5::open_group(f, "snapshots")
                                              : h5::create_group(f, "snapshots");
  h5::Handle g = h5::create_group(top.get(), std::to_string(snapshot_count_));
  const Box& b = w.box;
  h5::write_attr(g.get(), "strain", b.strain);
  h5::write_attr(g.get(), "step", b.step);
  h5::write_attr(g.get(), "time", b.time);
  h5::write_attr(g.get(), "box_length", b.length);
  const double off = b.offset - std::floor(b.offset / b.length) * b.length;
  h5::write_attr(g.get(), "box_offset", off);
  const ParticleStore& p = w.particles;
  const std::size_t n = p.size();
  std::vector<double> x(n), y(n);
  Box wrapped = b;
  wrapped.offset = off;
  for (std::size_t k = 0; k < n; ++k) {
    x[k] = p.x[k];
    y[k] = p.y[k];
    wrapped.wrap(x[k], y[k]);
  }
  // Snapshots are in tag order, so particle k is the same disk in every snapshot.
  std::vector<std::size_t> order(n);
  for (std::size_t k = 0; k < n; ++k)
    order[p.tag[k]] = k;
  auto by_tag = [&](auto get) {
    std::vector<double> v(n);
    for (std::size_t t = 0; t < n; ++t)
      v[t] = get(order[t]);
    return v;
  };
  h5::write_dataset(g.get(), "x", by_tag([&](std::size_t k) { return x[k]; }), "d0");
  h5::write_dataset(g.get(), "y", by_tag([&](std::size_t k) { return y[k]; }), "d0");
  h5::write_dataset(g.get(), "vx", by_tag([&](std::size_t k) { return p.vx[k]; }), "d0/t0");
  h5::write_dataset(g.get(), "vy", by_tag([&](std::size_t k) { return p.vy[k]; }), "d0/t0");
  h5::write_dataset(g.get(), "omega", by_tag([&](std::size_t k) { return p.omega[k]; }), "1/t0");
  h5::write_dataset(g.get(), "radius", by_tag([&](std::size_t k) { return p.radius[k]; }), "d0");
  std::vector<std::int64_t> species(n);
  for (std::size_t t = 0; t < n; ++t)
    species[t] = p.species[order[t]];
  h5::write_dataset(g.get(), "species", species, "1");

  const ContactStore& c = w.contacts;
  std::vector<std::int64_t> ci, cj, sl;
  std::vector<double> fn, ft;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (!(c.overlap[k] > 0))
      continue;
    ci.push_back(p.tag[c.i[k]]);
    cj.push_back(p.tag[c.j[k]]);
    fn.push_back(c.fn[k]);
    ft.push_back(c.ft[k]);
    sl.push_back(c.sliding[k]);
  }
  h5::Handle cg = h5::create_group(g.get(), "contacts");
  h5::write_dataset(cg.get(), "i", ci, "1");
  h5::write_dataset(cg.get(), "j", cj, "1");
  h5::write_dataset(cg.get(), "fn", fn, "m d0/t0^2");
  h5::write_dataset(cg.get(), "ft", ft, "m d0/t0^2");
  h5::write_dataset(cg.get(), "sliding", sl, "1");
  ++snapshot_count_;
  H5Fflush(f, H5F_SCOPE_GLOBAL);
}

void RunFile::write_spectrum(std::span<const double> omega, std::span<const double> power,
                             std::int64_t segments, std::int64_t segment_length, double sample_dt) {
  const hid_t f = impl_->file.get();
  if (h5::exists(f, "spectrum"))
    H5Ldelete(f, "spectrum", H5P_DEFAULT);
  h5::Handle g = h5::create_group(f, "spectrum");
  h5::write_dataset(g.get(), "omega", omega, "1/t0");
  h5::write_dataset(g.get(), "power", power, "(m/t0^3)^2 t0^2");
  h5::write_attr(g.get(), "segments", segments);
  h5::write_attr(g.get(), "segment_length", segment_length);
  h5::write_attr(g.get(), "sample_dt", sample_dt);
  h5::write_attr(g.get(), "window", std::string("hann"));
  h5::write_attr(g.get(), "overlap", 0.5);
  H5Fflush(f, H5F_SCOPE_GLOBAL);
}

void RunFile::flush(double strain_now) {
  Impl& m = *impl_;
  if (!m.b_step.empty()) {
    m.ensure_series();
    m.series.step.append(m.b_step);
    m.series.strain.append(m.b_strain);
    m.series.time.append(m.b_time);
    m.series.sigma.append(m.b_sigma);
    m.series.sigma_n.append(m.b_sigma_n);
    m.series.sigma_t.append(m.b_sigma_t);
    m.series.pressure.append(m.b_pressure);
    m.series.contacts.append(m.b_contacts);
    m.series.sliding.append(m.b_sliding);
    m.series.kinetic_energy.append(m.b_ke);
    for (auto* v : {&m.b_step, &m.b_contacts, &m.b_sliding})
      v->clear();
    for (auto* v :
         {&m.b_strain, &m.b_time, &m.b_sigma, &m.b_sigma_n, &m.b_sigma_t, &m.b_pressure, &m.b_ke})
      v->clear();
  }
  if (m.has_events) {
    for (auto& e : m.events) {
      std::vector<double> col(e.pending.size());
      auto put = [&](h5::Appendable<double>& ds, double AvalancheRecord::*field) {
        for (std::size_t k = 0; k < e.pending.size(); ++k)
          col[k] = e.pending[k].*field;
        ds.append(col);
      };
      put(e.start_strain, &AvalancheRecord::start_strain);
      put(e.size, &AvalancheRecord::size);
      put(e.duration, &AvalancheRecord::duration);
      put(e.max_drop_rate, &AvalancheRecord::max_drop_rate);
      put(e.interval, &AvalancheRecord::interval);
      e.count += static_cast<std::int64_t>(e.pending.size());
      e.pending.clear();
      h5::write_attr(e.group.get(), "count", e.count);
      h5::write_attr(e.group.get(), "steady_strain", std::max(0.0, strain_now - m.steady_from));
    }
  }
  H5Fflush(m.file.get(), H5F_SCOPE_GLOBAL);
}

void RunFile::mark_complete(double strain_now) {
  flush(strain_now);
  h5::write_attr(impl_->file.get(), "complete", std::int64_t{1});
  H5Fflush(impl_->file.get(), H5F_SCOPE_GLOBAL);
}

} // namespace av

namespace av {

void RunFile::mark_failed(double strain_now, const std::string& cause) {
  flush(strain_now);
  h5::write_attr(impl_->file.get(), "failure", cause);
  H5Fflush(impl_->file.get(), H5F_SCOPE_GLOBAL);
}

void RunFile::label_last_snapshot(const std::string& label) {
  if (snapshot_count_ == 0)
    return;
  h5::Handle g =
      h5::open_group(impl_->file.get(), "snapshots/" + std::to_string(snapshot_count_ - 1));
  h5::write_attr(g.get(), "label", label);
  H5Fflush(impl_->file.get(), H5F_SCOPE_GLOBAL);
}

} // namespace av

namespace av {
namespace {

constexpr const char* checkpoint_name = "checkpoint";
constexpr const char* checkpoint_next = "checkpoint_new";
constexpr const char* series_names[] = {"step",    "strain",        "time",     "sigma",
                                        "sigma_n", "sigma_t",       "pressure", "contacts",
                                        "sliding", "kinetic_energy"};
constexpr const char* event_names[] = {"start_strain", "size", "duration", "max_drop_rate",
                                       "interval"};

std::string read_string_attr(hid_t obj, const std::string& name) {
  h5::Handle a(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose, "open attribute " + name);
  h5::Handle type(H5Aget_type(a.get()), H5Tclose, "attribute type " + name);
  if (H5Tis_variable_str(type.get()) > 0) {
    char* buf = nullptr;
    if (H5Aread(a.get(), type.get(), &buf) < 0)
      throw std::runtime_error("HDF5: read attribute " + name + " failed");
    std::string v = buf ? buf : "";
    H5free_memory(buf);
    return v;
  }
  std::string v(H5Tget_size(type.get()), '\0');
  if (H5Aread(a.get(), type.get(), v.data()) < 0)
    throw std::runtime_error("HDF5: read attribute " + name + " failed");
  return v.substr(0, v.find('\0'));
}

std::int64_t read_int_attr(hid_t obj, const std::string& name) {
  h5::Handle a(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose, "open attribute " + name);
  std::int64_t v = 0;
  if (H5Aread(a.get(), H5T_NATIVE_INT64, &v) < 0)
    throw std::runtime_error("HDF5: read attribute " + name + " failed");
  return v;
}

// Shrinks a 1-D dataset to `n` rows (data a killed run wrote after its checkpoint).
void truncate(hid_t parent, const std::string& name, std::int64_t n) {
  h5::Handle ds(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose, "open " + name);
  h5::Handle space(H5Dget_space(ds.get()), H5Sclose, "space " + name);
  hsize_t have = 0;
  H5Sget_simple_extent_dims(space.get(), &have, nullptr);
  const hsize_t want = static_cast<hsize_t>(n);
  if (want > have)
    throw std::runtime_error("run file: " + name + " holds " + std::to_string(have) +
                             " rows, fewer than its checkpoint recorded (" + std::to_string(n) +
                             ")");
  if (want < have && H5Dset_extent(ds.get(), &want) < 0)
    throw std::runtime_error("HDF5: truncate " + name + " failed");
}

} // namespace

std::string RunFile::scene_toml() const {
  return read_string_attr(impl_->file.get(), "scene_toml");
}

bool RunFile::has_checkpoint() const {
  const hid_t f = impl_->file.get();
  return checkpoint_complete(f, checkpoint_name) || checkpoint_complete(f, checkpoint_next);
}

std::int64_t RunFile::checkpoint_step() const {
  const hid_t f = impl_->file.get();
  h5::Handle g = h5::open_group(f, checkpoint_complete(f, checkpoint_name) ? checkpoint_name
                                                                           : checkpoint_next);
  return read_int_attr(g.get(), "box.step");
}

void RunFile::write_checkpoint(const World& w, CheckpointExtras& x) {
  Impl& m = *impl_;
  flush(w.box.strain);
  x.counts.series_rows = m.has_series ? static_cast<std::int64_t>(m.series.step.size()) : 0;
  for (int k = 0; k < 3; ++k)
    x.counts.avalanches[k] = m.events[k].count;
  x.counts.snapshots = snapshot_count_;
  const hid_t f = m.file.get();
  // New copy first, complete on disk, then the swap: a kill at any point leaves one usable.
  if (h5::exists(f, checkpoint_next))
    H5Ldelete(f, checkpoint_next, H5P_DEFAULT);
  av::write_checkpoint(f, checkpoint_next, w, x);
  H5Fflush(f, H5F_SCOPE_GLOBAL);
  if (h5::exists(f, checkpoint_name))
    H5Ldelete(f, checkpoint_name, H5P_DEFAULT);
  if (H5Lmove(f, checkpoint_next, f, checkpoint_name, H5P_DEFAULT, H5P_DEFAULT) < 0)
    throw std::runtime_error("HDF5: renaming the new checkpoint failed");
  H5Fflush(f, H5F_SCOPE_GLOBAL);
}

void RunFile::restore_checkpoint(World& w, CheckpointExtras& x) {
  Impl& m = *impl_;
  const hid_t f = m.file.get();
  const bool main_ok = checkpoint_complete(f, checkpoint_name);
  if (!main_ok && !checkpoint_complete(f, checkpoint_next))
    throw std::runtime_error(path_ + ": no checkpoint to restart from");
  read_checkpoint(f, main_ok ? checkpoint_name : checkpoint_next, w, x);
  if (!main_ok) { // killed between writing the new copy and the swap
    if (h5::exists(f, checkpoint_name))
      H5Ldelete(f, checkpoint_name, H5P_DEFAULT);
    H5Lmove(f, checkpoint_next, f, checkpoint_name, H5P_DEFAULT, H5P_DEFAULT);
  } else if (h5::exists(f, checkpoint_next)) {
    H5Ldelete(f, checkpoint_next, H5P_DEFAULT);
  }

  const FileCounts& c = x.counts;
  if (h5::exists(f, "series")) {
    m.series_group = h5::open_group(f, "series");
    const hid_t g = m.series_group.get();
    for (const char* name : series_names)
      truncate(g, name, c.series_rows);
    m.series.step = h5::Appendable<std::int64_t>::open(g, "step");
    m.series.strain = h5::Appendable<double>::open(g, "strain");
    m.series.time = h5::Appendable<double>::open(g, "time");
    m.series.sigma = h5::Appendable<double>::open(g, "sigma");
    m.series.sigma_n = h5::Appendable<double>::open(g, "sigma_n");
    m.series.sigma_t = h5::Appendable<double>::open(g, "sigma_t");
    m.series.pressure = h5::Appendable<double>::open(g, "pressure");
    m.series.contacts = h5::Appendable<std::int64_t>::open(g, "contacts");
    m.series.sliding = h5::Appendable<std::int64_t>::open(g, "sliding");
    m.series.kinetic_energy = h5::Appendable<double>::open(g, "kinetic_energy");
    m.has_series = true;
  } else if (c.series_rows > 0) {
    throw std::runtime_error(path_ + ": /series is missing but the checkpoint recorded rows");
  }
  if (h5::exists(f, "avalanches")) {
    h5::Handle top = h5::open_group(f, "avalanches");
    for (int k = 0; k < 3; ++k) {
      auto& e = m.events[k];
      e.group = h5::open_group(top.get(), observable_groups[k]);
      const hid_t g = e.group.get();
      for (const char* name : event_names)
        truncate(g, name, c.avalanches[k]);
      e.start_strain = h5::Appendable<double>::open(g, "start_strain");
      e.size = h5::Appendable<double>::open(g, "size");
      e.duration = h5::Appendable<double>::open(g, "duration");
      e.max_drop_rate = h5::Appendable<double>::open(g, "max_drop_rate");
      e.interval = h5::Appendable<double>::open(g, "interval");
      e.count = c.avalanches[k];
      e.pending.clear();
      h5::write_attr(g, "count", e.count);
    }
    h5::Handle total = h5::open_group(top.get(), observable_groups[0]);
    h5::Handle a(H5Aopen(total.get(), "steady_from", H5P_DEFAULT), H5Aclose, "steady_from");
    H5Aread(a.get(), H5T_NATIVE_DOUBLE, &m.steady_from);
    m.has_events = true;
  }
  // Snapshots the run wrote after the checkpoint (or its final one) are written again.
  if (h5::exists(f, "snapshots")) {
    h5::Handle top = h5::open_group(f, "snapshots");
    for (std::int64_t k = c.snapshots; h5::exists(top.get(), std::to_string(k)); ++k)
      H5Ldelete(top.get(), std::to_string(k).c_str(), H5P_DEFAULT);
  }
  snapshot_count_ = c.snapshots;

  h5::write_attr(f, "complete", std::int64_t{0});
  if (H5Aexists(f, "failure") > 0)
    H5Adelete(f, "failure");
  // Under `run.`, which analyze ignores when it pools runs into groups.
  const char* restarts = "run.restarts";
  const std::int64_t before = H5Aexists(f, restarts) > 0 ? read_int_attr(f, restarts) : 0;
  h5::write_attr(f, restarts, before + 1);
  H5Fflush(f, H5F_SCOPE_GLOBAL);
}

} // namespace av
