// Event capture (analysis.capture_min_size) through whole runs: the captured frames are the
// states at the event's start and end steps, capture changes nothing else in the run file and
// is not scheduled when off, and a restart cuts /events back to its checkpoint.
#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <hdf5.h>

#include "app/run_command.hpp"
#include "engine/box.hpp"
#include "engine/h5.hpp"
#include "engine/run_reader.hpp"
#include "engine/scene.hpp"
#include "support/run_files.hpp"
#include "systems/plan.hpp"

using namespace av;
using namespace av::test;

namespace {

// Every steady-state avalanche of the checkpointed scene is captured (S > 0 always).
const std::string capture_all = "analysis.capture_min_size=1e-30";

app::RunSummary run_scene_file(const std::string& scene, const std::string& out,
                               std::vector<std::string> overrides,
                               const std::string& restart = "") {
  app::RunOptions o;
  o.scene_path = restart.empty() ? scene : "";
  o.restart = restart;
  o.output = restart.empty() ? out : "";
  o.threads = 1;
  o.progress = false;
  o.quiet = true;
  o.overrides = std::move(overrides);
  return app::run(o);
}

std::vector<CapturedEvent> events_of(const std::string& path) {
  const Run run = read_run(path);
  h5::Handle f = h5::open_file(path);
  std::vector<CapturedEvent> out;
  for (const std::string& name : run.events)
    out.push_back(read_event(f.get(), name));
  return out;
}

Snapshot final_snapshot(const std::string& path) {
  const Run run = read_run(path);
  REQUIRE(!run.snapshots.empty());
  h5::Handle f = h5::open_file(path);
  return read_snapshot(f.get(), run.snapshots.back());
}

// A snapshot's contacts as the event frames hold them: pairs by tag with i < j, sorted.
struct Pairs {
  std::vector<std::int64_t> i, j, sliding;
};
Pairs sorted_pairs(const Snapshot& s) {
  std::vector<std::tuple<std::int64_t, std::int64_t, std::int64_t>> v;
  for (std::size_t k = 0; k < s.ci.size(); ++k)
    v.emplace_back(std::min(s.ci[k], s.cj[k]), std::max(s.ci[k], s.cj[k]), s.sliding[k]);
  std::sort(v.begin(), v.end());
  Pairs p;
  for (const auto& [a, b, c] : v) {
    p.i.push_back(a);
    p.j.push_back(b);
    p.sliding.push_back(c);
  }
  return p;
}

} // namespace

TEST_CASE("the first captured avalanche's frames are the states at its start and end steps") {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TempDir dir("events_frames");
  const std::string scene = dir.write("scene.toml", checkpointed_scene);
  const std::string cap = dir.file("capture.h5");
  run_scene_file(scene, cap, {capture_all});
  const std::vector<CapturedEvent> events = events_of(cap);
  REQUIRE(events.size() > 3);
  const CapturedEvent& e = events.front();
  const SceneConfig s = load_scene(scene);
  // The first steady-state event of the catalogue, the same numbers.
  const auto starts = read_dataset<double>(cap, "avalanches/total/start_strain");
  const auto sizes = read_dataset<double>(cap, "avalanches/total/size");
  REQUIRE(!starts.empty());
  CHECK(e.start_strain == starts.front());
  CHECK(e.size == sizes.front());
  CHECK(e.start.strain == e.start_strain);
  CHECK(e.end.step - e.start.step == std::llround(e.duration / s.shear.strain_step));
  CHECK(e.start.strain > s.shear.steady_from);

  // The same scene run to the start step, and to the end step, without capture: their final
  // snapshots are the states there.
  const std::string at_start = dir.file("start.h5"), at_end = dir.file("end.h5");
  run_scene_file(scene, at_start, {"shear.steps=" + std::to_string(e.start.step)});
  run_scene_file(scene, at_end, {"shear.steps=" + std::to_string(e.end.step)});
  const Snapshot a = final_snapshot(at_start), b = final_snapshot(at_end);
  REQUIRE(a.step == static_cast<double>(e.start.step));
  REQUIRE(b.step == static_cast<double>(e.end.step));

  // Start: the snapshot's own numbers, bit for bit (both wrap positions the same way).
  CHECK(e.start.x == a.x);
  CHECK(e.start.y == a.y);
  CHECK(e.start.vx == a.vx);
  CHECK(e.start.vy == a.vy);
  CHECK(e.start.omega == a.omega);
  CHECK(e.start.box_offset == a.box_offset);
  const Pairs pa = sorted_pairs(a);
  CHECK(e.start.ci == pa.i);
  CHECK(e.start.cj == pa.j);
  CHECK(e.start.sliding == pa.sliding);

  // End: velocities and contacts bit for bit; positions are the images nearest the start,
  // which wrapped back give the snapshot's to the round-off of one addition of numbers below
  // L (~1e-15 d0; 1e-12 d0 absolute leaves room and is far below any displacement).
  CHECK(e.end.vx == b.vx);
  CHECK(e.end.vy == b.vy);
  CHECK(e.end.omega == b.omega);
  CHECK(e.end.box_offset == b.box_offset);
  const Pairs pb = sorted_pairs(b);
  CHECK(e.end.ci == pb.i);
  CHECK(e.end.cj == pb.j);
  CHECK(e.end.sliding == pb.sliding);
  const Box end{.length = b.box_length, .offset = b.box_offset};
  double worst = 0, moved = 0;
  for (std::size_t k = 0; k < b.x.size(); ++k) {
    double x = e.end.x[k], y = e.end.y[k];
    end.wrap(x, y);
    double dx = x - b.x[k], dy = y - b.y[k];
    end.minimum_image(dx, dy); // a disk exactly on the wrap line may land on either side
    worst = std::max(worst, std::hypot(dx, dy));
    moved = std::max(moved, std::hypot(e.end.x[k] - e.start.x[k], e.end.y[k] - e.start.y[k]));
  }
  CHECK(worst < 1e-12);
  // Unwrapped: no displacement jumps by a box length.
  CHECK(moved < 0.5 * b.box_length);
  CHECK(moved > 0);
}

