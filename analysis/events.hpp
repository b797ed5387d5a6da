#pragma once
/// \file
/// Where an avalanche happened: the per-event analysis of captured events (/events, the
/// engine's event capture). For each event, between its start and end frames:
/// - the non-affine displacement of each disk, u_i = dr_i - dgamma y_i x (dgamma the event's
///   strain, y_i the start position in [-L/2, L/2): the box's affine field);
/// - D2_min (Falk and Langer, Phys. Rev. E 57, 7192 (1998), eq. 2.2-2.4): the least-squares
///   residual sum_j |d_ij - J d0_ij|^2 over the neighbours j of i within `radius` at the start
///   (d0_ij, d_ij the separations at the start and the end, J the local linear map that
///   minimizes it), not divided by the number of neighbours, in d0^2;
/// - the participating set: the disks with D2_min above a threshold, by default the quantile
///   `noise_quantile` of D2_min over every disk of the smallest `smallest_fraction` of the
///   captured events (by S): the noise floor of events that barely rearrange anything;
/// - its count, radius of gyration and principal axes (the gyration tensor of the
///   participating disks' start positions about their periodic centre);
/// - the contacts that opened (touching at the start, not at the end), closed (the reverse)
///   and slid (Coulomb cap active at one step of the drop at least).
/// Separations follow the periodic and Lees-Edwards images: a pair whose nearest images at the
/// start differ by ky boxes in y has its end separation shifted by the offset's growth ky
/// dgamma L (the affine motion of the image), so a purely affine event has D2_min = 0.
#include <cstdint>
#include <string>
#include <vector>

#include "engine/run_reader.hpp"

namespace av::analysis {

struct EventOptions {
  double radius = 2.5;            ///< D2_min neighbourhood (d0): Falk and Langer's 2.5 r0
  double threshold = -1;          ///< participating when D2_min > this (d0^2); < 0: noise floor
  double smallest_fraction = 0.1; ///< the smallest events (by S) that set the noise floor
  double noise_quantile = 0.99;   ///< the quantile of their D2_min taken as the floor
};

/// Per-disk fields of one event, in tag order.
struct DiskField {
  std::vector<double> ux, uy; ///< non-affine displacement (d0)
  std::vector<double> d2min;  ///< (d0^2); NaN when the neighbours do not span the plane
  std::vector<std::int32_t> neighbours;
};

/// D2_min and the non-affine displacements of one event.
DiskField event_field(const CapturedEvent& e, double radius);

/// The participating disks' extent.
struct Extent {
  std::int64_t count = 0;
  double rg = 0;         ///< radius of gyration sqrt(l1 + l2) (d0)
  double major = 0;      ///< sqrt(l1), the larger eigenvalue of the gyration tensor (d0)
  double minor = 0;      ///< sqrt(l2) (d0)
  double angle = 0;      ///< of the major axis from the shear (x) direction, [0, 180) degrees
  double cx = 0, cy = 0; ///< centre (d0, in [-L/2, L/2))
};
/// The extent of the disks with d2min > threshold at the event's start positions.
Extent participating_extent(const CapturedEvent& e, const std::vector<double>& d2min,
                            double threshold);
/// The same for the largest connected set of them: participating disks linked by the contacts
/// of the start frame (ties: the set holding the most strained disk).
Extent cluster_extent(const CapturedEvent& e, const std::vector<double>& d2min, double threshold);

struct ContactChanges {
  std::int64_t at_start = 0, at_end = 0, opened = 0, closed = 0, slid = 0;
};
ContactChanges contact_changes(const CapturedEvent& e);

/// The quantile q of the finite D2_min values of the smallest `fraction` of events by size
/// (at least one event); NaN without events.
double noise_floor(const std::vector<double>& sizes, const std::vector<std::vector<double>>& d2min,
                   double fraction, double q);

struct EventSummary {
  std::string name; ///< /events/<name>
  double start_strain = 0, size = 0, duration = 0;
  Extent extent;  ///< every participating disk
  Extent cluster; ///< the largest connected set of them
  ContactChanges contacts;
  double d2min_median = 0, d2min_max = 0;
};

struct EventsReport {
  std::string path;
  double radius = 0, threshold = 0;
  std::string threshold_rule;    ///< how the threshold was set, in words
  std::int64_t floor_events = 0; ///< events that set the noise floor (0: given threshold)
  std::int64_t n = 0;            ///< disks
  double box_length = 0;
  std::vector<EventSummary> events;
  std::vector<DiskField> fields; ///< per event, when asked for
};

/// Reads every captured event of a run file and analyses it. Throws std::runtime_error when
/// the file holds no /events (the scene did not set analysis.capture_min_size).
EventsReport analyze_events(const std::string& path, const EventOptions& o, bool keep_fields);

/// The report as JSON text (every number the table shows, plus the options).
std::string events_json(const EventsReport& r);
/// One line per event, a header naming the radius and the threshold's rule.
std::string events_table(const EventsReport& r);

} // namespace av::analysis
