#include "engine/run_file.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <tuple>

#include "avalanche/version.hpp"
#include "engine/checkpoint.hpp"
#include "engine/h5.hpp"

namespace av {
namespace {

// What a burst may add besides its data: object headers, B-tree nodes, heaps, free-space
// bookkeeping. HDF5 allocates metadata in 2 kB blocks; a new object costs one or two.
constexpr std::uint64_t burst_slack = 256 * 1024;
constexpr std::uint64_t per_object = 8 * 1024;

// Storage per dataset (h5::Filters: every chunked dataset carries a Fletcher32 checksum;
// shuffle + deflate where it shrinks a dataset by 15% or more). Measured with
// avalanche-storage-bench on N = 8192, output.series_every = 1 (README "Resources"):
// compressed, the series columns take 0.02 (step, contacts) to 0.75 (kinetic_energy) of their
// bytes, 0.37 in all, for about 5500 instructions more per row (callgrind), well under 1% of a
// step at that size; snapshot positions, velocities and forces shrink by only 10-14% at 3-4
// times the write cost and stay uncompressed, their indices, species, radii and sliding flags
// shrink 5 to 80 times.
struct SeriesColumn {
  const char* name;
  const char* units;
};
constexpr SeriesColumn series_columns[] = {
    {"step", "1"},          {"strain", "1"},
    {"time", "t0"},         {"sigma", "m/t0^2"},
    {"sigma_n", "m/t0^2"},  {"sigma_t", "m/t0^2"},
    {"pressure", "m/t0^2"}, {"contacts", "1"},
    {"sliding", "1"},       {"kinetic_energy", "m d0^2/t0^2"}};
constexpr h5::Filters series_storage = h5::compressed;
constexpr std::size_t series_count = std::size(series_columns);
constexpr bool series_is_int(std::size_t k) {
  return k == 0 || k == 7 || k == 8; // step, contacts, sliding
}

// Catalogue columns (N = 8192, strain step 1e-5, 5400 events): duration and interval compress
// to 0.31-0.42 of their bytes, start_strain and max_drop_rate to 0.75-0.83, size only to
// 0.92-0.97 and stays uncompressed (the rule: compress what shrinks by 15% or more).
struct EventColumn {
  const char* name;
  const char* units;
  double AvalancheRecord::*field;
  h5::Filters storage;
};
constexpr EventColumn event_columns[] = {
    {"start_strain", "1", &AvalancheRecord::start_strain, h5::compressed},
    {"size", "m d0^2/t0^2", &AvalancheRecord::size, h5::checksummed},
    {"duration", "1", &AvalancheRecord::duration, h5::compressed},
    {"max_drop_rate", "m/t0^3", &AvalancheRecord::max_drop_rate, h5::compressed},
    {"interval", "1", &AvalancheRecord::interval, h5::compressed}};
constexpr std::size_t event_count = std::size(event_columns);
constexpr const char* observables[] = {"sigma", "sigma_n", "sigma_t"};

} // namespace

struct RunFile::Impl {
  h5::Handle file;
  h5::Handle series_group;
  // /series: the int64 columns (step, contacts, sliding) and the double ones, in file order.
  std::array<h5::Appendable<std::int64_t>, series_count> series_int;
  std::array<h5::Appendable<double>, series_count> series_real;
  bool has_series = false;
  std::array<std::vector<std::int64_t>, series_count> buf_int;
  std::array<std::vector<double>, series_count> buf_real;
  std::size_t buffered_rows = 0;

  struct Events {
    h5::Handle group;
    std::array<h5::Appendable<double>, event_count> columns;
    std::vector<AvalancheRecord> pending;
    std::int64_t count = 0;
  };
  std::array<Events, 3> events;
  bool has_events = false;  ///< /avalanches exists in the file
  bool want_events = false; ///< set_avalanche_info was called; created at the next burst
  double steady_from = 0, strain_step = 0, dt = 0, box_length = 0;

  bool has_data = false, damaged = false;
  std::int64_t checkpoint_step = -1;
  double checkpoint_strain = 0, flushed_strain = -1;
  std::int64_t overruns = 0;

  std::size_t series_length() const { return has_series ? series_int[0].size() : 0; }

