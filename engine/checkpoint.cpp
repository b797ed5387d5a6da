#include "engine/checkpoint.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "engine/h5.hpp"

namespace av {
namespace {

// ---- the column and field lists: the single place that says what a checkpoint holds ----------
// A store that gains a column must appear here too; the static_asserts below count the members
// of each struct (aggregate_fields), so the lists cannot silently fall behind.

template <class P, class F> void particle_columns(P& p, F&& f) {
  f("x", p.x);
  f("y", p.y);
  f("vx", p.vx);
  f("vy", p.vy);
  f("omega", p.omega);
  f("fx", p.fx);
  f("fy", p.fy);
  f("torque", p.torque); // velocity Verlet's first half reads them
  f("radius", p.radius);
  f("inv_mass", p.inv_mass);
  f("inv_inertia", p.inv_inertia);
  f("species", p.species);
  f("tag", p.tag);
}
static_assert(aggregate_fields<ParticleStore>() == 13,
              "ParticleStore changed: update particle_columns() in engine/checkpoint.cpp");

/// The incidence's two offset arrays as a checkpoint stores them: one dataset `first`, slot_first
/// then incident_first (2n + 2 entries, none without a pair list), the layout from when they were
/// one column, so checkpoints written before and after the split read both ways. put(), get()
/// and bytes_of_vector() join and split them.
template <class Col> struct JoinedOffsets {
  Col& slot_first;
  Col& incident_first;
};

/// The pair images as a checkpoint stores them: shift_x = image_x L and shift_y = image_y, as
/// doubles (d0), the layout from before the images were bytes, so checkpoints written before
/// and after read both ways. put(), get() and bytes_of_vector() convert; a stored shift that is
/// not a whole number of `scale` is refused as damage.
template <class Col> struct ImageShifts {
  Col& image;
  double scale; ///< L for x, 1 for y
};

// Every column, geometry included: neighbor_rebuild reads the previous step's overlap to decide
// which histories to carry, and the health check and stress read geometry and forces. `length`
// is the box's (the images are stored in d0).
template <class C, class F> void contact_columns(C& c, double length, F&& f) {
  f("i", c.i);
  f("j", c.j);
  f("shift_x", ImageShifts<std::remove_reference_t<decltype((c.image_x))>>{c.image_x, length});
  f("shift_y", ImageShifts<std::remove_reference_t<decltype((c.image_y))>>{c.image_y, 1.0});
  f("nx", c.nx);
  f("ny", c.ny);
  f("overlap", c.overlap);
  f("dist", c.dist);
  f("vn", c.vn);
  f("vt", c.vt);
  f("xi_t", c.xi_t);
  f("fn", c.fn);
  f("ft", c.ft);
  f("sliding", c.sliding);
  JoinedOffsets<std::remove_reference_t<decltype((c.slot_first))>> first{c.slot_first,
                                                                         c.incident_first};
  f("first", first);
  f("incident", c.incident);
  // pair_force and records: the contact pass's outputs for the gather and its scratch, rewritten
  // by every pass, are not state.
}
static_assert(aggregate_fields<ContactStore>() == 19,
              "ContactStore changed: update contact_columns() in engine/checkpoint.cpp");

template <class B, class F> void box_fields(B& b, F&& f) {
  f("length", b.length);
  f("offset", b.offset);
  f("strain", b.strain);
  f("time", b.time);
  f("step", b.step);
  f("shear_rate", b.shear_rate);
}
static_assert(aggregate_fields<Box>() == 6, "Box changed: update box_fields()");

template <class O, class F> void observable_fields(O& o, F&& f) {
  f("sxx", o.sxx);
  f("sxy", o.sxy);
  f("syx", o.syx);
  f("syy", o.syy);
  f("sigma", o.sigma);
  f("sigma_n", o.sigma_n);
  f("sigma_t", o.sigma_t);
  f("pressure", o.pressure);
  f("contacts", o.contacts);
  f("sliding", o.sliding);
  f("kinetic_energy", o.kinetic_energy);
  f("at_step", o.at_step);
}
static_assert(aggregate_fields<Observables>() == 12,
              "Observables changed: update observable_fields()");

template <class N, class F> void neighbor_fields(N& n, F&& f) {
  f("strain_ref", n.strain_ref);
  f("offset_ref", n.offset_ref);
  f("range", n.range);
  f("skin", n.skin);
  f("rebuilds", n.rebuilds);
}

// x_ref, y_ref (datasets), the five below, valid and reorder (booleans, stored as 0/1).
static_assert(aggregate_fields<NeighborState>() == 9,
              "NeighborState changed: update neighbor_fields() and the booleans");

template <class T, class F> void tracker_fields(T& t, F&& f) {
  f("have_prev", t.have_prev);
  f("in_drop", t.in_drop);
  f("had_drop", t.had_drop);
  f("prev_value", t.prev_value);
  f("prev_strain", t.prev_strain);
  f("start_strain", t.start_strain);
  f("start_value", t.start_value);
  f("max_rate", t.max_rate);
  f("interval", t.interval);
  f("load_start", t.load_start);
  f("drop_steps", t.drop_steps);
}

constexpr const char* tracker_groups[] = {"total", "normal", "tangential"};
// 1: no checksums (read without verification); 2: CRC-32 of every dataset and attribute set.
constexpr std::int64_t checkpoint_format = 2;

// ---- HDF5 plumbing, with checksums --------------------------------------------------------
// Every dataset carries `crc32`, the CRC-32 of its little-endian bytes; every group carries
// `crc32_attributes` over its other attributes (engine/h5.hpp attributes_crc). A restart
// verifies both before it uses a value, so a flipped byte is refused, not continued from.

constexpr const char* crc_attr = "crc32";
constexpr const char* group_crc_attr = "crc32_attributes";
constexpr const char* unsealed[] = {group_crc_attr, "complete"};

/// How a checkpoint is read: whether checksums are there to verify, whether to keep the data.
struct ReadMode {
  bool verify = true;
  bool keep = true; ///< false: verify only, freeing each column once checked
};

[[noreturn]] void damaged(hid_t g, const std::string& what, std::uint32_t stored,
                          std::uint32_t found) {
  char hex[48];
  std::snprintf(hex, sizeof hex, "stored %08x, read %08x", stored, found);
  throw h5::IoError("checkpoint damaged: " + what + " of " + h5::object_path(g) + " in " +
                    h5::file_name(g) + " fails its CRC-32 check (" + hex +
                    "); refusing to continue from it");
}

template <class V> std::uint32_t crc_of(const V& v) {
  return h5::crc32(v.data(), v.size() * sizeof(typename V::value_type));
}

template <class V> void put(hid_t g, const char* name, const V& v) {
  using T = typename V::value_type;
  // Contiguous, as before the run file's Fletcher32 filters: the CRC-32 below is its check.
  h5::Handle ds =
      h5::write_dataset<T>(g, name, std::span<const T>(v.data(), v.size()), "", h5::unfiltered);
  h5::write_attr(ds.get(), crc_attr, static_cast<std::int64_t>(crc_of(v)));
}

template <class V> void get(hid_t g, const char* name, V& v, ReadMode mode) {
  using T = typename V::value_type;
  v.resize(h5::dataset_length(g, name));
  h5::read_dataset_into<T>(g, name, std::span<T>(v.data(), v.size()));
  if (mode.verify) {
    h5::Handle ds = h5::open_dataset(g, name);
    const auto stored = h5::attr_int(ds.get(), crc_attr);
    if (!stored)
      throw h5::IoError("checkpoint damaged: dataset " + std::string(name) + " of " +
                        h5::object_path(g) + " in " + h5::file_name(g) + " has no checksum");
    if (static_cast<std::uint32_t>(*stored) != crc_of(v))
      damaged(g, std::string("dataset ") + name, static_cast<std::uint32_t>(*stored), crc_of(v));
  }
  if (!mode.keep)
    V().swap(v);
}

template <class Col> void put(hid_t g, const char* name, const JoinedOffsets<Col>& o) {
  Column<std::uint32_t> joined(o.slot_first.begin(), o.slot_first.end());
  joined.insert(joined.end(), o.incident_first.begin(), o.incident_first.end());
  put(g, name, joined);
}

template <class Col> void get(hid_t g, const char* name, JoinedOffsets<Col>& o, ReadMode mode) {
  Column<std::uint32_t> joined;
  get(g, name, joined, mode);
  if (joined.size() % 2 != 0)
    throw h5::IoError("checkpoint damaged: dataset " + std::string(name) + " of " +
                      h5::object_path(g) + " in " + h5::file_name(g) + " has " +
                      std::to_string(joined.size()) +
                      " entries, not two offset arrays of equal length");
  const auto half = joined.begin() + static_cast<std::ptrdiff_t>(joined.size() / 2);
  o.slot_first.assign(joined.begin(), half);
  o.incident_first.assign(half, joined.end());
}

template <class Col> void put(hid_t g, const char* name, const ImageShifts<Col>& s) {
  Column<double> shift(s.image.size());
  for (std::size_t k = 0; k < shift.size(); ++k)
    shift[k] = static_cast<double>(s.image[k]) * s.scale;
  put(g, name, shift);
}

template <class Col> void get(hid_t g, const char* name, ImageShifts<Col>& s, ReadMode mode) {
  Column<double> shift;
  get(g, name, shift, mode);
  if (!mode.keep) // verified, and freed
    return;
  s.image.resize(shift.size());
  for (std::size_t k = 0; k < shift.size(); ++k) {
    const double q = shift[k] / s.scale;
    if (!(std::nearbyint(q) == q && std::abs(q) <= 127))
      throw h5::IoError("checkpoint damaged: dataset " + std::string(name) + " of " +
                        h5::object_path(g) + " in " + h5::file_name(g) + " holds " +
                        std::to_string(shift[k]) + " at " + std::to_string(k) +
                        ", not a whole number of box images");
    s.image[k] = static_cast<std::int8_t>(q);
  }
}

/// Seals a group's attributes (call once they are all written).
void seal(hid_t g) {
  h5::write_attr(g, group_crc_attr, static_cast<std::int64_t>(h5::attributes_crc(g, unsealed)));
}

/// Checks a group's attributes against their seal before any is used.
void verify_seal(hid_t g, ReadMode mode) {
  if (!mode.verify)
    return;
  const auto stored = h5::attr_int(g, group_crc_attr);
  const std::uint32_t found = h5::attributes_crc(g, unsealed);
  if (!stored)
    throw h5::IoError("checkpoint damaged: " + h5::object_path(g) + " in " + h5::file_name(g) +
                      " has no attribute checksum");
  if (static_cast<std::uint32_t>(*stored) != found)
    damaged(g, "the attributes", static_cast<std::uint32_t>(*stored), found);
}

template <class T> void put_attr(hid_t g, const std::string& name, T v) {
  if constexpr (std::is_same_v<T, double>)
    h5::write_attr(g, name, v);
  else
    h5::write_attr(g, name, static_cast<std::int64_t>(v));
}

template <class T> void get_attr(hid_t g, const std::string& name, T& v) {
  if constexpr (std::is_same_v<T, double>)
    v = h5::read_attr_double(g, name);
  else
    v = static_cast<T>(h5::read_attr_int(g, name));
}

void put_particles(hid_t g, const ParticleStore& p) {
  particle_columns(p, [&](const char* n, const auto& col) { put(g, n, col); });
}
void get_particles(hid_t g, ParticleStore& p, ReadMode m) {
  particle_columns(p, [&](const char* n, auto& col) { get(g, n, col, m); });
}
void put_box(hid_t g, const Box& b) {
  box_fields(b, [&](const char* n, auto v) { put_attr(g, std::string("box.") + n, v); });
}
void get_box(hid_t g, Box& b) {
  box_fields(b, [&](const char* n, auto& v) { get_attr(g, std::string("box.") + n, v); });
}

constexpr std::pair<const char*, double AvalancheRecord::*> event_columns[] = {
    {"pending_start_strain", &AvalancheRecord::start_strain},
    {"pending_size", &AvalancheRecord::size},
    {"pending_duration", &AvalancheRecord::duration},
    {"pending_max_drop_rate", &AvalancheRecord::max_drop_rate},
    {"pending_interval", &AvalancheRecord::interval}};

void put_events(hid_t g, const std::vector<AvalancheRecord>& ev) {
  std::vector<double> col(ev.size());
  for (const auto& [name, field] : event_columns) {
    for (std::size_t k = 0; k < ev.size(); ++k)
      col[k] = ev[k].*field;
    put(g, name, col);
  }
}
void get_events(hid_t g, std::vector<AvalancheRecord>& ev, ReadMode m) {
  std::vector<double> col;
  for (const auto& [name, field] : event_columns) {
    get(g, name, col, {m.verify, true});
    ev.resize(col.size());
    for (std::size_t k = 0; k < col.size(); ++k)
      ev[k].*field = col[k];
  }
  if (!m.keep)
    std::vector<AvalancheRecord>().swap(ev);
}

template <class V> std::uint64_t bytes_of_vector(const V& v) {
  return v.size() * sizeof(typename V::value_type);
}
template <class Col> std::uint64_t bytes_of_vector(const JoinedOffsets<Col>& o) {
  return bytes_of_vector(o.slot_first) + bytes_of_vector(o.incident_first);
}
template <class Col> std::uint64_t bytes_of_vector(const ImageShifts<Col>& s) {
  return s.image.size() * sizeof(double);
}

void read(hid_t parent, const std::string& name, World& w, CheckpointExtras& x, bool keep) {
  if (!checkpoint_complete(parent, name))
    throw std::runtime_error("no complete checkpoint at /" + name + " in " + h5::file_name(parent));
  h5::Handle g = h5::open_group(parent, name);
  const hid_t c = g.get();
  std::int64_t version = 0;
  get_attr(c, "format_version", version);
  if (version != 1 && version != checkpoint_format)
    throw std::runtime_error("checkpoint format " + std::to_string(version) + " of " +
                             h5::file_name(parent) + " is not one this engine reads (1, " +
                             std::to_string(checkpoint_format) + ")");
  const ReadMode m{version >= 2, keep};
  verify_seal(c, m);
  get_attr(c, "dt", w.dt);
  get_attr(c, "strain_step", w.strain_step);
  get_box(c, w.box);
  observable_fields(w.obs,
                    [&](const char* n, auto& v) { get_attr(c, std::string("obs.") + n, v); });
  neighbor_fields(w.neighbor,
                  [&](const char* n, auto& v) { get_attr(c, std::string("neighbor.") + n, v); });
  std::int64_t valid = 0, reorder = 0;
  get_attr(c, "neighbor.valid", valid);
  get_attr(c, "neighbor.reorder", reorder);
  w.neighbor.valid = valid != 0;
  w.neighbor.reorder = reorder != 0;
  get_attr(c, "next_snapshot_strain", x.next_snapshot_strain);
  get_attr(c, "file.series_rows", x.counts.series_rows);
  for (int k = 0; k < 3; ++k)
    get_attr(c, std::string("file.avalanches_") + tracker_groups[k], x.counts.avalanches[k]);
  get_attr(c, "file.snapshots", x.counts.snapshots);
  x.counts.events = h5::attr_int(c, "file.events").value_or(0); // absent before event capture

  {
    h5::Handle pg = h5::open_group(c, "particles");
    get_particles(pg.get(), w.particles, m);
    h5::Handle cg = h5::open_group(c, "contacts");
    contact_columns(w.contacts, w.box.length,
                    [&](const char* n, auto&& col) { get(cg.get(), n, col, m); });
    h5::Handle ng = h5::open_group(c, "neighbor");
    get(ng.get(), "x_ref", w.neighbor.x_ref, m);
    get(ng.get(), "y_ref", w.neighbor.y_ref, m);
  }
  x.trackers.reset();
  if (h5::exists(c, "trackers")) {
    h5::Handle tg = h5::open_group(c, "trackers");
    x.trackers.emplace();
    for (int k = 0; k < 3; ++k) {
      h5::Handle one = h5::open_group(tg.get(), tracker_groups[k]);
      verify_seal(one.get(), m);
      TrackerData& t = (*x.trackers)[k];
      tracker_fields(t, [&](const char* n, auto& v) { get_attr(one.get(), n, v); });
      get_events(one.get(), t.pending, m);
    }
  }
  x.spectrum.reset();
  if (h5::exists(c, "spectrum")) {
    h5::Handle sg = h5::open_group(c, "spectrum");
    verify_seal(sg.get(), m);
    SpectrumData& s = x.spectrum.emplace();
    get(sg.get(), "partial", s.partial, m);
    get(sg.get(), "power_sum", s.power_sum, m);
    get_attr(sg.get(), "segments", s.segments);
    get_attr(sg.get(), "pushed", s.pushed);
    get_attr(sg.get(), "prev_sigma", s.prev_sigma);
    get_attr(sg.get(), "have_prev", s.have_prev);
  }
  x.has_last_good = h5::exists(c, "last_good");
  if (x.has_last_good) {
    h5::Handle lg = h5::open_group(c, "last_good");
    verify_seal(lg.get(), m);
    get_particles(lg.get(), x.last_good_particles, m);
    get_box(lg.get(), x.last_good_box);
  }
}

} // namespace

void write_checkpoint(hid_t parent, const std::string& name, const World& w,
                      const CheckpointExtras& x) {
  h5::Handle g = h5::create_group(parent, name);
  const hid_t c = g.get();
  h5::write_attr(c, "format_version", checkpoint_format);
  h5::write_attr(c, "rng",
                 std::string("none: only the packing draws random numbers "
                             "(std::mt19937_64 seeded by particles.seed)"));
  h5::write_attr(c, "dt", w.dt);
  h5::write_attr(c, "strain_step", w.strain_step);
  put_box(c, w.box);
  observable_fields(w.obs, [&](const char* n, auto v) { put_attr(c, std::string("obs.") + n, v); });
  neighbor_fields(w.neighbor,
                  [&](const char* n, auto v) { put_attr(c, std::string("neighbor.") + n, v); });
  h5::write_attr(c, "neighbor.valid", std::int64_t{w.neighbor.valid ? 1 : 0});
  h5::write_attr(c, "neighbor.reorder", std::int64_t{w.neighbor.reorder ? 1 : 0});
  h5::write_attr(c, "next_snapshot_strain", x.next_snapshot_strain);
  h5::write_attr(c, "file.series_rows", x.counts.series_rows);
  for (int k = 0; k < 3; ++k)
    h5::write_attr(c, std::string("file.avalanches_") + tracker_groups[k], x.counts.avalanches[k]);
  h5::write_attr(c, "file.snapshots", x.counts.snapshots);
  if (x.counts.events > 0) // absent = 0: a run without captures writes what it did before them
    h5::write_attr(c, "file.events", x.counts.events);

  {
    h5::Handle pg = h5::create_group(c, "particles");
    put_particles(pg.get(), w.particles);
    h5::Handle cg = h5::create_group(c, "contacts");
    contact_columns(w.contacts, w.box.length,
                    [&](const char* n, const auto& col) { put(cg.get(), n, col); });
    h5::Handle ng = h5::create_group(c, "neighbor");
    put(ng.get(), "x_ref", w.neighbor.x_ref);
    put(ng.get(), "y_ref", w.neighbor.y_ref);
  }
  if (x.trackers) {
    h5::Handle tg = h5::create_group(c, "trackers");
    for (int k = 0; k < 3; ++k) {
      h5::Handle one = h5::create_group(tg.get(), tracker_groups[k]);
      const TrackerData& t = (*x.trackers)[k];
      tracker_fields(t, [&](const char* n, auto v) { put_attr(one.get(), n, v); });
      put_events(one.get(), t.pending);
      seal(one.get());
    }
  }
  if (x.spectrum) {
    h5::Handle sg = h5::create_group(c, "spectrum");
    put(sg.get(), "partial", x.spectrum->partial);
    put(sg.get(), "power_sum", x.spectrum->power_sum);
    h5::write_attr(sg.get(), "segments", x.spectrum->segments);
    h5::write_attr(sg.get(), "pushed", x.spectrum->pushed);
    h5::write_attr(sg.get(), "prev_sigma", x.spectrum->prev_sigma);
    h5::write_attr(sg.get(), "have_prev", x.spectrum->have_prev);
    seal(sg.get());
  }
  if (x.has_last_good) {
    h5::Handle lg = h5::create_group(c, "last_good");
    put_particles(lg.get(), x.last_good_particles);
    put_box(lg.get(), x.last_good_box);
    seal(lg.get());
  }
  seal(c);
  h5::write_attr(c, "complete", std::int64_t{1}); // last: marks the checkpoint usable
}

std::uint64_t checkpoint_bytes(const World& w, const CheckpointExtras& x) {
  std::uint64_t b = 0;
  particle_columns(w.particles, [&](const char*, const auto& col) { b += bytes_of_vector(col); });
  contact_columns(w.contacts, w.box.length,
                  [&](const char*, const auto& col) { b += bytes_of_vector(col); });
  b += bytes_of_vector(w.neighbor.x_ref) + bytes_of_vector(w.neighbor.y_ref);
  if (x.has_last_good)
    particle_columns(x.last_good_particles,
                     [&](const char*, const auto& col) { b += bytes_of_vector(col); });
  if (x.trackers)
    for (const TrackerData& t : *x.trackers)
      b += t.pending.size() * std::size(event_columns) * sizeof(double);
  if (x.spectrum)
    b += bytes_of_vector(x.spectrum->partial) + bytes_of_vector(x.spectrum->power_sum);
  return b;
}

bool checkpoint_complete(hid_t parent, const std::string& name) {
  if (!h5::exists(parent, name))
    return false;
  h5::Handle g = h5::open_group(parent, name);
  return h5::attr_int(g.get(), "complete").value_or(0) == 1;
}

std::string usable_checkpoint(hid_t file) {
  if (checkpoint_complete(file, checkpoint_group))
    return checkpoint_group;
  if (checkpoint_complete(file, checkpoint_next_group))
    return checkpoint_next_group;
  return {};
}

void read_checkpoint(hid_t parent, const std::string& name, World& w, CheckpointExtras& x) {
  read(parent, name, w, x, true);
}

void verify_checkpoint(hid_t parent, const std::string& name) {
  World scratch;
  CheckpointExtras x;
  read(parent, name, scratch, x, false);
}

} // namespace av