TEST_CASE("capture off: nothing scheduled, and the run file is the one capture leaves but "
          "for /events") {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TempDir dir("events_off");
  const std::string scene = dir.write("scene.toml", checkpointed_scene);
  const SceneConfig off = load_scene(scene);
  const SceneConfig on = load_scene(scene, std::vector<std::string>{capture_all});
  const auto names = [](const sys::Plan& p) {
    std::set<std::string> n;
    for (const SystemEntry& s : p.systems)
      n.insert(s.name);
    return n;
  };
  const Derived d = derive(off);
  const auto plan_off = names(sys::make_plan(off, d, nullptr));
  const auto plan_on = names(sys::make_plan(on, d, nullptr));
  CHECK(plan_off.count("event_capture") == 0);
  CHECK(plan_on.count("event_capture") == 1);
  CHECK(plan_on.size() == plan_off.size() + 1); // event_output needs a file
  CHECK(!sys::make_plan(off, d, nullptr).state->capture);

  const std::string a = dir.file("off.h5"), b = dir.file("on.h5");
  run_scene_file(scene, a, {});
  run_scene_file(scene, b, {capture_all});
  CHECK(read_run(a).events.empty());
  REQUIRE(!read_run(b).events.empty());
  // Everything but /events, the key itself (and the scene text holding it), the checkpoint's
  // count of events and the CRC-32 over the checkpoint's attributes, which covers that count.
  const std::set<std::string> skip = {"output.path", "scene_toml", "analysis.capture_min_size"};
  const Contents ca = contents(a, skip), cb = contents(b, skip);
  const auto ignored = [](const std::string& k) {
    return k.rfind("events", 0) == 0 || k == "checkpoint@file.events" ||
           k == "checkpoint@crc32_attributes";
  };
  std::size_t compared = 0;
  for (const auto& [k, v] : cb) {
    if (ignored(k))
      continue;
    CAPTURE(k);
    const auto it = ca.find(k);
    REQUIRE(it != ca.end());
    CHECK(it->second == v);
    ++compared;
  }
  for (const auto& [k, v] : ca)
    if (!ignored(k))
      CHECK_MESSAGE(cb.count(k) == 1, k);
  CHECK(compared > 100);                          // series, catalogues, snapshots, checkpoint
  CHECK(ca.count("checkpoint@file.events") == 0); // what a checkpoint held before captures
}

TEST_CASE("a restart cuts /events back to its checkpoint and captures the rest again") {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TempDir dir("events_restart");
  const std::string scene = dir.write("scene.toml", checkpointed_scene);
  const std::string full = dir.file("full.h5"), part = dir.file("part.h5");
  run_scene_file(scene, full, {capture_all});
  run_scene_file(scene, part, {capture_all, "shear.steps=1500"});
  run_scene_file("", "", {"shear.steps=3000"}, part);
  const auto want = events_of(full), got = events_of(part);
  // An event in progress at the checkpoint (step 1500: its first drop step at or before it, its
  // last at or after it) is not captured after the restart: its start frame is not part of
  // the checkpoint. Every other one is, the same numbers.
  const auto across = std::count_if(want.begin(), want.end(), [](const CapturedEvent& e) {
    return e.start.step < 1500 && e.end.step >= 1500;
  });
  CHECK(got.size() + static_cast<std::size_t>(across) == want.size());
  std::size_t k = 0;
  for (const CapturedEvent& w : want) {
    if (w.start.step < 1500 && w.end.step >= 1500)
      continue;
    REQUIRE(k < got.size());
    const CapturedEvent& g = got[k++];
    CHECK(g.start.step == w.start.step);
    CHECK(g.end.step == w.end.step);
    CHECK(g.size == w.size);
    CHECK(g.start.x == w.start.x);
    CHECK(g.end.vx == w.end.vx);
    CHECK(g.slid_i == w.slid_i);
  }
  CHECK(k == got.size());
  CHECK(int_attr(part, "events", "count") == static_cast<std::int64_t>(got.size()));
}