  void ensure_series() {
    if (has_series)
      return;
    series_group = h5::create_group(file.get(), "series");
    for (std::size_t k = 0; k < series_count; ++k) {
      const auto& c = series_columns[k];
      if (series_is_int(k))
        series_int[k] = {series_group.get(), c.name, c.units,
                         h5::Appendable<std::int64_t>::default_chunk, series_storage};
      else
        series_real[k] = {series_group.get(), c.name, c.units,
                          h5::Appendable<double>::default_chunk, series_storage};
    }
    has_series = true;
  }

  void ensure_events() {
    if (has_events || !want_events)
      return;
    h5::Handle top = h5::create_group(file.get(), "avalanches");
    for (int k = 0; k < 3; ++k) {
      auto& e = events[k];
      e.group = h5::create_group(top.get(), observable_groups[k]);
      const hid_t g = e.group.get();
      h5::write_attr(g, "observable", std::string(observables[k]));
      h5::write_attr(g, "steady_from", steady_from);
      h5::write_attr(g, "strain_step", strain_step);
      h5::write_attr(g, "dt", dt);
      h5::write_attr(g, "box_length", box_length);
      h5::write_attr(g, "steady_strain", 0.0);
      h5::write_attr(g, "count", std::int64_t{0});
      for (std::size_t c = 0; c < event_count; ++c)
        e.columns[c] = {g, event_columns[c].name, event_columns[c].units,
                        h5::Appendable<double>::default_chunk, event_columns[c].storage};
    }
    has_events = true;
  }
};

// One write burst: reserve what it may add to the file, write, flush (which gives back the
// unused part of the reservation). A full disk stops it at the reservation, before any write.
template <class F>
void RunFile::burst(std::uint64_t bytes, const std::string& what, bool data, F&& body) {
  Impl& m = *impl_;
  if (m.damaged)
    throw h5::IoError("a write to " + path_ + " failed earlier; nothing more is written to it");
  const hid_t f = m.file.get();
  const std::uint64_t need = bytes + burst_slack;
  const std::uint64_t before = h5::file_size(f);
  h5::reserve(f, need, what);
  try {
    body();
    h5::flush(f);
  } catch (const h5::IoError&) {
    m.damaged = true;
    throw;
  }
  if (h5::file_size(f) > before + need)
    ++m.overruns;
  if (data)
    m.has_data = true;
}

RunFile::RunFile(const std::string& path, bool overwrite)
    : impl_(std::make_unique<Impl>()), path_(path) {
  namespace fs = std::filesystem;
  if (fs::exists(path) && !overwrite)
    throw std::runtime_error(path + ": output file exists (pass --overwrite to replace it)");
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent))
    throw std::runtime_error(path + ": output directory " + parent.string() + " does not exist");
  impl_->file = h5::create_file(path, overwrite);
}

RunFile::RunFile(const std::string& path, Reopen) : impl_(std::make_unique<Impl>()), path_(path) {
  if (!std::filesystem::exists(path))
    throw std::runtime_error(path + ": no such run file");
  impl_->file = h5::open_file(path, true);
  impl_->has_data = true; // it is a run's file: never discarded
}

RunFile::~RunFile() = default;

RunHeader RunFile::header() const {
  return read_header(impl_->file.get());
}

void RunFile::write_header(const SceneConfig& scene, const Derived& d) {
  const std::string toml = to_toml(scene);
  burst(64 * 1024 + 2 * toml.size(), "the header", false, [&] {
    const hid_t f = impl_->file.get();
    h5::write_attr(f, "format", std::string("avalanche-run"));
    h5::write_attr(f, "format_version", std::int64_t{2}); // 2: Fletcher32 on every chunked dataset
    h5::write_attr(f, "engine_version", std::string(engine_version));
    h5::write_attr(f, "complete", std::int64_t{0});
    h5::write_attr(f, "scene_toml", toml);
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
  });
}

void RunFile::append_series(const Box& box, const Observables& o) {
  Impl& m = *impl_;
  const double real[series_count] = {0,         box.strain, box.time, o.sigma, o.sigma_n,
                                     o.sigma_t, o.pressure, 0,        0,       o.kinetic_energy};
  const std::int64_t ints[series_count] = {box.step, 0, 0, 0, 0, 0, 0, o.contacts, o.sliding, 0};
  for (std::size_t k = 0; k < series_count; ++k) {
    if (series_is_int(k))
      m.buf_int[k].push_back(ints[k]);
    else
      m.buf_real[k].push_back(real[k]);
  }
  ++m.buffered_rows;
}

