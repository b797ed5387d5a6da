#pragma once
/// \file
/// The one reader of run files (docs/HDF5_LAYOUT.md), shared by `avalanche analyze`, `export`,
/// the accuracy ladders and the restart path. Missing groups are not errors: they come back
/// empty with `present = false`. A file that is not a run file is refused by read_header.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "engine/h5.hpp"

namespace av {

using h5::AttrValue;

/// What a run file says about itself: its root attributes.
struct RunHeader {
  std::map<std::string, AttrValue> attrs; ///< every scalar root attribute
  std::string scene_toml;                 ///< the resolved scene the run was started with
  bool complete = false;                  ///< the run reached its end
  std::string failure;                    ///< why it stopped early (blow-up, I/O error), or ""
  std::int64_t restarts = 0;              ///< `run.restarts`
};

/// One avalanche catalogue, /avalanches/{total,normal,tangential}.
struct Catalog {
  bool present = false;
  std::string observable;
  std::vector<double> start_strain, size, duration, max_drop_rate, interval;
  double steady_from = 1.0, steady_strain = 0.0, dt = 0.0, strain_step = 0.0, box_length = 0.0;
};

/// The /series group (sampled every output.series_every steps).
struct Series {
  bool present = false;
  std::vector<double> strain, time, sigma, sigma_n, sigma_t;
  std::vector<double> pressure, contacts, sliding; ///< may be empty in old files
};

/// The /spectrum group written by the engine's SpectrumAccumulator.
struct RunSpectrum {
  bool present = false;
  std::vector<double> omega, power;
  double segments = 0, segment_length = 0, sample_dt = 0;
};

/// One /snapshots/<index> group.
struct Snapshot {
  double strain = 0, step = 0, time = 0, box_length = 0, box_offset = 0;
  std::vector<double> x, y, vx, vy, omega, radius;
  std::vector<std::int64_t> species;
  bool has_contacts = false;
  std::vector<std::int64_t> ci, cj, sliding;
  std::vector<double> fn, ft;
};

/// One frame of a captured event (/events/<k>/{start,end}), disks in tag order.
struct EventFrame {
  std::int64_t step = 0;
  double strain = 0, time = 0;
  double box_offset = 0; ///< Lees-Edwards offset reduced into [0, L) (d0)
  /// Positions (d0): the start frame's wrapped into [-L/2, L/2)^2 as in snapshots; the end
  /// frame's the image of each disk nearest its start position (Lees-Edwards images at the end
  /// frame's offset), so end - start is the displacement. Velocities peculiar (d0/t0), spins
  /// (1/t0).
  std::vector<double> x, y, vx, vy, omega;
  /// The pairs in contact (overlap > 0) by tag, ci < cj, and their sliding flags (0/1).
  std::vector<std::int64_t> ci, cj, sliding;
};

/// One captured avalanche (the event capture of analysis.capture_min_size).
struct CapturedEvent {
  double start_strain = 0; ///< as in /avalanches/total
  double size = 0;         ///< S = L^2 Delta sigma (m d0^2/t0^2)
  double duration = 0;     ///< T in strain
  double box_length = 0;   ///< L (d0)
  EventFrame start, end;   ///< the state before the first drop step and after the last one
  /// The pairs (by tag, i < j) whose Coulomb cap was active at one step of the drop at least.
  std::vector<std::int64_t> slid_i, slid_j;
};

/// A run file: root attributes and the data the analysis uses.
struct Run {
  std::string path;
  std::map<std::string, AttrValue> attrs;
  double mu = 0;
  std::int64_t n = 0;
  bool complete = false;
  double box_length = 0;
  Series series;
  Catalog total, normal, tangential;
  RunSpectrum spectrum;
  std::vector<std::string> snapshots; ///< snapshot group names in strain order
  std::vector<std::string> events;    ///< /events group names in order of capture
  std::vector<double> radius;         ///< /events/radius (tag order), empty without events
};

/// The root attributes of an open file; throws std::runtime_error naming the file when its
/// `format` is not "avalanche-run".
RunHeader read_header(hid_t file);

/// Reads everything but the snapshots; throws h5::Error on an unreadable file and
/// std::runtime_error on a file that is not a run file.
Run read_run(const std::string& path);

/// Reads /snapshots/<name> of an open run file.
Snapshot read_snapshot(hid_t file, const std::string& name);

/// Reads /events/<name> of an open run file (throws std::runtime_error on a malformed event).
CapturedEvent read_event(hid_t file, const std::string& name);

/// Numeric value of a root attribute (ints converted), or `fallback`.
double attr_number(const Run& run, const std::string& key, double fallback);

} // namespace av
