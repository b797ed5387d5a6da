#include "systems/event_capture.hpp"

#include <algorithm>
#include <cmath>

namespace av::sys {
namespace {

template <class T> void copy_column(Column<T>& to, const Column<T>& from) {
  to.assign(from.begin(), from.end()); // keeps its capacity once grown: no allocation per step
}

void copy_frame(RawFrame& r, const World& w) {
  const ParticleStore& p = w.particles;
  const ContactStore& c = w.contacts;
  r.box = w.box;
  copy_column(r.x, p.x);
  copy_column(r.y, p.y);
  copy_column(r.vx, p.vx);
  copy_column(r.vy, p.vy);
  copy_column(r.omega, p.omega);
  copy_column(r.overlap, c.overlap);
  copy_column(r.sliding, c.sliding);
  // The particle order and the pair list change only at a rebuild.
  if (r.rebuilds != w.neighbor.rebuilds) {
    copy_column(r.tag, p.tag);
    copy_column(r.ci, c.i);
    copy_column(r.cj, c.j);
    r.rebuilds = w.neighbor.rebuilds;
  }
  r.valid = true;
}

std::uint64_t pair_key(std::uint32_t a, std::uint32_t b) {
  const auto lo = std::min(a, b), hi = std::max(a, b);
  return (static_cast<std::uint64_t>(lo) << 32) | hi;
}

// The slots of `r`'s layout flagged in `flags`, as tag-pair keys.
void flush_slid(const Column<std::uint8_t>& flags, const RawFrame& r,
                std::vector<std::uint64_t>& out) {
  for (std::size_t s = 0; s < flags.size(); ++s)
    if (flags[s])
      out.push_back(pair_key(r.tag[r.ci[s]], r.tag[r.cj[s]]));
}

void start_drop(CaptureState& c, const World& w) {
  std::swap(c.start, c.prev); // the state before the first drop step (invalid if not kept)
  c.slid.clear();
  c.slid_slot.assign(w.contacts.size(), 0);
}

void accumulate_slid(CaptureState& c, const World& w) {
  const Column<std::uint8_t>& s = w.contacts.sliding;
  if (s.size() != c.slid_slot.size()) // a rebuild: another slot layout (prev holds the old one)
    return;
  for (std::size_t k = 0; k < s.size(); ++k)
    c.slid_slot[k] |= s[k];
}

} // namespace

EventFrame to_frame(const RawFrame& r, const EventFrame* near) {
  const std::size_t n = r.x.size();
  EventFrame f;
  const Box& b = r.box;
  f.step = b.step;
  f.strain = b.strain;
  f.time = b.time;
  f.box_offset = b.offset - std::floor(b.offset / b.length) * b.length;
  Box reduced = b;
  reduced.offset = f.box_offset;
  for (auto* v : {&f.x, &f.y, &f.vx, &f.vy, &f.omega})
    v->resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t t = r.tag[k];
    double x = r.x[k], y = r.y[k];
    reduced.wrap(x, y);
    if (near) {
      double dx = x - near->x[t], dy = y - near->y[t];
      reduced.minimum_image(dx, dy);
      x = near->x[t] + dx;
      y = near->y[t] + dy;
    }
    f.x[t] = x;
    f.y[t] = y;
    f.vx[t] = r.vx[k];
    f.vy[t] = r.vy[k];
    f.omega[t] = r.omega.empty() ? 0.0 : r.omega[k];
  }
  std::vector<std::uint64_t> keys;
  std::vector<std::uint8_t> slide;
  for (std::size_t s = 0; s < r.overlap.size(); ++s)
    if (r.overlap[s] > 0)
      keys.push_back((pair_key(r.tag[r.ci[s]], r.tag[r.cj[s]]) << 1) |
                     (r.sliding.empty() ? 0u : r.sliding[s]));
  std::sort(keys.begin(), keys.end());
  for (const std::uint64_t k : keys) {
    f.ci.push_back(static_cast<std::int64_t>(k >> 33));
    f.cj.push_back(static_cast<std::int64_t>((k >> 1) & 0xffffffffu));
    f.sliding.push_back(static_cast<std::int64_t>(k & 1u));
  }
  return f;
}