void RunFile::set_avalanche_info(double steady_from, double strain_step, double dt,
                                 double box_length) {
  Impl& m = *impl_;
  if (m.has_events || m.want_events)
    return;
  m.want_events = true;
  m.steady_from = steady_from;
  m.strain_step = strain_step;
  m.dt = dt;
  m.box_length = box_length;
}

void RunFile::append_avalanches(Observable which, std::span<const AvalancheRecord> events) {
  auto& p = impl_->events[static_cast<int>(which)].pending;
  p.insert(p.end(), events.begin(), events.end());
}

void RunFile::write_snapshot(const World& w) {
  const ParticleStore& p = w.particles;
  const ContactStore& c = w.contacts;
  const std::size_t n = p.size();
  const std::uint64_t bytes = n * (6 * sizeof(double) + sizeof(std::int64_t)) +
                              c.size() * (2 * sizeof(double) + 3 * sizeof(std::int64_t)) +
                              16 * per_object;
  burst(bytes, "snapshot " + std::to_string(snapshot_count_), true, [&] {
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
    // Few distinct values (indices of neighbours, species, radii, flags) compress; positions,
    // velocities and forces do not (see series_storage).
    auto put = [](hid_t parent, const char* name, const auto& v, const char* units,
                  h5::Filters storage = h5::checksummed) {
      using T = typename std::decay_t<decltype(v)>::value_type;
      h5::write_dataset<T>(parent, name, v, units, storage);
    };
    put(g.get(), "x", by_tag([&](std::size_t k) { return x[k]; }), "d0");
    put(g.get(), "y", by_tag([&](std::size_t k) { return y[k]; }), "d0");
    put(g.get(), "vx", by_tag([&](std::size_t k) { return p.vx[k]; }), "d0/t0");
    put(g.get(), "vy", by_tag([&](std::size_t k) { return p.vy[k]; }), "d0/t0");
    put(g.get(), "omega", by_tag([&](std::size_t k) { return p.omega[k]; }), "1/t0");
    put(g.get(), "radius", by_tag([&](std::size_t k) { return p.radius[k]; }), "d0",
        h5::compressed);
    std::vector<std::int64_t> species(n);
    for (std::size_t t = 0; t < n; ++t)
      species[t] = p.species[order[t]];
    put(g.get(), "species", species, "1", h5::compressed);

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
    put(cg.get(), "i", ci, "1", h5::compressed);
    put(cg.get(), "j", cj, "1", h5::compressed);
    put(cg.get(), "fn", fn, "m d0/t0^2");
    put(cg.get(), "ft", ft, "m d0/t0^2");
    put(cg.get(), "sliding", sl, "1", h5::compressed);
  });
  ++snapshot_count_;
}

std::uint64_t event_bytes(const CapturedEvent& e) {
  const auto frame = [](const EventFrame& f) {
    return f.x.size() * 5 * sizeof(double) + f.ci.size() * 3 * sizeof(std::int64_t);
  };
  return frame(e.start) + frame(e.end) + e.slid_i.size() * 2 * sizeof(std::int64_t);
}

