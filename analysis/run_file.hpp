#pragma once
/// \file run_file.hpp
/// Reader of the engine's run files (docs/HDF5_LAYOUT.md). Missing groups are not errors: they
/// come back empty with `present = false`.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "analysis/h5_io.hpp"

namespace av::analysis {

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
struct SpectrumData {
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
  SpectrumData spectrum;
  std::vector<std::string> snapshots; ///< snapshot group names in strain order
};

/// Reads everything but the snapshots; throws std::runtime_error on an unreadable file or a
/// file whose `format` is not "avalanche-run".
Run read_run(const std::string& path);

/// Reads /snapshots/<name> of an open run file.
Snapshot read_snapshot(hid_t file, const std::string& name);

/// Numeric value of a root attribute (ints converted), or `fallback`.
double attr_number(const Run& run, const std::string& key, double fallback);

} // namespace av::analysis
