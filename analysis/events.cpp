#include "analysis/events.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "engine/box.hpp"
#include "engine/h5.hpp"

namespace av::analysis {
namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// r_j - r_i at the nearest image under Lees-Edwards (offset `off`); ky is the number of boxes
// in y by which that image lies below j (the image is r_j - ky (off, L) - kx (L, 0)).
struct Sep {
  double dx, dy;
  double ky;
};
Sep separation(double xi, double yi, double xj, double yj, double L, double off) {
  double dy = yj - yi;
  const double ky = std::round(dy / L);
  dy -= ky * L;
  double dx = xj - xi - ky * off;
  dx -= std::round(dx / L) * L;
  return {dx, dy, ky};
}

double reduced(double offset, double L) {
  return offset - std::floor(offset / L) * L;
}

// Neighbour lists within `radius` at the start frame: a cell grid of cells at least `radius`
// wide; a row across the y boundary is searched around x shifted by the offset (its disks are
// images displaced by the offset). Small boxes (fewer than 3 cells a side) compare all pairs.
std::vector<std::vector<std::pair<std::uint32_t, double>>>
neighbours_within(const EventFrame& f, double L, double radius) {
  const std::size_t n = f.x.size();
  const double off = reduced(f.box_offset, L);
  const double r2 = radius * radius;
  std::vector<std::vector<std::pair<std::uint32_t, double>>> nb(n);
  const auto consider = [&](std::size_t i, std::size_t j) {
    const Sep s = separation(f.x[i], f.y[i], f.x[j], f.y[j], L, off);
    if (s.dx * s.dx + s.dy * s.dy < r2)
      nb[i].emplace_back(static_cast<std::uint32_t>(j), s.ky);
  };
  const auto nc = static_cast<long>(std::floor(L / radius));
  if (nc < 3) {
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j)
        if (j != i)
          consider(i, j);
    return nb;
  }
  const auto cell_of = [&](double v) {
    const double u = v / L + 0.5; // [0, 1) for v in [-L/2, L/2)
    long c = static_cast<long>(std::floor((u - std::floor(u)) * static_cast<double>(nc)));
    return std::clamp(c, 0L, nc - 1);
  };
  std::vector<std::vector<std::uint32_t>> cells(static_cast<std::size_t>(nc * nc));
  Box b{.length = L, .offset = off};
  std::vector<double> wx(n), wy(n);
  for (std::size_t k = 0; k < n; ++k) {
    wx[k] = f.x[k];
    wy[k] = f.y[k];
    b.wrap(wx[k], wy[k]);
    cells[static_cast<std::size_t>(cell_of(wy[k]) * nc + cell_of(wx[k]))].push_back(
        static_cast<std::uint32_t>(k));
  }
  for (std::size_t i = 0; i < n; ++i) {
    const long cy = cell_of(wy[i]);
    for (long dyc = -1; dyc <= 1; ++dyc) {
      long row = cy + dyc;
      double xs = wx[i];
      if (row < 0) { // the top row's disks, seen one box down: x - offset
        row += nc;
        xs += off;
      } else if (row >= nc) { // the bottom row's, one box up: x + offset
        row -= nc;
        xs -= off;
      }
      const long cx = cell_of(xs);
      for (long dxc = -1; dxc <= 1; ++dxc) {
        const long col = ((cx + dxc) % nc + nc) % nc;
        for (const std::uint32_t j : cells[static_cast<std::size_t>(row * nc + col)])
          if (j != i)
            consider(i, j);
      }
    }
  }
  return nb;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty())
    return nan;
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(at));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

std::vector<std::uint64_t> pair_keys(const std::vector<std::int64_t>& i,
                                     const std::vector<std::int64_t>& j) {
  std::vector<std::uint64_t> k(i.size());
  for (std::size_t s = 0; s < i.size(); ++s) {
    const auto a = static_cast<std::uint64_t>(std::min(i[s], j[s]));
    const auto b = static_cast<std::uint64_t>(std::max(i[s], j[s]));
    k[s] = (a << 32) | b;
  }
  std::sort(k.begin(), k.end());
  k.erase(std::unique(k.begin(), k.end()), k.end());
  return k;
}

} // namespace