void RunFile::write_event(const CapturedEvent& e, const World& w) {
  const std::size_t n = w.particles.size();
  const std::uint64_t bytes = event_bytes(e) + n * sizeof(double) + 24 * per_object;
  burst(bytes, "event " + std::to_string(event_count_), true, [&] {
    const hid_t f = impl_->file.get();
    h5::Handle top;
    if (h5::exists(f, "events")) {
      top = h5::open_group(f, "events");
    } else {
      top = h5::create_group(f, "events");
      std::vector<double> radius(n);
      for (std::size_t k = 0; k < n; ++k)
        radius[w.particles.tag[k]] = w.particles.radius[k];
      h5::write_dataset<double>(top.get(), "radius", radius, "d0", h5::compressed);
    }
    // The rule of the other datasets (compress what shrinks by 15% or more), measured on N = 512
    // events (quick.toml): positions, velocities and spins keep 0.95 of their bytes compressed
    // and stay uncompressed; the contact pairs shrink to 0.09-0.18, the sliding flags to 0.04.
    h5::Handle g = h5::create_group(top.get(), std::to_string(event_count_));
    h5::write_attr(g.get(), "start_strain", e.start_strain);
    h5::write_attr(g.get(), "size", e.size);
    h5::write_attr(g.get(), "duration", e.duration);
    h5::write_attr(g.get(), "box_length", e.box_length);
    const auto frame = [&](const char* name, const EventFrame& fr) {
      h5::Handle fg = h5::create_group(g.get(), name);
      h5::write_attr(fg.get(), "step", fr.step);
      h5::write_attr(fg.get(), "strain", fr.strain);
      h5::write_attr(fg.get(), "time", fr.time);
      h5::write_attr(fg.get(), "box_offset", fr.box_offset);
      for (auto [col, v, units] : {std::tuple{"x", &fr.x, "d0"},
                                   {"y", &fr.y, "d0"},
                                   {"vx", &fr.vx, "d0/t0"},
                                   {"vy", &fr.vy, "d0/t0"},
                                   {"omega", &fr.omega, "1/t0"}})
        h5::write_dataset<double>(fg.get(), col, *v, units, h5::checksummed);
      h5::Handle cg = h5::create_group(fg.get(), "contacts");
      h5::write_dataset<std::int64_t>(cg.get(), "i", fr.ci, "1", h5::compressed);
      h5::write_dataset<std::int64_t>(cg.get(), "j", fr.cj, "1", h5::compressed);
      h5::write_dataset<std::int64_t>(cg.get(), "sliding", fr.sliding, "1", h5::compressed);
    };
    frame("start", e.start);
    frame("end", e.end);
    h5::Handle sg = h5::create_group(g.get(), "slid");
    h5::write_dataset<std::int64_t>(sg.get(), "i", e.slid_i, "1", h5::compressed);
    h5::write_dataset<std::int64_t>(sg.get(), "j", e.slid_j, "1", h5::compressed);
    h5::write_attr(top.get(), "count", event_count_ + 1);
  });
  ++event_count_;
}

void RunFile::write_spectrum(std::span<const double> omega, std::span<const double> power,
                             std::int64_t segments, std::int64_t segment_length, double sample_dt) {
  const std::uint64_t bytes = (omega.size() + power.size()) * sizeof(double) + 4 * per_object;
  burst(bytes, "/spectrum", true, [&] {
    const hid_t f = impl_->file.get();
    if (h5::exists(f, "spectrum"))
      h5::remove(f, "spectrum");
    h5::Handle g = h5::create_group(f, "spectrum");
    h5::write_dataset<double>(g.get(), "omega", omega, "1/t0");
    h5::write_dataset<double>(g.get(), "power", power, "(m/t0^3)^2 t0^2");
    h5::write_attr(g.get(), "segments", segments);
    h5::write_attr(g.get(), "segment_length", segment_length);
    h5::write_attr(g.get(), "sample_dt", sample_dt);
    h5::write_attr(g.get(), "window", std::string("hann"));
    h5::write_attr(g.get(), "overlap", 0.5);
  });
}

std::uint64_t RunFile::buffered_bytes() const {
  const Impl& m = *impl_;
  std::uint64_t b = 0;
  const std::size_t rows = m.buffered_rows, have = m.series_length();
  if (rows > 0) {
    b += series_count * (h5::append_growth(have, rows, h5::Appendable<double>::default_chunk, 8,
                                           series_storage.compress) +
                         per_object);
    if (!m.has_series)
      b += per_object;
  }
  if (m.want_events && !m.has_events)
    b += 4 * per_object + 3 * event_count * per_object;
  for (const auto& e : m.events) {
    const std::size_t count = static_cast<std::size_t>(e.count);
    for (const EventColumn& c : event_columns)
      b += h5::append_growth(count, e.pending.size(), h5::Appendable<double>::default_chunk, 8,
                             c.storage.compress) +
           per_object;
  }
  return b;
}

