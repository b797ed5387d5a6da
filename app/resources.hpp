#pragma once
/// \file
/// Resource checks before a run starts: from the scene alone, the memory the run will need, the
/// disk its run file will need at the configured cadences, and the index types' limits. A run
/// that cannot fit is refused with one line naming the key, before packing allocates anything
/// and before any file is created.
#include <cstdint>
#include <string>

#include "engine/scene.hpp"

namespace av::app {

/// What a run will need, estimated from its scene (bytes).
struct ResourceEstimate {
  double pairs_per_particle = 0; ///< candidate pairs within range + skin, per disk
  double world_bytes = 0;        ///< the stores and the neighbor state (avalanche-bench's figure)
  double memory_bytes = 0;       ///< peak resident memory of the run
  double series_bytes = 0;       ///< /series, at most (uncompressed rows)
  double series_compressed_bytes = 0; ///< /series as its compression typically stores it
  std::int64_t snapshots = 0;         ///< snapshots still to write
  double snapshot_bytes = 0;          ///< all of them
  double checkpoint_bytes = 0;        ///< the checkpoints' room (two copies during the swap)
  double other_bytes = 0;             ///< header, spectrum
  /// Captured events (/events), at most: analysis.capture_mib_per_strain over the steady strain
  /// still to run; 0 without capture, and without that cap (then unbounded, see events_capped).
  double event_bytes = 0;
  bool events_capped = true;
  double disk_bytes() const {
    return series_bytes + snapshot_bytes + checkpoint_bytes + other_bytes + event_bytes;
  }
};

/// The estimate for a run from step `from_step` (a restart) to the scene's end. Avalanche
/// catalogues are not counted (their size depends on the physics; they are small beside
/// snapshots and checkpoints).
ResourceEstimate estimate_resources(const SceneConfig& scene, const Derived& d,
                                    std::int64_t from_step = 0);

/// The estimate as `avalanche plan` prints it: memory, and the run file's parts.
std::string resources_text(const SceneConfig& scene, const Derived& d);

/// What this machine offers a run (bytes).
struct MachineResources {
  double memory_bytes = 0; ///< physical memory, or a smaller cgroup or `ulimit -v` limit
  std::string memory_source = "this machine";
  double disk_free_bytes = 0; ///< free space where the run file goes, or a smaller ulimit -f
  std::string disk_where;     ///< the directory (or the limit) that sets it
};

/// This machine, for a run file at `output_path` that already holds `existing_bytes`.
MachineResources machine_resources(const std::string& output_path, double existing_bytes = 0);

/// Refuses (SceneError naming `particles.n` or `output.path`) a scene whose sizes overflow the
/// engine's 32-bit particle and pair indices, or whose estimate exceeds `m`.
void check_resources(const SceneConfig& scene, const Derived& d, const MachineResources& m,
                     std::int64_t from_step = 0);

} // namespace av::app