double event_bytes_estimate(std::int64_t n, double contacts) {
  // Two frames of five particle columns and three contact columns (int64), and the slid pairs
  // (at most every contact: two int64 each).
  return 2.0 * (static_cast<double>(n) * 5 * 8 + contacts * 3 * 8) + contacts * 2 * 8;
}

void prime_capture(CaptureState& c, const AvalancheTracker& total, const World& w) {
  c.was_in_drop = total.state().in_drop;
  c.start.valid = false;
  if (!c.was_in_drop && w.box.strain > c.params.steady_from)
    copy_frame(c.prev, w);
  else
    c.prev.valid = false;
}

void capture_events(CaptureState& c, const AvalancheTracker& total, const World& w) {
  const CaptureParams& p = c.params;
  const AvalancheTracker::State& t = total.state();
  const bool began = t.in_drop && t.drop_steps == 1;
  const bool ended = c.was_in_drop && !t.in_drop;
  c.was_in_drop = t.in_drop;

  if (t.in_drop && !began && c.start.valid) {
    if (w.contacts.size() != c.slid_slot.size() || c.prev.rebuilds != w.neighbor.rebuilds) {
      // A rebuild re-sorted the slots this step: keep what slid in the old layout by pair.
      flush_slid(c.slid_slot, c.prev, c.slid);
      c.slid_slot.assign(w.contacts.size(), 0);
    }
    accumulate_slid(c, w);
  }
  if (began) {
    start_drop(c, w);
    if (c.start.valid)
      accumulate_slid(c, w);
  }
  if (ended && c.start.valid && c.prev.valid) {
    const std::vector<AvalancheRecord>& done = total.pending();
    // The tracker recorded the event if it started in the steady state.
    if (!done.empty() && done.back().start_strain == t.start_strain &&
        done.back().size >= p.min_size) {
      const AvalancheRecord& rec = done.back();
      const auto window = static_cast<std::int64_t>(std::floor(rec.start_strain));
      if (window != c.window) {
        c.window = window;
        c.window_events = 0;
        c.window_bytes = 0;
      }
      CapturedEvent e;
      e.start_strain = rec.start_strain;
      e.size = rec.size;
      e.duration = rec.duration;
      e.box_length = w.box.length;
      flush_slid(c.slid_slot, c.prev, c.slid);
      std::sort(c.slid.begin(), c.slid.end());
      c.slid.erase(std::unique(c.slid.begin(), c.slid.end()), c.slid.end());
      for (const std::uint64_t k : c.slid) {
        e.slid_i.push_back(static_cast<std::int64_t>(k >> 32));
        e.slid_j.push_back(static_cast<std::int64_t>(k & 0xffffffffu));
      }
      e.start = to_frame(c.start, nullptr);
      e.end = to_frame(c.prev, &e.start);
      const double bytes = static_cast<double>(event_bytes(e));
      const bool over_events = p.events_per_strain > 0 && c.window_events >= p.events_per_strain;
      const bool over_bytes = p.bytes_per_strain > 0 && c.window_bytes + bytes > p.bytes_per_strain;
      if (over_events || over_bytes) {
        ++c.skipped;
      } else {
        ++c.window_events;
        c.window_bytes += bytes;
        c.ready.push_back(std::move(e));
      }
    }
    c.start.valid = false;
  }
  // The copy this step's state may be needed as: the start of a drop beginning next step (a
  // start in the steady state, in a unit of strain whose caps are not reached), or the end of
  // the current one.
  const auto here = static_cast<std::int64_t>(std::floor(w.box.strain));
  const bool capped =
      here == c.window && p.events_per_strain > 0 && c.window_events >= p.events_per_strain;
  const bool wanted = t.in_drop ? c.start.valid : (w.box.strain > p.steady_from && !capped);
  if (wanted)
    copy_frame(c.prev, w);
  else
    c.prev.valid = false;
}

} // namespace av::sys
