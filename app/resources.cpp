#include "app/resources.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>

#include <sys/resource.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include "engine/checkpoint.hpp"
#include "engine/h5.hpp"
#include "engine/world.hpp"
#include "kernels/contact_kernels.hpp"

namespace av::app {
namespace {

// ---- memory ------------------------------------------------------------------------------
// Bytes per disk and per candidate pair of the stores (engine/stores.hpp). The static_asserts
// trip when a store gains a column, so the estimate is updated with it.
static_assert(aggregate_fields<ParticleStore>() == 13, "ParticleStore changed: update below");
constexpr double particle_row = 11 * sizeof(double) + sizeof(std::uint8_t) + sizeof(std::uint32_t);
static_assert(aggregate_fields<ContactStore>() == 19, "ContactStore changed: update below");
// i, j; image_x, image_y (a byte each); overlap, xi_t, fn, ft, and either the pair_force record
// (4 doubles, the plan's pipeline) or nx, ny, dist, vn, vt (a variant law's); sliding; one
// `incident` entry. Capacity grows by a 32nd beyond the size (ContactStore::resize).
constexpr double pair_row = (2 * sizeof(std::uint32_t) + 2 * sizeof(std::int8_t) +
                             9 * sizeof(double) + sizeof(std::uint8_t) + sizeof(std::uint32_t)) *
                            (1.0 + 1.0 / 32);
// Per disk: x_ref, y_ref, a slot_first and an incident_first entry (what a checkpoint holds),
// and the contact pass's record (kern::record::stride doubles, rewritten every step).
constexpr double reference_row = 2 * sizeof(double) + 2 * sizeof(std::uint32_t);
constexpr double neighbor_row = reference_row + kern::record::stride * sizeof(double);
// The rebuild's transients: the old pairs with their histories and the new pair lists (about
// 48 bytes per pair), and the cell list (16 per disk).
constexpr double rebuild_pair = 48, rebuild_particle = 16;
// Libraries, HDF5 chunk caches, thread stacks: what a run of N = 64 holds (measured ~20 MB).
constexpr double fixed_bytes = 64e6;
// Candidate pairs in a dense packing exceed the ideal-gas count (pairs at contact are more
// likely than at random): the factor measured at phi = 0.9 is about 1.1.
constexpr double pair_correlation = 1.15;

// Candidate pairs per disk: a pair is listed when closer than r_i + r_j + skin; with number
// density rho = N / L^2 and the 50:50 mixture, pairs/N = rho pi <(r_i + r_j + skin)^2> / 2.
double pairs_per_particle(const SceneConfig& s, const Derived& d) {
  const double rho = static_cast<double>(s.particles.n) / (d.box_length * d.box_length);
  const double rs = d.d_small / 2, rl = d.d_large / 2, skin = s.neighbor.skin;
  auto sq = [](double x) { return x * x; };
  const double mean_cut2 =
      0.25 * sq(2 * rs + skin) + 0.5 * sq(rs + rl + skin) + 0.25 * sq(2 * rl + skin);
  return pair_correlation * rho * std::numbers::pi * mean_cut2 / 2;
}

// ---- disk --------------------------------------------------------------------------------
constexpr double header_bytes = 256e3; // attributes, scene_toml, root metadata
constexpr double snapshot_particle = 6 * sizeof(double) + sizeof(std::int64_t);
constexpr double snapshot_contact = 2 * sizeof(double) + 3 * sizeof(std::int64_t);
constexpr double series_row = 10 * 8;
// What the compressed series (engine/run_file.cpp) stores per row, measured with
// avalanche-storage-bench at N = 8192: 30.7 bytes at output.series_every = 1 (0.38 of the raw
// bytes), 53 at series_every = 100 (0.66: the stresses of rows further apart share fewer bytes).
// The estimate takes the sparser figure; the disk check takes the raw bytes, an upper bound.
constexpr double series_row_compressed = 53;

double read_number_file(const std::string& path) {
  std::ifstream in(path);
  std::string word;
  if (!(in >> word) || word == "max")
    return std::numeric_limits<double>::infinity();
  try {
    return std::stod(word);
  } catch (const std::exception&) {
    return std::numeric_limits<double>::infinity();
  }
}

// The memory limit of this process' cgroup (v2, then v1), infinite if none.
double cgroup_memory_limit() {
  std::ifstream in("/proc/self/cgroup");
  double limit = std::numeric_limits<double>::infinity();
  for (std::string line; std::getline(in, line);) {
    const auto colon = line.find(':'), second = line.find(':', colon + 1);
    if (colon == std::string::npos || second == std::string::npos)
      continue;
    const std::string controllers = line.substr(colon + 1, second - colon - 1);
    const std::string path = line.substr(second + 1);
    if (line.starts_with("0::"))
      limit = std::min(limit, read_number_file("/sys/fs/cgroup" + path + "/memory.max"));
    else if (controllers == "memory")
      limit = std::min(limit,
                       read_number_file("/sys/fs/cgroup/memory" + path + "/memory.limit_in_bytes"));
  }
  return limit;
}

std::string join_parts(const std::vector<std::string>& parts) {
  std::string s;
  for (const std::string& p : parts)
    s += (s.empty() ? "" : ", ") + p;
  return s;
}

} // namespace

ResourceEstimate estimate_resources(const SceneConfig& s, const Derived& d,
                                    std::int64_t from_step) {
  ResourceEstimate e;
  const double n = static_cast<double>(s.particles.n);
  e.pairs_per_particle = pairs_per_particle(s, d);
  const double pairs = e.pairs_per_particle * n;
  e.world_bytes = n * (particle_row + neighbor_row) + pairs * pair_row;
  // The world; the health check's last good copy of the particles and the copy a checkpoint
  // takes of it; the larger transient of a rebuild or a snapshot (both about the same).
  // Measured: 824 bytes per disk peak resident at N = 262144, mu = 0.1 (this estimate: 860).
  e.memory_bytes = e.world_bytes + 2 * n * particle_row + pairs * rebuild_pair +
                   n * rebuild_particle + fixed_bytes;

  const double steps = static_cast<double>(std::max<std::int64_t>(0, total_steps(s) - from_step));
  if (s.output.series_every > 0)
    e.series_bytes = std::ceil(steps / static_cast<double>(s.output.series_every) + 1) * series_row;
  e.series_compressed_bytes = e.series_bytes / series_row * series_row_compressed;
  // Snapshots every snapshot_every of strain over what is left, and the final one.
  const double strain_left = steps * std::max(s.shear.strain_step, s.shear.transient_strain_step);
  const double per_snapshot = n * snapshot_particle + pairs * snapshot_contact;
  e.snapshots = 1;
  if (s.output.snapshot_every > 0)
    e.snapshots += static_cast<std::int64_t>(
        std::min(1e15, std::floor(strain_left / s.output.snapshot_every)));
  e.snapshot_bytes = static_cast<double>(e.snapshots) * per_snapshot;
  // A checkpoint holds the particle columns twice (the world and the last good state), the
  // neighbor state (not the records) and every pair column; the new copy is complete before the
  // old one goes.
  const double checkpoint = n * (2 * particle_row + reference_row) + pairs * pair_row;
  e.checkpoint_bytes = (from_step > 0 ? 1 : 2) * checkpoint;
  // Event capture: the previous step's copy and the current drop's start (positions,
  // velocities, spins, tags; overlap, sliding and indices per slot), and the slid flags.
  const bool capture =
      s.analysis.capture_min_size > 0 && s.analysis.avalanches && s.shear.strain_step > 0;
  if (capture) {
    e.memory_bytes += 2 * (n * (5 * sizeof(double) + sizeof(std::uint32_t)) +
                           pairs * (sizeof(double) + 1 + 2 * sizeof(std::uint32_t))) +
                      pairs;
    const double end = strain_at_step(s, total_steps(s));
    const double from = std::max(strain_at_step(s, from_step), s.shear.steady_from);
    e.events_capped = s.analysis.capture_mib_per_strain > 0;
    e.event_bytes = e.events_capped ? std::max(0.0, end - from) *
                                          s.analysis.capture_mib_per_strain * 1024.0 * 1024.0
                                    : 0.0;
  }
  e.other_bytes =
      (from_step > 0 ? 0 : header_bytes) +
      (s.analysis.spectrum ? 2.0 * static_cast<double>(s.analysis.spectrum_segment) * sizeof(double)
                           : 0.0);
  return e;
}

std::string resources_text(const SceneConfig& s, const Derived& d) {
  const ResourceEstimate e = estimate_resources(s, d);
  auto b = [](double x) { return h5::human_bytes(x); };
  std::string t = "resources (estimated from the scene):\n";
  t += "  memory: about " + b(e.memory_bytes) + " resident\n";
  t += "  run file: at most " + b(e.disk_bytes()) + "\n";
  if (e.series_bytes > 0)
    t += "    series: at most " + b(e.series_bytes) + " (" + b(series_row) + " a row), about " +
         b(e.series_compressed_bytes) + " as compressed\n";
  t += "    snapshots: " + std::to_string(e.snapshots) + ", " + b(e.snapshot_bytes) + "\n";
  t += "    checkpoints: " + b(e.checkpoint_bytes) + " (two copies while one replaces the other)\n";
  if (e.event_bytes > 0)
    t += "    captured events: at most " + b(e.event_bytes) +
         " (analysis.capture_mib_per_strain over the steady strain to run)\n";
  else if (!e.events_capped)
    t += "    captured events: not bounded (analysis.capture_mib_per_strain = 0), not counted\n";
  t += "    avalanche catalogues: 40 bytes an event per observable, not counted above\n";
  return t;
}

MachineResources machine_resources(const std::string& output_path, double existing_bytes) {
  MachineResources m;
  const double pages = static_cast<double>(sysconf(_SC_PHYS_PAGES));
  const double page = static_cast<double>(sysconf(_SC_PAGE_SIZE));
  m.memory_bytes = pages > 0 && page > 0 ? pages * page : std::numeric_limits<double>::infinity();
  if (const double cg = cgroup_memory_limit(); cg < m.memory_bytes) {
    m.memory_bytes = cg;
    m.memory_source = "this process' cgroup";
  }
  struct rlimit as {};
  if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY &&
      static_cast<double>(as.rlim_cur) < m.memory_bytes) {
    m.memory_bytes = static_cast<double>(as.rlim_cur);
    m.memory_source = "the address-space limit (ulimit -v)";
  }

