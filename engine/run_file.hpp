#pragma once
/// \file
/// The run file (docs/HDF5_LAYOUT.md). Everything is buffered in memory and written in short
/// bursts that end with H5Fflush, so no HDF5 call touches the file between flushes: a run that
/// is killed leaves the file as it was at the last flush, with `complete = 0`. Each burst first
/// reserves the disk space it may need (h5::reserve): on a full disk it throws h5::IoError
/// before it writes anything, so the file stays as of its last flush, readable and restartable.
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "engine/run_reader.hpp"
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
  /// Creates `path`; refuses an existing file unless `overwrite` (atomically: an existing file
  /// is never touched). Throws std::runtime_error / h5::Error naming the path.
  RunFile(const std::string& path, bool overwrite);
  /// Opens an existing run file read-write to continue it; nothing is changed until
  /// restore_checkpoint. Throws std::runtime_error naming the path.
  RunFile(const std::string& path, Reopen);
  ~RunFile();
  RunFile(const RunFile&) = delete;
  RunFile& operator=(const RunFile&) = delete;

  const std::string& path() const { return path_; }
  /// The root attributes as the run-file reader sees them (format, scene_toml, complete, ...).
  RunHeader header() const;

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
  /// Writes /events/<index> (a captured avalanche: docs/HDF5_LAYOUT.md) now and flushes;
  /// the first one creates /events with the disks' radii (tag order) from `w`.
  void write_event(const CapturedEvent& e, const World& w);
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
  std::int64_t events_written() const { return event_count_; }

  // ---- failures ----
  /// True once a burst after the header has reached the disk (before that, a failed start
  /// leaves nothing worth keeping: discard()).
  bool has_data() const;
  /// True if a burst failed after its space was reserved (a device error, or a file system
  /// that gave less than it promised): what HDF5 holds may not match the disk, so nothing
  /// more is written.
  bool damaged() const;
  /// The latest checkpoint written or restored in this session: its step (-1 if none) and
  /// strain; and the strain of the last flush that reached the disk (-1 if none).
  std::int64_t last_checkpoint_step() const;
  double last_checkpoint_strain() const;
  double last_flush_strain() const;
  /// Bursts that grew the file by more than they reserved (the estimates are meant as upper
  /// bounds; tests check this stays 0).
  std::int64_t reservation_overruns() const;
  /// Writes `failure` = `cause` if the disk still takes it (best effort, never throws); the
  /// run stays `complete = 0`. Returns whether it was written.
  bool try_mark_failed(const std::string& cause) noexcept;
  /// Closes the file, reporting a failed final flush as h5::Error.
  void close();
  /// Closes and removes the file (a start that failed before its first data burst).
  void discard() noexcept;

  // ---- checkpoint and restart (engine/checkpoint.hpp) ----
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
  template <class F> void burst(std::uint64_t bytes, const std::string& what, bool data, F&& body);
  std::uint64_t buffered_bytes() const;
  void write_buffered(double strain_now);

  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  std::int64_t snapshot_count_ = 0;
  std::int64_t event_count_ = 0;
};

/// Raw bytes of a captured event's data (before compression): what the capture caps count
/// and `avalanche plan` estimates.
std::uint64_t event_bytes(const CapturedEvent& e);

} // namespace av
