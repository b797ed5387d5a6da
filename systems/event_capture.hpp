#pragma once
/// \file
/// Event capture (analysis.capture_min_size): the state at the start and at the end of every
/// steady-state avalanche of sigma whose size reaches a threshold, for the per-event analysis
/// (analysis/events.hpp). The tracker learns that a drop started one step after its start
/// (the start is the state before the first drop step) and that it ended one step after its
/// last drop step, so the system keeps a copy of the previous step's columns in store order
/// (positions, velocities, spins, and the contact slots' overlap and sliding flags; the pair
/// indices and tags only when a rebuild changed them): one copy per step while captures can
/// be kept, turned into tag order only for an event that is kept. During a drop it also ORs
/// the slots' sliding flags, so the pairs that slid at any step of the event are known.
#include <cstdint>
#include <vector>

#include "engine/run_reader.hpp"
#include "engine/schedule.hpp"
#include "engine/world.hpp"
#include "systems/avalanche_tracker.hpp"

namespace av::sys {

struct CaptureParams {
  double min_size = 0;                ///< S threshold (L^2 Delta sigma, m d0^2/t0^2), > 0
  std::int64_t events_per_strain = 0; ///< cap per unit strain (by start strain); 0 = none
  double bytes_per_strain = 0;        ///< raw bytes per unit strain; 0 = none
  double steady_from = 1.0;           ///< the trackers' steady_from
};

/// The world's columns at one step, in store order.
struct RawFrame {
  bool valid = false;
  Box box;
  std::int64_t rebuilds = -1; ///< neighbor.rebuilds when ci, cj, tag were copied
  Column<double> x, y, vx, vy, omega, overlap;
  Column<std::uint8_t> sliding;
  Column<std::uint32_t> tag, ci, cj;
};

struct CaptureState {
  CaptureParams params;
  RawFrame prev;  ///< the previous step's columns (the candidate start or end)
  RawFrame start; ///< the current drop's start
  bool was_in_drop = false;
  Column<std::uint8_t> slid_slot;  ///< OR of the slots' sliding flags since the drop began
  std::vector<std::uint64_t> slid; ///< pair keys flushed from slid_slot at rebuilds
  std::int64_t window = -1;        ///< the unit of strain the caps count in
  std::int64_t window_events = 0;
  double window_bytes = 0;
  std::int64_t skipped = 0;         ///< events at or above the threshold the caps left out
  std::vector<CapturedEvent> ready; ///< kept events not yet written
  explicit CaptureState(const CaptureParams& p) : params(p) {}
};

/// Reads positions, velocities, spins, pairs, geometry, box and the total tracker (run right
/// after track_avalanches). Writes the capture state.
void capture_events(CaptureState& c, const AvalancheTracker& total, const World& w);
/// tangential_force: the Coulomb cap's sliding flags.
inline Access capture_events_access() {
  using D = Data;
  return {D::positions | D::velocities | D::spins | D::pairs | D::geometry | D::tangential_force |
              D::box | D::avalanches,
          bits(D::events)};
}

/// Readies the capture for a world restored from a checkpoint (the tracker's state restored
/// too): the current state is the candidate start of a drop beginning at the next step. A drop
/// in progress at the checkpoint is not captured (its start frame is not in the checkpoint).
void prime_capture(CaptureState& c, const AvalancheTracker& total, const World& w);

/// The tag-ordered frame of a raw copy: the start frame's positions wrapped into
/// [-L/2, L/2)^2 (as snapshots are), an end frame's (when `near` is given) the image of each
/// disk nearest its position in `near`, under the frame's Lees-Edwards offset.
EventFrame to_frame(const RawFrame& r, const EventFrame* near);

/// Raw bytes one captured event takes at N disks and `contacts` contacts per frame (the
/// plan's estimate; engine event_bytes counts an actual one).
double event_bytes_estimate(std::int64_t n, double contacts);

} // namespace av::sys