DiskField event_field(const CapturedEvent& e, double radius) {
  const EventFrame& s = e.start;
  const EventFrame& t = e.end;
  const std::size_t n = s.x.size();
  if (t.x.size() != n)
    throw std::runtime_error("event frames differ in their number of disks");
  const double L = e.box_length;
  if (!(L > 0) || !(radius > 0) || !(radius < L / 2))
    throw std::runtime_error("D2_min radius must lie in (0, L/2)");
  const double dgamma = t.strain - s.strain;
  const double doff = dgamma * L; // the offset's growth: the images' affine motion
  // Each disk's displacement, its nearest image under the end frame's offset (a frame whose
  // positions are already unwrapped gives the same).
  std::vector<double> drx(n), dry(n);
  const double off_end = reduced(t.box_offset, L);
  for (std::size_t k = 0; k < n; ++k) {
    double dx = t.x[k] - s.x[k], dy = t.y[k] - s.y[k];
    const double ky = std::round(dy / L);
    dy -= ky * L;
    dx -= ky * off_end;
    dx -= std::round(dx / L) * L;
    drx[k] = dx;
    dry[k] = dy;
  }
  DiskField f;
  f.ux.resize(n);
  f.uy.resize(n);
  f.d2min.assign(n, nan);
  f.neighbours.assign(n, 0);
  const double off_start = reduced(s.box_offset, L);
  for (std::size_t k = 0; k < n; ++k) {
    double x = s.x[k], y = s.y[k];
    Box{.length = L, .offset = off_start}.wrap(x, y);
    f.ux[k] = drx[k] - dgamma * y; // the affine field of the box: dgamma y along x
    f.uy[k] = dry[k];
  }
  const auto nb = neighbours_within(s, L, radius);
  for (std::size_t i = 0; i < n; ++i) {
    // X = sum d d0^T, Y = sum d0 d0^T (Falk and Langer eq. 2.3-2.4), J = X Y^-1.
    double X[2][2] = {{0, 0}, {0, 0}}, Y[2][2] = {{0, 0}, {0, 0}};
    std::vector<std::array<double, 4>> pairs;
    pairs.reserve(nb[i].size());
    for (const auto& [j, ky] : nb[i]) {
      const Sep s0 = separation(s.x[i], s.y[i], s.x[j], s.y[j], L, off_start);
      const double ex = s0.dx + drx[j] - drx[i] - ky * doff;
      const double ey = s0.dy + dry[j] - dry[i];
      X[0][0] += ex * s0.dx;
      X[0][1] += ex * s0.dy;
      X[1][0] += ey * s0.dx;
      X[1][1] += ey * s0.dy;
      Y[0][0] += s0.dx * s0.dx;
      Y[0][1] += s0.dx * s0.dy;
      Y[1][1] += s0.dy * s0.dy;
      pairs.push_back({s0.dx, s0.dy, ex, ey});
    }
    Y[1][0] = Y[0][1];
    f.neighbours[i] = static_cast<std::int32_t>(pairs.size());
    const double det = Y[0][0] * Y[1][1] - Y[0][1] * Y[1][0];
    const double scale = Y[0][0] + Y[1][1];
    if (pairs.size() < 2 || !(det > 1e-12 * scale * scale))
      continue; // the neighbours do not span the plane: no local map to fit
    const double inv[2][2] = {{Y[1][1] / det, -Y[0][1] / det}, {-Y[1][0] / det, Y[0][0] / det}};
    double J[2][2];
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        J[a][b] = X[a][0] * inv[0][b] + X[a][1] * inv[1][b];
    double d2 = 0;
    for (const auto& p : pairs) {
      const double rx = p[2] - (J[0][0] * p[0] + J[0][1] * p[1]);
      const double ry = p[3] - (J[1][0] * p[0] + J[1][1] * p[1]);
      d2 += rx * rx + ry * ry;
    }
    f.d2min[i] = d2;
  }
  return f;
}

namespace {
// The extent of the disks `in` (start positions), centred from `seed`.
Extent extent_of(const CapturedEvent& e, const std::vector<std::size_t>& in, std::size_t seed) {
  Extent x;
  const double L = e.box_length;
  const double off = reduced(e.start.box_offset, L);
  x.count = static_cast<std::int64_t>(in.size());
  if (in.empty())
    return x;
  // The centre: the mean of the nearest-image offsets from the most strained disk, then once
  // more from that mean (a cluster smaller than the box lands on its own centre).
  double cx = e.start.x[seed], cy = e.start.y[seed];
  for (int pass = 0; pass < 2; ++pass) {
    double mx = 0, my = 0;
    for (const std::size_t k : in) {
      const Sep s = separation(cx, cy, e.start.x[k], e.start.y[k], L, off);
      mx += s.dx;
      my += s.dy;
    }
    cx += mx / static_cast<double>(in.size());
    cy += my / static_cast<double>(in.size());
  }
  double gxx = 0, gxy = 0, gyy = 0;
  for (const std::size_t k : in) {
    const Sep s = separation(cx, cy, e.start.x[k], e.start.y[k], L, off);
    gxx += s.dx * s.dx;
    gxy += s.dx * s.dy;
    gyy += s.dy * s.dy;
  }
  const double m = static_cast<double>(in.size());
  gxx /= m;
  gxy /= m;
  gyy /= m;
  const double tr = gxx + gyy, half = 0.5 * (gxx - gyy);
  const double root = std::sqrt(half * half + gxy * gxy);
  const double l1 = 0.5 * tr + root, l2 = std::max(0.0, 0.5 * tr - root);
  x.rg = std::sqrt(tr);
  x.major = std::sqrt(l1);
  x.minor = std::sqrt(l2);
  double angle = 0.5 * std::atan2(2 * gxy, gxx - gyy) * 180.0 / std::numbers::pi;
  if (angle < 0)
    angle += 180.0;
  x.angle = angle;
  Box{.length = L, .offset = off}.wrap(cx, cy);
  x.cx = cx;
  x.cy = cy;
  return x;
}

std::size_t most_strained(const std::vector<double>& d2min, const std::vector<std::size_t>& in) {
  std::size_t seed = in.empty() ? 0 : in.front();
  for (const std::size_t k : in)
    if (d2min[k] > d2min[seed])
      seed = k;
  return seed;
}

std::vector<std::size_t> above(const std::vector<double>& d2min, double threshold) {
  std::vector<std::size_t> in;
  for (std::size_t k = 0; k < d2min.size(); ++k)
    if (d2min[k] > threshold)
      in.push_back(k);
  return in;
}
} // namespace

