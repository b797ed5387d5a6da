// The per-event analysis (analysis/events.hpp) on a synthetic frame pair: a known affine shear
// of the whole box plus one localized displacement, placed where the disk's neighbourhood
// crosses the periodic x boundary and the Lees-Edwards y boundary, and the disk itself crosses
// the y boundary. D2_min follows in closed form (Falk and Langer's least-squares fit with one
// displaced vector), so every disk's value is known before the analysis runs.
#include <cmath>
#include <random>
#include <vector>

#include <doctest/doctest.h>

#include "analysis/events.hpp"
#include "engine/box.hpp"

using namespace av;
using namespace av::analysis;

namespace {

constexpr double L = 12.0;
constexpr double radius = 1.6;

struct Synthetic {
  CapturedEvent e;
  std::size_t moved = 0;
  double dx = 0.05, dy = 0.75; ///< the localized displacement
  double dgamma = 0.01;
};

// A jittered 12 x 12 lattice (spacing 1) in [-L/2, L/2)^2; the end frame is the affine map
// x += dgamma y plus the displacement of one disk near the top right corner, then wrapped under
// the end frame's offset (a raw, wrapped frame), or left as the image nearest the start (the
// run file's form).
Synthetic make(bool wrap_end) {
  Synthetic s;
  CapturedEvent& e = s.e;
  e.box_length = L;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  for (int row = 0; row < 12; ++row)
    for (int col = 0; col < 12; ++col) {
      e.start.x.push_back(-L / 2 + 0.5 + col + jitter(rng));
      e.start.y.push_back(-L / 2 + 0.5 + row + jitter(rng));
    }
  e.start.strain = 0.3;
  e.start.box_offset = 3.7;
  e.end.strain = e.start.strain + s.dgamma;
  e.end.box_offset = e.start.box_offset + s.dgamma * L;
  const std::size_t n = e.start.x.size();
  s.moved = 11 * 12 + 11; // the top right corner
  Box end{.length = L, .offset = e.end.box_offset};
  for (std::size_t k = 0; k < n; ++k) {
    double x = e.start.x[k] + s.dgamma * e.start.y[k], y = e.start.y[k];
    if (k == s.moved) {
      x += s.dx;
      y += s.dy;
    }
    if (wrap_end)
      end.wrap(x, y);
    e.end.x.push_back(x);
    e.end.y.push_back(y);
  }
  for (auto* v : {&e.start.vx, &e.start.vy, &e.start.omega, &e.end.vx, &e.end.vy, &e.end.omega})
    v->assign(n, 0.0);
  return s;
}

// r_j - r_i over the 9 images of j, written out (the image one box up is displaced by +offset):
// the nearest one.
std::pair<double, double> nearest(const CapturedEvent& e, std::size_t i, std::size_t j) {
  double best = INFINITY, bx = 0, by = 0;
  for (int ky = -1; ky <= 1; ++ky)
    for (int kx = -2; kx <= 2; ++kx) {
      const double x = e.start.x[j] + kx * L + ky * e.start.box_offset;
      const double y = e.start.y[j] + ky * L;
      const double dx = x - e.start.x[i], dy = y - e.start.y[i];
      if (dx * dx + dy * dy < best) {
        best = dx * dx + dy * dy;
        bx = dx;
        by = dy;
      }
    }
  return {bx, by};
}

// Expected D2_min: |delta|^2 (n - s^T Y^-1 s) for the moved disk (every one of its n
// neighbour vectors changes by -delta, s their sum), |delta|^2 (1 - v^T Y^-1 v) for a
// neighbour of it (one vector v changes), 0 for every other disk.
std::vector<double> expected_d2min(const Synthetic& s) {
  const CapturedEvent& e = s.e;
  const std::size_t n = e.start.x.size();
  const double d2 = s.dx * s.dx + s.dy * s.dy;
  std::vector<double> out(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    double yxx = 0, yxy = 0, yyy = 0, sx = 0, sy = 0, vx = 0, vy = 0;
    int count = 0;
    bool next_to_moved = false;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i)
        continue;
      const auto [dx, dy] = nearest(e, i, j);
      if (dx * dx + dy * dy >= radius * radius)
        continue;
      yxx += dx * dx;
      yxy += dx * dy;
      yyy += dy * dy;
      sx += dx;
      sy += dy;
      ++count;
      if (j == s.moved) {
        next_to_moved = true;
        vx = dx;
        vy = dy;
      }
    }
    const double det = yxx * yyy - yxy * yxy;
    const auto form = [&](double ax, double ay) {
      return (ax * (yyy * ax - yxy * ay) + ay * (-yxy * ax + yxx * ay)) / det;
    };
    if (i == s.moved)
      out[i] = d2 * (count - form(sx, sy));
    else if (next_to_moved)
      out[i] = d2 * (1 - form(vx, vy));
  }
  return out;
}

} // namespace