  namespace fs = std::filesystem;
  fs::path dir = fs::path(output_path).parent_path();
  if (dir.empty())
    dir = ".";
  m.disk_where = dir.string();
  m.disk_free_bytes = std::numeric_limits<double>::infinity();
  struct statvfs vfs {};
  if (statvfs(dir.c_str(), &vfs) == 0)
    m.disk_free_bytes = static_cast<double>(vfs.f_bavail) * static_cast<double>(vfs.f_frsize);
  struct rlimit fsize {};
  if (getrlimit(RLIMIT_FSIZE, &fsize) == 0 && fsize.rlim_cur != RLIM_INFINITY) {
    const double room = std::max(0.0, static_cast<double>(fsize.rlim_cur) - existing_bytes);
    if (room < m.disk_free_bytes) {
      m.disk_free_bytes = room;
      m.disk_where = "the file-size limit (ulimit -f)";
    }
  }
  return m;
}

void check_resources(const SceneConfig& s, const Derived& d, const MachineResources& m,
                     std::int64_t from_step) {
  const double n = static_cast<double>(s.particles.n);
  // Particle indices and tags are 32-bit (ContactStore::i, j; ParticleStore::tag), and so are
  // the pair slots the per-particle incidence (ContactStore::slot_first, incident_first,
  // incident) points at.
  constexpr double index_max = std::numeric_limits<std::uint32_t>::max();
  if (n > index_max)
    throw SceneError("particles.n", std::to_string(s.particles.n) +
                                        " disks overflow the engine's 32-bit particle index "
                                        "(at most 4294967295)");
  const ResourceEstimate e = estimate_resources(s, d, from_step);
  char pairs[64];
  std::snprintf(pairs, sizeof pairs, "%.3g", e.pairs_per_particle * n);
  if (e.pairs_per_particle * n > index_max)
    throw SceneError("particles.n", "about " + std::string(pairs) +
                                        " candidate pairs overflow the engine's 32-bit pair "
                                        "index (at most 4294967295); use fewer disks");
  if (e.memory_bytes > m.memory_bytes)
    throw SceneError("particles.n", "needs about " + h5::human_bytes(e.memory_bytes) +
                                        " of memory, " + m.memory_source + " has " +
                                        h5::human_bytes(m.memory_bytes));
  if (e.disk_bytes() > m.disk_free_bytes) {
    std::vector<std::string> parts;
    if (e.snapshots > 0)
      parts.push_back(std::to_string(e.snapshots) + " snapshot" + (e.snapshots > 1 ? "s " : " ") +
                      h5::human_bytes(e.snapshot_bytes));
    parts.push_back("checkpoints " + h5::human_bytes(e.checkpoint_bytes));
    if (e.series_bytes > 0)
      parts.push_back("series " + h5::human_bytes(e.series_bytes));
    if (e.event_bytes > 0)
      parts.push_back("captured events " + h5::human_bytes(e.event_bytes));
    throw SceneError("output.path", "the run file needs about " + h5::human_bytes(e.disk_bytes()) +
                                        " (" + join_parts(parts) + "), " + m.disk_where + " has " +
                                        h5::human_bytes(m.disk_free_bytes) + " free");
  }
}

} // namespace av::app