Extent participating_extent(const CapturedEvent& e, const std::vector<double>& d2min,
                            double threshold) {
  const std::vector<std::size_t> in = above(d2min, threshold);
  return extent_of(e, in, most_strained(d2min, in));
}

Extent cluster_extent(const CapturedEvent& e, const std::vector<double>& d2min, double threshold) {
  const std::size_t n = d2min.size();
  std::vector<std::size_t> root(n);
  for (std::size_t k = 0; k < n; ++k)
    root[k] = k;
  const auto find = [&](std::size_t k) {
    while (root[k] != k)
      k = root[k] = root[root[k]];
    return k;
  };
  for (std::size_t c = 0; c < e.start.ci.size(); ++c) {
    const auto a = static_cast<std::size_t>(e.start.ci[c]);
    const auto b = static_cast<std::size_t>(e.start.cj[c]);
    if (a < n && b < n && d2min[a] > threshold && d2min[b] > threshold)
      root[find(a)] = find(b);
  }
  const std::vector<std::size_t> in = above(d2min, threshold);
  std::vector<std::size_t> size(n, 0);
  for (const std::size_t k : in)
    ++size[find(k)];
  std::vector<std::size_t> members;
  if (in.empty())
    return extent_of(e, members, 0);
  std::size_t best = find(most_strained(d2min, in)); // wins ties
  for (const std::size_t k : in)
    if (size[find(k)] > size[best])
      best = find(k);
  for (const std::size_t k : in)
    if (find(k) == best)
      members.push_back(k);
  return extent_of(e, members, most_strained(d2min, members));
}

ContactChanges contact_changes(const CapturedEvent& e) {
  const auto a = pair_keys(e.start.ci, e.start.cj);
  const auto b = pair_keys(e.end.ci, e.end.cj);
  std::vector<std::uint64_t> d;
  ContactChanges c;
  c.at_start = static_cast<std::int64_t>(a.size());
  c.at_end = static_cast<std::int64_t>(b.size());
  std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(d));
  c.opened = static_cast<std::int64_t>(d.size());
  d.clear();
  std::set_difference(b.begin(), b.end(), a.begin(), a.end(), std::back_inserter(d));
  c.closed = static_cast<std::int64_t>(d.size());
  c.slid = static_cast<std::int64_t>(pair_keys(e.slid_i, e.slid_j).size());
  return c;
}

double noise_floor(const std::vector<double>& sizes, const std::vector<std::vector<double>>& d2min,
                   double fraction, double q) {
  if (sizes.empty())
    return nan;
  std::vector<std::size_t> order(sizes.size());
  for (std::size_t k = 0; k < order.size(); ++k)
    order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return sizes[a] < sizes[b]; });
  const auto take = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(sizes.size()))));
  std::vector<double> pool;
  for (std::size_t k = 0; k < std::min(take, order.size()); ++k)
    for (const double v : d2min[order[k]])
      if (std::isfinite(v))
        pool.push_back(v);
  return quantile(std::move(pool), q);
}