TEST_CASE("D2_min and the participating set of an affine shear plus one displaced disk, across "
          "the periodic and Lees-Edwards boundaries") {
  for (const bool wrapped : {false, true}) {
    CAPTURE(wrapped);
    const Synthetic s = make(wrapped);
    // The construction reaches across both boundaries.
    REQUIRE(s.e.start.y[s.moved] + s.dy > L / 2);
    REQUIRE(s.e.start.x[s.moved] + radius > L / 2);
    const DiskField f = event_field(s.e, radius);
    const std::vector<double> want = expected_d2min(s);
    std::size_t nonzero = 0;
    double smallest = INFINITY;
    for (std::size_t k = 0; k < want.size(); ++k) {
      CAPTURE(k);
      REQUIRE(std::isfinite(f.d2min[k]));
      if (want[k] == 0) {
        // Round-off of coordinates below L = 12 (about 1e-15 each), squared, over ~8
        // neighbours: far below 1e-20 d0^2, against |delta|^2 = 0.57 for a displaced vector.
        CHECK(f.d2min[k] < 1e-20);
      } else {
        ++nonzero;
        smallest = std::min(smallest, want[k]);
        // A 2 x 2 solve and sums of ~8 terms: relative round-off well below 1e-9.
        CHECK(f.d2min[k] == doctest::Approx(want[k]).epsilon(1e-9));
      }
      // The non-affine displacement: zero but for the displaced disk, whose is delta.
      const bool moved = k == s.moved;
      CHECK(std::abs(f.ux[k] - (moved ? s.dx : 0.0)) < 1e-12);
      CHECK(std::abs(f.uy[k] - (moved ? s.dy : 0.0)) < 1e-12);
    }
    // The displaced disk and its neighbours within the radius (several across the boundaries).
    CHECK(nonzero >= 5);
    const Extent x = participating_extent(s.e, f.d2min, 0.5 * smallest);
    CHECK(x.count == static_cast<std::int64_t>(nonzero));
    // The set sits around the corner: its centre is within the radius of the moved disk's start
    // position (nearest image), and its extent is that of a neighbourhood, not of the box.
    const auto [cx, cy] = std::pair{x.cx, x.cy};
    Box b{.length = L, .offset = s.e.start.box_offset};
    double dx = cx - s.e.start.x[s.moved], dy = cy - s.e.start.y[s.moved];
    b.minimum_image(dx, dy);
    CHECK(std::hypot(dx, dy) < radius);
    CHECK(x.rg < radius);
    CHECK(x.major >= x.minor);
  }
}

