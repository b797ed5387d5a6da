#pragma once
/// \file
/// The run file (docs/HDF5_LAYOUT.md). Everything is buffered in memory and written in short
/// bursts that end with H5Fflush, so no HDF5 call touches the file between flushes: a run that
/// is killed leaves the file as it was at the last flush, with `complete = 0`.
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "engine/scene.hpp"
#include "engine/world.hpp"

namespace av {

struct CheckpointExtras; // engine/checkpoint.hpp

/// Tag: open an existing run file to continue it (`avalanche run --restart`).
struct Reopen {};

/// One avalanche (SPEC "Avalanches").
struct AvalancheRecord {
  double start_strain;  ///< strain where the drop began
  double size;          ///< S = L^2 Delta sigma
  double duration;      ///< T in strain
  double max_drop_rate; ///< M = max(-d sigma/dt) (m/t0^3)
  double interval;      ///< loading strain right before the drop (NaN if none)
};

/// The three tracked observables, in /avalanches/{total,normal,tangential}.
enum class Observable { total = 0, normal = 1, tangential = 2 };
inline constexpr std::array<const char*, 3> observable_groups = {"total", "normal", "tangential"};

class RunFile {
public:
  /// Creates `path`; refuses an existing file unless `overwrite`. Throws std::runtime_error
  /// naming the path.
  RunFile(const std::string& path, bool overwrite);
  /// Opens an existing run file read-write to continue it; nothing is changed until
  /// restore_checkpoint. Throws std::runtime_error naming the path.
  RunFile(const std::string& path, Reopen);
  ~RunFile();
  RunFile(const RunFile&) = delete;
  RunFile& operator=(const RunFile&) = delete;

  const std::string& path() const { return path_; }

  /// Root attributes: format, version, every scene key, derived constants; `complete = 0`.
  void write_header(const SceneConfig& scene, const Derived& derived);
  /// Buffers one /series row from the box clock and the observables.
  void append_series(const Box& box, const Observables& obs);
  /// Buffers avalanche events of one observable.
  void append_avalanches(Observable which, std::span<const AvalancheRecord> events);
  /// Group attributes of /avalanches/<which> (steady_strain updates each flush).
  void set_avalanche_info(double steady_from, double strain_step, double dt, double box_length);
  /// Writes /snapshots/<index> now and flushes.
  void write_snapshot(const World& w);
  /// Writes /spectrum (replacing an earlier one).
  void write_spectrum(std::span<const double> omega, std::span<const double> power,
                      std::int64_t segments, std::int64_t segment_length, double sample_dt);
  /// Writes buffered rows and events, updates counters, H5Fflush.
  void flush(double strain_now);
  /// Flushes and sets `complete = 1`.
  void mark_complete(double strain_now);
  /// Flushes, records why the run stopped (`failure` attribute), leaves `complete = 0`.
  void mark_failed(double strain_now, const std::string& cause);
  /// Attribute `label` on the latest snapshot (e.g. "last good state before a blow-up").
  void label_last_snapshot(const std::string& label);

  std::int64_t snapshots_written() const { return snapshot_count_; }

  // ---- checkpoint and restart (engine/checkpoint.hpp) ----
  /// The resolved scene the run was started with (root attribute `scene_toml`).
  std::string scene_toml() const;
  /// True if the file holds a complete checkpoint.
  bool has_checkpoint() const;
  /// The step of that checkpoint (requires has_checkpoint()).
  std::int64_t checkpoint_step() const;
  /// One burst: writes buffered rows and events, then the checkpoint of `w` and `x` (recording
  /// in `x.counts` how far the file's data reached), replacing the previous one, then H5Fflush.
  /// The new checkpoint is complete on disk before the old one is unlinked.
  void write_checkpoint(const World& w, CheckpointExtras& x);
  /// Reads the checkpoint into `w` and `x` and cuts /series, /avalanches and /snapshots back
  /// to what they held when it was taken; reopens the datasets for appending. Then the root
  /// attributes say the run is going again: `complete = 0`, no `failure`, `run.restarts` + 1.
  void restore_checkpoint(World& w, CheckpointExtras& x);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  std::int64_t snapshot_count_ = 0;
};

} // namespace av
