// Resource checks before a run starts (issue 12): the estimate from the scene alone against a
// packed world's real columns, and the refusals (memory, disk, index types) each naming its key.
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include <doctest/doctest.h>

#include "app/resources.hpp"
#include "support/scene_runner.hpp"

using namespace av;

namespace {

std::string refusal(const SceneConfig& s, const app::MachineResources& m, std::string* key) {
  try {
    app::check_resources(s, derive(s), m);
  } catch (const SceneError& e) {
    *key = e.key();
    return e.what();
  }
  return "";
}

app::MachineResources roomy() {
  app::MachineResources m;
  m.memory_bytes = m.disk_free_bytes = std::numeric_limits<double>::infinity();
  return m;
}

} // namespace

TEST_CASE("the estimate from the scene matches a packed and sheared world's columns") {
  for (const double mu : {0.0, 0.1}) {
    CAPTURE(mu);
    const SceneConfig s = test::small_scene(1024, mu);
    World w = test::packed(s);
    test::advance(s, w, 200);
    const double n = static_cast<double>(w.particles.size());
    const double world =
        static_cast<double>(w.particles.bytes() + w.contacts.bytes() + bytes_of(w.neighbor.x_ref) +
                            bytes_of(w.neighbor.y_ref));
    const app::ResourceEstimate e = app::estimate_resources(s, derive(s));
    const double pairs = static_cast<double>(w.contacts.size()) / n;
    INFO("pairs per disk: estimated ", e.pairs_per_particle, ", counted ", pairs);
    INFO("world bytes per disk: estimated ", e.world_bytes / n, ", held ", world / n);
    // An estimate, meant to err on the safe side: at least what the stores hold, not far above.
    CHECK(e.pairs_per_particle >= pairs);
    CHECK(e.pairs_per_particle <= 1.25 * pairs);
    CHECK(e.world_bytes >= world);
    CHECK(e.world_bytes <= 1.35 * world);
    // The peak adds the copies and transients on top of the world.
    CHECK(e.memory_bytes > e.world_bytes + 2 * 93 * n);
  }
}

TEST_CASE("the disk estimate counts the cadences; a restart needs only what is left") {
  SceneConfig s = test::small_scene(4096, 0.1);
  s.shear.strain_end = 1.0;
  s.output.series_every = 100;
  s.output.snapshot_every = 0.1;
  const Derived d = derive(s);
  const app::ResourceEstimate fresh = app::estimate_resources(s, d);
  CHECK(fresh.snapshots == 11); // every 0.1 of strain, and the final one
  CHECK(fresh.series_bytes == doctest::Approx((10000.0 / 100 + 1) * 80));
  CHECK(fresh.snapshot_bytes > 11 * 4096 * 56.0);
  CHECK(fresh.checkpoint_bytes > 2 * 4096 * 2 * 93.0);
  const app::ResourceEstimate late = app::estimate_resources(s, d, 8000);
  CHECK(late.snapshots == 3);
  CHECK(late.disk_bytes() < fresh.disk_bytes() / 2);
}

TEST_CASE("captured events count as their MiB cap over the steady strain left") {
  SceneConfig s = test::small_scene(4096, 0.1);
  s.shear.strain_end = 1.0;
  s.shear.steady_from = 0.25;
  const Derived d = derive(s);
  const app::ResourceEstimate off = app::estimate_resources(s, d);
  CHECK(off.event_bytes == 0);
  s.analysis.capture_min_size = 1e-4;
  s.analysis.capture_mib_per_strain = 8;
  const app::ResourceEstimate on = app::estimate_resources(s, d);
  // 0.75 of steady strain at 8 MiB a unit.
  CHECK(on.event_bytes == doctest::Approx(0.75 * 8 * 1024 * 1024));
  CHECK(on.disk_bytes() == doctest::Approx(off.disk_bytes() + on.event_bytes));
  CHECK(on.memory_bytes > off.memory_bytes + 2 * 4096 * 44.0); // the two frames of the capture
  // From step 5000 (strain 0.5 at strain step 1e-4) half of it is left.
  CHECK(app::estimate_resources(s, d, 5000).event_bytes == doctest::Approx(0.5 * 8 * 1024 * 1024));
  s.analysis.capture_mib_per_strain = 0; // no cap: not bounded, not counted
  const app::ResourceEstimate open = app::estimate_resources(s, d);
  CHECK(open.event_bytes == 0);
  CHECK(!open.events_capped);
}

TEST_CASE("runs that cannot fit are refused naming the key") {
  std::string key;
  SceneConfig s = test::small_scene(1024, 0.1);

  app::MachineResources small = roomy();
  small.memory_bytes = 24e9;
  small.memory_source = "this machine";
  s.particles.n = 300'000'000;
  const std::string memory = refusal(s, small, &key);
  CHECK(key == "particles.n");
  CHECK(memory.find("needs about") != std::string::npos);
  CHECK(memory.find("GiB of memory, this machine has 22.4 GiB") != std::string::npos);
  CHECK(refusal(s, roomy(), &key).empty());

  s.particles.n = 5'000'000'000;
  CHECK(refusal(s, roomy(), &key).find("32-bit particle index") != std::string::npos);
  CHECK(key == "particles.n");
  s.particles.n = 2'000'000'000; // fits the particle index, not the pair slots
  CHECK(refusal(s, roomy(), &key).find("32-bit pair index") != std::string::npos);

  s.particles.n = 4096;
  s.output.snapshot_every = 0.01;
  app::MachineResources disk = roomy();
  disk.disk_free_bytes = 1e6;
  disk.disk_where = "/scratch";
  const std::string full = refusal(s, disk, &key);
  CHECK(key == "output.path");
  CHECK(full.find("the run file needs about") != std::string::npos);
  CHECK(full.find("101 snapshots") != std::string::npos);
  CHECK(full.find("/scratch has 977 KiB free") != std::string::npos);
}

TEST_CASE("this machine: memory and free space are read") {
  const app::MachineResources m =
      app::machine_resources((std::filesystem::temp_directory_path() / "x.h5").string());
  CHECK(m.memory_bytes > 1e8);
  CHECK(std::isfinite(m.memory_bytes));
  CHECK(m.disk_free_bytes > 0);
}