TEST_CASE("a pure affine shear of the box has D2_min zero and no non-affine displacement") {
  Synthetic s = make(true);
  // Undo the localized displacement: the end frame is the affine image of the start.
  Box end{.length = L, .offset = s.e.end.box_offset};
  double x = s.e.start.x[s.moved] + s.dgamma * s.e.start.y[s.moved], y = s.e.start.y[s.moved];
  end.wrap(x, y);
  s.e.end.x[s.moved] = x;
  s.e.end.y[s.moved] = y;
  const DiskField f = event_field(s.e, radius);
  for (std::size_t k = 0; k < f.d2min.size(); ++k) {
    CHECK(f.d2min[k] < 1e-20);
    CHECK(std::abs(f.ux[k]) < 1e-12);
  }
}

TEST_CASE("the cluster is the largest set of participating disks linked by start contacts") {
  CapturedEvent e;
  e.box_length = 20;
  // Six disks on a line, 1 apart; two more far away.
  for (int k = 0; k < 8; ++k) {
    e.start.x.push_back(k < 6 ? -3.0 + k : 6.0 + (k - 6));
    e.start.y.push_back(k < 6 ? 0.0 : 5.0);
  }
  e.start.ci = {0, 1, 2, 3, 4, 6};
  e.start.cj = {1, 2, 3, 4, 5, 7};
  // Participating: 0, 1, 2 (linked), 4, 5 (linked; 3 between them is not), 6, 7 (linked).
  const std::vector<double> d2 = {5, 5, 5, 0, 9, 9, 1, 1};
  const Extent all = participating_extent(e, d2, 0.5);
  CHECK(all.count == 7);
  const Extent c = cluster_extent(e, d2, 0.5);
  CHECK(c.count == 3);
  CHECK(c.cx == doctest::Approx(-2.0)); // disks 0, 1, 2
  CHECK(c.cy == doctest::Approx(0.0));
  CHECK(c.major == doctest::Approx(std::sqrt(2.0 / 3.0))); // x = -1, 0, 1 about the centre
  CHECK(c.minor == doctest::Approx(0.0));
  // A tie of two sets of two: the one holding the most strained disk (4 or 5).
  const std::vector<double> tie = {5, 5, 0, 0, 9, 9, 0, 0};
  const Extent t = cluster_extent(e, tie, 0.5);
  CHECK(t.count == 2);
  CHECK(t.cx == doctest::Approx(1.5));
  CHECK(cluster_extent(e, std::vector<double>(8, 0.0), 0.5).count == 0);
}

TEST_CASE("contacts opened, closed and slid are set differences of the pair lists") {
  CapturedEvent e;
  e.start.ci = {0, 1, 2, 5};
  e.start.cj = {1, 2, 3, 9};
  e.end.ci = {0, 2, 4};
  e.end.cj = {1, 3, 7};
  e.slid_i = {0, 4};
  e.slid_j = {1, 7};
  const ContactChanges c = contact_changes(e);
  CHECK(c.at_start == 4);
  CHECK(c.at_end == 3);
  CHECK(c.opened == 2); // (1,2) and (5,9)
  CHECK(c.closed == 1); // (4,7)
  CHECK(c.slid == 2);
}

TEST_CASE("the noise floor is the quantile of D2_min over the smallest events") {
  const std::vector<double> sizes = {5.0, 1.0, 3.0, 2.0};
  std::vector<std::vector<double>> d2 = {{100, 200}, {0, 1, 2, 3, 4}, {50}, {60, 70}};
  // The smallest quarter is one event (S = 1): its values 0..4, median 2, maximum 4.
  CHECK(noise_floor(sizes, d2, 0.25, 0.5) == doctest::Approx(2.0));
  CHECK(noise_floor(sizes, d2, 0.25, 1.0) == doctest::Approx(4.0));
  // Half: S = 1 and 2, values 0..4, 60, 70: the maximum is 70.
  CHECK(noise_floor(sizes, d2, 0.5, 1.0) == doctest::Approx(70.0));
  d2[1].push_back(NAN); // a disk without a fit does not count
  CHECK(noise_floor(sizes, d2, 0.25, 1.0) == doctest::Approx(4.0));
}
