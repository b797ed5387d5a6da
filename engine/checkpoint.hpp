#pragma once
/// \file
/// Exact checkpoints: everything the next step reads, stored bit for bit in the run file's
/// `/checkpoint` group (docs/HDF5_LAYOUT.md), so a restarted run continues exactly as the
/// uninterrupted one would. The engine layer knows the stores, the box and the neighbor state;
/// what the systems own (avalanche trackers, spectrum, the health check's last good state,
/// the snapshot cadence) arrives here as plain data in CheckpointExtras. Every dataset and every
/// group's attributes carry a CRC-32 that a restart verifies, so a damaged checkpoint is refused.
///
/// Nothing random runs after the packing: the packing generator is the only user of a random
/// number generator (std::mt19937_64, seeded by particles.seed), so a checkpoint taken during
/// shear carries no RNG state.
#include <array>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include <hdf5.h>

#include "engine/aggregate_fields.hpp"
#include "engine/run_file.hpp"
#include "engine/world.hpp"

namespace av {

/// One avalanche tracker (sys::AvalancheTracker::State) plus its completed, unwritten events.
struct TrackerData {
  std::int64_t have_prev = 0, in_drop = 0, had_drop = 0; ///< booleans as 0/1
  double prev_value = 0, prev_strain = 0;
  double start_strain = 0, start_value = 0, max_rate = 0, interval = 0, load_start = 0;
  std::int64_t drop_steps = 0;
  std::vector<AvalancheRecord> pending;
};

/// The online drop-rate spectrum (SpectrumAccumulator's raw state plus the previous sigma).
struct SpectrumData {
  std::vector<double> partial;   ///< samples of the current partial segment
  std::vector<double> power_sum; ///< sum over segments of |f_hat|^2
  std::int64_t segments = 0;
  std::int64_t pushed = 0;
  double prev_sigma = 0;
  std::int64_t have_prev = 0;
};

/// How far the run file's appendable data reached when the checkpoint was taken; a restart
/// cuts /series, /avalanches and /snapshots back to this, dropping what a killed run wrote
/// after its last checkpoint (the restarted run writes it again, identically).
struct FileCounts {
  std::int64_t series_rows = 0;
  std::array<std::int64_t, 3> avalanches{}; ///< total, normal, tangential
  std::int64_t snapshots = 0;
  std::int64_t events = 0; ///< captured events (/events); 0 in checkpoints written before them
};

/// What the systems own, as plain data.
struct CheckpointExtras {
  std::optional<std::array<TrackerData, 3>> trackers; ///< total, normal, tangential
  std::optional<SpectrumData> spectrum;
  double next_snapshot_strain = 0;
  bool has_last_good = false;
  ParticleStore last_good_particles; ///< the health check's copy
  Box last_good_box;
  FileCounts counts; ///< filled by RunFile::write_checkpoint
};

/// Writes `w` and `x` into a new group `name` under `parent` (which must not exist yet). The
/// group's `complete` attribute is written last, so a half-written checkpoint is recognisable.
void write_checkpoint(hid_t parent, const std::string& name, const World& w,
                      const CheckpointExtras& x);
/// Where a run file keeps its checkpoint; a new copy is written as checkpoint_next_group and
/// renamed over checkpoint_group once complete.
inline constexpr const char* checkpoint_group = "checkpoint";
inline constexpr const char* checkpoint_next_group = "checkpoint_new";
/// The group of `file` holding its usable checkpoint: checkpoint_group, or checkpoint_next_group
/// when a run was killed between writing a new copy and renaming it; "" if there is none.
std::string usable_checkpoint(hid_t file);

/// Bytes of data write_checkpoint stores for `w` and `x` (the space a checkpoint needs).
std::uint64_t checkpoint_bytes(const World& w, const CheckpointExtras& x);
/// True if `parent/name` holds a checkpoint whose writing finished.
bool checkpoint_complete(hid_t parent, const std::string& name);
/// Reads a checkpoint written by write_checkpoint into `w` and `x` (replacing their contents),
/// verifying the CRC-32 of every dataset and attribute set first (format 2). Throws
/// h5::IoError on a checksum mismatch and std::runtime_error on a missing or malformed group.
void read_checkpoint(hid_t parent, const std::string& name, World& w, CheckpointExtras& x);
/// Reads and verifies a checkpoint one column at a time, keeping nothing (memory: its largest
/// column). Throws like read_checkpoint.
void verify_checkpoint(hid_t parent, const std::string& name);

} // namespace av