void RunFile::write_buffered(double strain_now) {
  Impl& m = *impl_;
  if (m.buffered_rows > 0) {
    m.ensure_series();
    for (std::size_t k = 0; k < series_count; ++k) {
      if (series_is_int(k)) {
        m.series_int[k].append(m.buf_int[k]);
        m.buf_int[k].clear();
      } else {
        m.series_real[k].append(m.buf_real[k]);
        m.buf_real[k].clear();
      }
    }
    m.buffered_rows = 0;
  }
  m.ensure_events();
  if (m.has_events) {
    for (auto& e : m.events) {
      std::vector<double> col(e.pending.size());
      for (std::size_t c = 0; c < event_count; ++c) {
        for (std::size_t k = 0; k < e.pending.size(); ++k)
          col[k] = e.pending[k].*event_columns[c].field;
        e.columns[c].append(col);
      }
      e.count += static_cast<std::int64_t>(e.pending.size());
      e.pending.clear();
      h5::write_attr(e.group.get(), "count", e.count);
      h5::write_attr(e.group.get(), "steady_strain", std::max(0.0, strain_now - m.steady_from));
    }
  }
  m.flushed_strain = strain_now;
}

void RunFile::flush(double strain_now) {
  burst(buffered_bytes(), "/series and /avalanches", true, [&] { write_buffered(strain_now); });
}

void RunFile::mark_complete(double strain_now) {
  burst(buffered_bytes(), "the end of the run", true, [&] {
    write_buffered(strain_now);
    h5::write_attr(impl_->file.get(), "complete", std::int64_t{1});
  });
}

void RunFile::mark_failed(double strain_now, const std::string& cause) {
  burst(buffered_bytes() + cause.size(), "the failure record", true, [&] {
    write_buffered(strain_now);
    h5::write_attr(impl_->file.get(), "failure", cause);
  });
}

bool RunFile::try_mark_failed(const std::string& cause) noexcept {
  try {
    burst(cause.size(), "the failure record", false,
          [&] { h5::write_attr(impl_->file.get(), "failure", cause); });
    return true;
  } catch (...) {
    return false;
  }
}

void RunFile::label_last_snapshot(const std::string& label) {
  if (snapshot_count_ == 0)
    return;
  burst(label.size(), "a snapshot label", true, [&] {
    h5::Handle g =
        h5::open_group(impl_->file.get(), "snapshots/" + std::to_string(snapshot_count_ - 1));
    h5::write_attr(g.get(), "label", label);
  });
}

bool RunFile::has_data() const {
  return impl_->has_data;
}
bool RunFile::damaged() const {
  return impl_->damaged;
}
std::int64_t RunFile::last_checkpoint_step() const {
  return impl_->checkpoint_step;
}
double RunFile::last_checkpoint_strain() const {
  return impl_->checkpoint_strain;
}
double RunFile::last_flush_strain() const {
  return impl_->flushed_strain;
}
std::int64_t RunFile::reservation_overruns() const {
  return impl_->overruns;
}

void RunFile::close() {
  impl_->file.close();
}

void RunFile::discard() noexcept {
  impl_->file.reset();
  std::error_code ec;
  std::filesystem::remove(path_, ec);
}

// ---- checkpoint and restart --------------------------------------------------------------

bool RunFile::has_checkpoint() const {
  return !usable_checkpoint(impl_->file.get()).empty();
}

std::int64_t RunFile::checkpoint_step() const {
  h5::Handle g = h5::open_group(impl_->file.get(), usable_checkpoint(impl_->file.get()));
  return h5::read_attr_int(g.get(), "box.step");
}

void RunFile::write_checkpoint(const World& w, CheckpointExtras& x) {
  Impl& m = *impl_;
  const std::uint64_t bytes = buffered_bytes() + checkpoint_bytes(w, x) + 64 * per_object;
  burst(bytes, "the checkpoint", true, [&] {
    write_buffered(w.box.strain);
    x.counts.series_rows = static_cast<std::int64_t>(m.series_length());
    for (int k = 0; k < 3; ++k)
      x.counts.avalanches[k] = m.events[k].count;
    x.counts.snapshots = snapshot_count_;
    x.counts.events = event_count_;
    const hid_t f = m.file.get();
    // New copy first, complete on disk, then the swap: a kill at any point leaves one usable.
    if (h5::exists(f, checkpoint_next_group))
      h5::remove(f, checkpoint_next_group);
    av::write_checkpoint(f, checkpoint_next_group, w, x);
    h5::flush(f, false); // keep the rest of the reservation for the swap
    if (h5::exists(f, checkpoint_group))
      h5::remove(f, checkpoint_group);
    h5::move(f, checkpoint_next_group, checkpoint_group);
  });
  m.checkpoint_step = w.box.step;
  m.checkpoint_strain = w.box.strain;
}