EventsReport analyze_events(const std::string& path, const EventOptions& o, bool keep_fields) {
  const Run run = read_run(path);
  if (run.events.empty())
    throw std::runtime_error(path + ": no captured events (/events); run the scene with "
                                    "analysis.capture_min_size > 0");
  EventsReport r;
  r.path = path;
  r.radius = o.radius;
  r.n = run.n;
  r.box_length = run.box_length;
  h5::Handle f = h5::open_file(path);
  std::vector<CapturedEvent> events;
  std::vector<std::vector<double>> d2;
  std::vector<double> sizes;
  for (const std::string& name : run.events) {
    CapturedEvent e = read_event(f.get(), name);
    DiskField field = event_field(e, o.radius);
    EventSummary s;
    s.name = name;
    s.start_strain = e.start_strain;
    s.size = e.size;
    s.duration = e.duration;
    s.contacts = contact_changes(e);
    std::vector<double> finite;
    for (const double v : field.d2min)
      if (std::isfinite(v))
        finite.push_back(v);
    s.d2min_median = quantile(finite, 0.5);
    s.d2min_max = finite.empty() ? nan : *std::max_element(finite.begin(), finite.end());
    r.events.push_back(s);
    sizes.push_back(e.size);
    d2.push_back(field.d2min);
    if (keep_fields)
      r.fields.push_back(std::move(field));
    events.push_back(std::move(e));
  }
  if (o.threshold >= 0) {
    r.threshold = o.threshold;
    r.threshold_rule = "given";
  } else {
    r.threshold = noise_floor(sizes, d2, o.smallest_fraction, o.noise_quantile);
    r.floor_events =
        std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(
                                      o.smallest_fraction * static_cast<double>(sizes.size()))));
    std::ostringstream rule;
    rule << "quantile " << o.noise_quantile << " of D2_min over the " << r.floor_events
         << " smallest captured event(s) (fraction " << o.smallest_fraction << " by S)";
    r.threshold_rule = rule.str();
  }
  for (std::size_t k = 0; k < events.size(); ++k) {
    r.events[k].extent = participating_extent(events[k], d2[k], r.threshold);
    r.events[k].cluster = cluster_extent(events[k], d2[k], r.threshold);
  }
  return r;
}

std::string events_json(const EventsReport& r) {
  nlohmann::ordered_json j;
  j["path"] = r.path;
  j["n"] = r.n;
  j["box_length"] = r.box_length;
  j["radius"] = r.radius;
  j["threshold"] = r.threshold;
  j["threshold_rule"] = r.threshold_rule;
  j["floor_events"] = r.floor_events;
  auto& ev = j["events"] = nlohmann::ordered_json::array();
  for (const EventSummary& s : r.events) {
    nlohmann::ordered_json e;
    e["name"] = s.name;
    e["start_strain"] = s.start_strain;
    e["size"] = s.size;
    e["duration"] = s.duration;
    e["participating"] = s.extent.count;
    e["rg"] = s.extent.rg;
    e["major"] = s.extent.major;
    e["minor"] = s.extent.minor;
    e["angle"] = s.extent.angle;
    e["centre"] = {s.extent.cx, s.extent.cy};
    e["cluster"] = {{"count", s.cluster.count},
                    {"rg", s.cluster.rg},
                    {"major", s.cluster.major},
                    {"minor", s.cluster.minor},
                    {"angle", s.cluster.angle}};
    e["contacts_start"] = s.contacts.at_start;
    e["contacts_end"] = s.contacts.at_end;
    e["opened"] = s.contacts.opened;
    e["closed"] = s.contacts.closed;
    e["slid"] = s.contacts.slid;
    e["d2min_median"] = s.d2min_median;
    e["d2min_max"] = s.d2min_max;
    ev.push_back(e);
  }
  return j.dump(1);
}

std::string events_table(const EventsReport& r) {
  std::ostringstream os;
  char line[256];
  os << r.path << ": " << r.events.size() << " captured events, N = " << r.n << "\n"
     << "D2_min within " << r.radius << " d0 (Falk & Langer, unnormalized); participating: "
     << "D2_min > " << r.threshold << " d0^2 (" << r.threshold_rule << "); n_clus, Rg_clus: "
     << "the largest set of them linked by contacts at the start\n";
  std::snprintf(line, sizeof line,
                "%-5s %-10s %-10s %-9s %6s %7s %7s %7s %6s %6s %7s %6s %6s %6s\n", "event",
                "strain", "S", "T", "n_part", "Rg", "major", "minor", "angle", "n_clus", "Rg_clus",
                "opened", "closed", "slid");
  os << line;
  for (const EventSummary& s : r.events) {
    std::snprintf(line, sizeof line,
                  "%-5s %-10.6g %-10.4g %-9.3g %6lld %7.3g %7.3g %7.3g %6.1f %6lld %7.3g %6lld "
                  "%6lld %6lld\n",
                  s.name.c_str(), s.start_strain, s.size, s.duration,
                  static_cast<long long>(s.extent.count), s.extent.rg, s.extent.major,
                  s.extent.minor, s.extent.angle, static_cast<long long>(s.cluster.count),
                  s.cluster.rg, static_cast<long long>(s.contacts.opened),
                  static_cast<long long>(s.contacts.closed),
                  static_cast<long long>(s.contacts.slid));
    os << line;
  }
  return os.str();
}

} // namespace av::analysis