void RunFile::restore_checkpoint(World& w, CheckpointExtras& x) {
  Impl& m = *impl_;
  const hid_t f = m.file.get();
  const std::string usable = usable_checkpoint(f);
  if (usable.empty())
    throw std::runtime_error(path_ + ": no checkpoint to restart from");
  const bool main_ok = usable == checkpoint_group;
  // Read (and verify) before anything in the file changes: a refusal leaves it as it was.
  read_checkpoint(f, usable, w, x);
  // The chunks the restart appends to (the last one it keeps of each series and catalogue
  // column): their checksums are checked here, so a damaged one is refused up front too.
  const auto keeps_intact = [&](const std::string& group, std::size_t keep) {
    if (keep == 0 || !h5::exists(f, group))
      return;
    h5::Handle g = h5::open_group(f, group);
    for (const std::string& path : h5::dataset_paths(g.get()))
      h5::read_through(f, path, keep - 1, keep);
  };
  keeps_intact("series", static_cast<std::size_t>(x.counts.series_rows));
  for (int k = 0; k < 3; ++k)
    keeps_intact(std::string("avalanches/") + observable_groups[k],
                 static_cast<std::size_t>(x.counts.avalanches[k]));

  burst(0, "the restart", true, [&] {
    if (!main_ok) { // killed between writing the new copy and the swap
      if (h5::exists(f, checkpoint_group))
        h5::remove(f, checkpoint_group);
      h5::move(f, checkpoint_next_group, checkpoint_group);
    } else if (h5::exists(f, checkpoint_next_group)) {
      h5::remove(f, checkpoint_next_group);
    }

    const FileCounts& c = x.counts;
    if (h5::exists(f, "series")) {
      m.series_group = h5::open_group(f, "series");
      const hid_t g = m.series_group.get();
      for (std::size_t k = 0; k < series_count; ++k) {
        const char* name = series_columns[k].name;
        h5::truncate_dataset(g, name, static_cast<std::size_t>(c.series_rows));
        if (series_is_int(k))
          m.series_int[k] = h5::Appendable<std::int64_t>::open(g, name);
        else
          m.series_real[k] = h5::Appendable<double>::open(g, name);
      }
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
        for (std::size_t col = 0; col < event_count; ++col) {
          const char* name = event_columns[col].name;
          h5::truncate_dataset(g, name, static_cast<std::size_t>(c.avalanches[k]));
          e.columns[col] = h5::Appendable<double>::open(g, name);
        }
        e.count = c.avalanches[k];
        e.pending.clear();
        h5::write_attr(g, "count", e.count);
      }
      h5::Handle total = h5::open_group(top.get(), observable_groups[0]);
      m.steady_from = h5::read_attr_double(total.get(), "steady_from");
      m.has_events = m.want_events = true;
    }
    // Snapshots the run wrote after the checkpoint (or its final one) are written again.
    if (h5::exists(f, "snapshots")) {
      h5::Handle top = h5::open_group(f, "snapshots");
      for (std::int64_t k = c.snapshots; h5::exists(top.get(), std::to_string(k)); ++k)
        h5::remove(top.get(), std::to_string(k));
    }
    snapshot_count_ = c.snapshots;
    // Captured events after the checkpoint are captured again (one in progress at the
    // checkpoint is not: its start frame is not part of the checkpoint).
    if (h5::exists(f, "events")) {
      h5::Handle top = h5::open_group(f, "events");
      for (std::int64_t k = c.events; h5::exists(top.get(), std::to_string(k)); ++k)
        h5::remove(top.get(), std::to_string(k));
      h5::write_attr(top.get(), "count", c.events);
    }
    event_count_ = c.events;

    h5::write_attr(f, "complete", std::int64_t{0});
    if (h5::has_attr(f, "failure"))
      h5::delete_attr(f, "failure");
    // Under `run.`, which analyze ignores when it pools runs into groups.
    const char* restarts = "run.restarts";
    h5::write_attr(f, restarts, h5::attr_int(f, restarts).value_or(0) + 1);
  });
  m.checkpoint_step = w.box.step;
  m.checkpoint_strain = w.box.strain;
  m.flushed_strain = w.box.strain;
}

} // namespace av
