// Checkpoint and restart (issue 6): a restarted run is bitwise identical to an uninterrupted one;
// a run killed with SIGKILL stays readable and restartable; SIGINT/SIGTERM checkpoint and stop.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <doctest/doctest.h>
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include "app/run_command.hpp"
#include "engine/checkpoint.hpp"
#include "engine/h5.hpp"
#include "engine/scene.hpp"
#include "support/run_files.hpp"
#include "support/scene_runner.hpp"

namespace fs = std::filesystem;
using namespace av;
using namespace av::test;

namespace {

app::RunOptions options(const std::string& out, int threads = 1) {
  app::RunOptions o;
  o.output = out;
  o.threads = threads;
  o.progress = false;
  o.quiet = true;
  return o;
}

app::RunSummary run_fresh(const std::string& scene, const std::string& out,
                          std::vector<std::string> overrides, int threads = 1) {
  app::RunOptions o = options(out, threads);
  o.scene_path = scene;
  o.overrides = std::move(overrides);
  return app::run(o);
}

app::RunSummary run_restart(const std::string& file, std::vector<std::string> overrides,
                            int threads = 1) {
  app::RunOptions o = options("", threads);
  o.restart = file;
  o.overrides = std::move(overrides);
  return app::run(o);
}

} // namespace

TEST_CASE("a restarted run is bitwise identical to an uninterrupted one") {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TempDir dir("bitwise");
  const std::string scene = dir.write("scene.toml", checkpointed_scene);
  const std::string full = dir.file("full.h5"), part = dir.file("part.h5");

  SUBCASE("one rate, online spectrum, snapshots, rebuilds and avalanches across the restart") {
    // 2K steps at once against K, restart, K.
    run_fresh(scene, full, {"shear.steps=3000"});
    run_fresh(scene, part, {"shear.steps=1500"});
    CHECK(int_attr(part, "/", "complete") == 1);
    const app::RunSummary second = run_restart(part, {"shear.steps=3000"});
    CHECK(second.first_step == 1500);
    CHECK(second.steps == 1500);
    CHECK(second.rebuilds > 0);
    check_identical(full, part);
    CHECK(int_attr(part, "/", "run.restarts") == 1);
    CHECK(int_attr(part, "/", "complete") == 1);
    // Avalanches on both sides of the restart point (strain 0.15).
    const auto starts = read_dataset<double>(full, "avalanches/total/start_strain");
    CHECK(std::count_if(starts.begin(), starts.end(), [](double g) { return g < 0.15; }) > 3);
    CHECK(std::count_if(starts.begin(), starts.end(), [](double g) { return g > 0.15; }) > 3);
  }
  SUBCASE("two-rate protocol, restart before the switch, more threads after it") {
    const std::vector<std::string> fast = {"shear.transient_strain_step=4e-4",
                                           "shear.transient_strain=0.2", "shear.steady_from=0.2"};
    auto with = [&](std::string steps) {
      std::vector<std::string> v = fast;
      v.push_back("shear.steps=" + steps);
      return v;
    };
    run_fresh(scene, full, with("2000"));
    run_fresh(scene, part, with("400"));
    run_restart(part, {"shear.steps=2000"}, 2);
    check_identical(full, part);
  }
  SUBCASE("a finished run extended twice") {
    run_fresh(scene, full, {"shear.steps=3000"});
    run_fresh(scene, part, {"shear.steps=1000"});
    run_restart(part, {"shear.steps=2200"});
    run_restart(part, {"shear.steps=3000"});
    check_identical(full, part);
    CHECK(int_attr(part, "/", "run.restarts") == 2);
  }
}

TEST_CASE("a restart may change the run's length, not its physics") {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TempDir dir("refuse");
  const std::string part = dir.file("part.h5");
  run_fresh(dir.write("scene.toml", checkpointed_scene), part, {"shear.steps=600"});
  auto key_of = [&](std::vector<std::string> ov) -> std::string {
    try {
      run_restart(part, std::move(ov));
    } catch (const SceneError& e) {
      return e.key();
    }
    return "no error";
  };
  CHECK(key_of({"contact.mu=0.2"}) == "contact.mu");
  CHECK(key_of({"output.series_every=5"}) == "output.series_every");
  CHECK(key_of({"shear.steps=300"}) == "shear.steps"); // before the checkpoint
  // The refusals left the file as it was.
  CHECK(int_attr(part, "/", "complete") == 1);
  CHECK(read_dataset<std::int64_t>(part, "series/step").back() == 600);
}

TEST_CASE("a run killed with SIGKILL is readable and restarts to the uninterrupted result") {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TempDir dir("sigkill");
  const std::string scene = dir.write("scene.toml", checkpointed_scene);
  const std::string full = dir.file("full.h5"), killed = dir.file("killed.h5");
  const std::vector<std::string> common = {"--threads", "1", "--quiet", "--set",
                                           "shear.steps=3000"};
  auto args = [&](std::vector<std::string> head) {
    head.insert(head.end(), common.begin(), common.end());
    return head;
  };
  REQUIRE(run_binary(args({"run", scene, "-o", full})) == 0);

  // Flushes far more often than checkpoints, so the file holds rows past its checkpoint; the
  // kill lands after step 1730, between two write bursts (the checkpoint was at 1500).
  const int status =
      wait_status(spawn(args({"run", scene, "-o", killed, "--set", "output.flush_seconds=1e-4"}),
                        {std::string(app::sigkill_at_step_env) + "=1730"}));
  REQUIRE(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGKILL);

  // Readable as of its last flush: incomplete, series up to past the checkpoint.
  CHECK(int_attr(killed, "/", "complete") == 0);
  CHECK(int_attr(killed, "checkpoint", "box.step") == 1500);
  const auto steps = read_dataset<std::int64_t>(killed, "series/step");
  REQUIRE(!steps.empty());
  CHECK(steps.back() > 1500);
  CHECK(steps.back() <= 1730);
  for (std::size_t k = 1; k < steps.size(); ++k)
    REQUIRE(steps[k] == steps[k - 1] + 10);

  REQUIRE(run_binary({"run", "--restart", killed, "--threads", "1", "--quiet"}) == 0);
  check_identical(full, killed, {"output.flush_seconds"});
}

TEST_CASE("SIGTERM and SIGINT write a checkpoint and stop cleanly") {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  for (const int sig : {SIGTERM, SIGINT}) {
    CAPTURE(sig);
    TempDir dir("signal" + std::to_string(sig));
    const std::string out = dir.file("run.h5");
    // Far longer than the test waits; the signal arrives while it shears.
    const pid_t pid =
        spawn({"run", dir.write("scene.toml", checkpointed_scene), "-o", out, "--threads", "1",
               "--quiet", "--set", "shear.steps=100000000", "--set", "output.checkpoint_every=0"});
    std::this_thread::sleep_for(std::chrono::milliseconds(700));
    kill(pid, sig);
    const int status = wait_status(pid);
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 128 + sig);
    CHECK(int_attr(out, "/", "complete") == 0);
    const std::int64_t at = int_attr(out, "checkpoint", "box.step");
    CHECK(at > 0);
    // The series reaches the checkpoint exactly: the stop flushed everything.
    CHECK(read_dataset<std::int64_t>(out, "series/step").back() == at / 10 * 10);
    const std::string end = "shear.steps=" + std::to_string(at + 1000);
    REQUIRE(run_binary({"run", "--restart", out, "--threads", "1", "--quiet", "--set", end}) == 0);
    CHECK(int_attr(out, "/", "complete") == 1);
    CHECK(read_dataset<std::int64_t>(out, "series/step").back() == (at + 1000) / 10 * 10);
  }
}

TEST_CASE("two-rate protocol: the fast start, then the production strain step") {
  const char* text = R"(
[particles]
n = 64
[contact]
mu = 0.1
[shear]
strain_step = 1e-5
transient_strain_step = 1e-3
transient_strain = 0.5
steady_from = 0.6
strain_end = 0.51
)";
  const SceneConfig s = parse_scene(text);
  CHECK(transient_steps(s) == 500);
  CHECK(total_steps(s) == 500 + 1000);
  CHECK(transient_steps(
            parse_scene(text, std::vector<std::string>{"shear.transient_strain=0",
                                                       "shear.transient_strain_step=0"})) == 0);
  auto key_of = [&](std::vector<std::string> ov) -> std::string {
    try {
      parse_scene(text, ov);
    } catch (const SceneError& e) {
      return e.key();
    }
    return "no error";
  };
  CHECK(key_of({"shear.transient_strain=0.7"}) == "shear.transient_strain"); // > steady_from
  CHECK(key_of({"shear.transient_strain_step=0"}) == "shear.transient_strain_step");

  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TempDir dir("transient");
  const std::string out = dir.file("run.h5");
  const SceneConfig small = parse_scene(text, std::vector<std::string>{"packing.grow_steps=1000",
                                                                       "packing.relax_steps=1000",
                                                                       "output.series_every=500"});
  app::run_scene(small, options(out));
  const auto strain = read_dataset<double>(out, "series/strain");
  const auto step = read_dataset<std::int64_t>(out, "series/step");
  REQUIRE(step == std::vector<std::int64_t>{0, 500, 1000, 1500});
  // The clock is a product, never a sum: exactly these doubles.
  CHECK(strain[1] == 500 * 1e-3);
  CHECK(strain[2] == 500 * 1e-3 + 500 * 1e-5);
  CHECK(strain[3] == 500 * 1e-3 + 1000 * 1e-5);
  CHECK(strain[3] == doctest::Approx(0.51).scale(0).epsilon(1e-15));
  const auto time = read_dataset<double>(out, "series/time");
  for (std::size_t k = 0; k < step.size(); ++k) {
    CHECK(strain[k] == strain_at_step(s, step[k]));
    CHECK(time[k] == doctest::Approx(static_cast<double>(step[k]) * s.shear.dt).epsilon(1e-15));
  }
}

TEST_CASE("the shear clock: strain is step x strain_step, and a strain target stops where "
          "shear.strain_end would") {
  SceneConfig s = parse_scene("[particles]\nn = 32\n[contact]\nmu = 0.1\n[shear]\n"
                              "strain_step = 1e-5\nsteady_from = 0.06\nstrain_end = 0.1\n");
  // Summed, 10000 steps of 1e-5 give 0.09999999999999393; the clock gives the product.
  CHECK(total_steps(s) == 10000);
  CHECK(strain_at_step(s, 10000) == 10000 * 1e-5);
  CHECK(step_at_strain(s, 0.1) == 10000);
  CHECK(step_at_strain(s, 0.05) == 5000);
  CHECK(step_at_strain(s, 0.0) == 0);
  CHECK(step_at_strain(s, std::numeric_limits<double>::infinity()) ==
        std::numeric_limits<std::int64_t>::max());
  CHECK(step_at_strain(s, 1e300) == std::numeric_limits<std::int64_t>::max());
  // With a fast start: inside it the fast step, after it the production step.
  SceneConfig two = s;
  two.shear.transient_strain_step = 1e-3;
  two.shear.transient_strain = 0.05;
  two.shear.steady_from = 0.06;
  two.shear.strain_end = 0.07;
  CHECK(transient_steps(two) == 50);
  CHECK(step_at_strain(two, 0.02) == 20);
  CHECK(step_at_strain(two, 0.07) == total_steps(two));
  CHECK(total_steps(two) == 50 + 2000);
  CHECK(strain_at_step(two, 20) == 20 * 1e-3);
  CHECK(strain_at_step(two, 2050) == 50 * 1e-3 + 2000 * 1e-5);
  SceneConfig still = s;
  still.shear.strain_step = 0;
  still.shear.steps = 10;
  CHECK_THROWS_AS(step_at_strain(still, 0.5), SceneError);

  // Simulation::advance with a strain target stops at exactly the step strain_end = g runs to,
  // and the engine's clock agrees with strain_at_step there, also after a fast start.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TempDir dir("clock");
  for (const SceneConfig* base : {&s, &two}) {
    SceneConfig small = *base;
    small.packing.grow_steps = small.packing.relax_steps = 500;
    small.output.path = dir.file(base == &s ? "one.h5" : "two.h5");
    app::SimulationOptions opt;
    opt.threads = 1;
    opt.quiet = true;
    app::Simulation sim(small, opt);
    const double g = base == &s ? 0.0123 : 0.0612;
    app::Target t;
    t.strain = g;
    sim.advance(t);
    SceneConfig to_g = small;
    to_g.shear.strain_end = g;
    CHECK(sim.world().box.step == total_steps(to_g));
    CHECK(sim.world().box.strain == strain_at_step(small, sim.world().box.step));
    CHECK(sim.world().box.time == sim.world().time_at(sim.world().box.step));
  }
}

TEST_CASE("checkpoint round trip while particles are re-sorted in cell order at rebuilds") {
  // The run loop keeps the particle order; neighbor_configure(cells) permutes every column at
  // rebuilds (tags keep identities). A checkpoint must carry that state too.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TempDir dir("reorder");
  const SceneConfig s = test::small_scene(256, 0.1);
  const Derived d = derive(s);
  World w;
  sys::make_packing(s, d, w);
  sys::prepare_shear(s, w);
  sys::neighbor_configure(w, s.neighbor.skin, sys::ParticleOrder::cells);
  sys::initial_forces(s, w);
  sys::Plan plan = sys::make_plan(s, d, nullptr);
  Schedule steps(plan.systems);
  for (int k = 0; k < 1500; ++k)
    steps.run_step_sequential(w);
  REQUIRE(w.neighbor.rebuilds > 2);
  CHECK_FALSE(std::is_sorted(w.particles.tag.begin(), w.particles.tag.end()));

  auto save = [&](const World& world, const std::string& path) {
    const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(f >= 0);
    write_checkpoint(f, "checkpoint", world, CheckpointExtras{});
    H5Fclose(f);
  };
  save(w, dir.file("k.h5"));
  World r;
  CheckpointExtras x;
  {
    const hid_t f = H5Fopen(dir.file("k.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(f >= 0);
    read_checkpoint(f, "checkpoint", r, x);
    H5Fclose(f);
  }
  CHECK(r.neighbor.reorder);
  sys::Plan plan2 = sys::make_plan(s, d, nullptr);
  Schedule steps2(plan2.systems);
  for (int k = 0; k < 1500; ++k) {
    steps.run_step_sequential(w);
    steps2.run_step_sequential(r);
  }
  save(w, dir.file("a.h5"));
  save(r, dir.file("b.h5"));
  check_identical(dir.file("a.h5"), dir.file("b.h5"), {}, 60);
}

namespace {

// The incidence against the pair list it indexes: p's own slots are [slot_first[p],
// slot_first[p+1]), all with i == p, and incident[incident_first[p]] ..
// incident[incident_first[p+1] - 1] are, ascending, slots with j == p. With both offset arrays
// rising from 0 to the slot count, every slot is listed once in each.
void check_incidence(const ContactStore& c, std::size_t n) {
  REQUIRE(c.slot_first.size() == n + 1);
  REQUIRE(c.incident_first.size() == n + 1);
  REQUIRE(c.incident.size() == c.size());
  CHECK(c.slot_first.front() == 0);
  CHECK(c.slot_first.back() == c.size());
  CHECK(c.incident_first.front() == 0);
  CHECK(c.incident_first.back() == c.size());
  std::size_t wrong = 0;
  for (std::size_t p = 0; p < n; ++p) {
    wrong += c.slot_first[p] > c.slot_first[p + 1];
    wrong += c.incident_first[p] > c.incident_first[p + 1];
    for (std::uint32_t k = c.slot_first[p]; k < c.slot_first[p + 1]; ++k)
      wrong += c.i[k] != p;
    for (std::uint32_t s = c.incident_first[p]; s < c.incident_first[p + 1]; ++s)
      wrong += c.j[c.incident[s]] != p ||
               (s > c.incident_first[p] && c.incident[s - 1] >= c.incident[s]);
  }
  CHECK(wrong == 0);
}

std::vector<std::uint32_t> stored_first(const std::string& path) {
  h5::Handle f = h5::open_file(path);
  return h5::read_dataset<std::uint32_t>(f.get(), usable_checkpoint(f.get()) + "/contacts/first");
}

} // namespace

TEST_CASE("checkpoint: the two incidence offset arrays keep their stored layout, one dataset") {
  // ContactStore's slot_first and incident_first were one column `first` (both, 2n + 2 entries);
  // a checkpoint still stores them so, and a file an older engine wrote reads into both.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TempDir dir("incidence_layout");
  const std::string old = unpack_old_format_run(dir, "old.h5");
  World w;
  CheckpointExtras x;
  {
    h5::Handle f = h5::open_file(old);
    read_checkpoint(f.get(), usable_checkpoint(f.get()), w, x);
  }
  const std::size_t n = w.particles.size();
  REQUIRE(n > 0);
  REQUIRE(w.contacts.size() > 0);
  check_incidence(w.contacts, n);
  const std::vector<std::uint32_t> first = stored_first(old);
  REQUIRE(first.size() == 2 * n + 2);
  CHECK(std::equal(w.contacts.slot_first.begin(), w.contacts.slot_first.end(), first.begin()));
  CHECK(std::equal(w.contacts.incident_first.begin(), w.contacts.incident_first.end(),
                   first.begin() + static_cast<std::ptrdiff_t>(n + 1)));

  // Written back, the dataset is the old file's, entry for entry.
  const std::string again = dir.file("again.h5");
  {
    const hid_t f = H5Fcreate(again.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(f >= 0);
    write_checkpoint(f, checkpoint_group, w, x);
    H5Fclose(f);
  }
  CHECK(stored_first(again) == first);
}

TEST_CASE("checkpoint: the pair images are stored as the shifts in d0, as before they were bytes") {
  // ContactStore::image_x, image_y (whole boxes, one byte each) were the doubles shift_x =
  // image_x L and shift_y; a checkpoint still stores those, and an older engine's file reads.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TempDir dir("image_layout");
  const std::string old = unpack_old_format_run(dir, "old.h5");
  auto stored = [](const std::string& path, const char* name) {
    h5::Handle f = h5::open_file(path);
    return h5::read_dataset<double>(f.get(),
                                    usable_checkpoint(f.get()) + "/contacts/" + std::string(name));
  };
  World w;
  CheckpointExtras x;
  {
    h5::Handle f = h5::open_file(old);
    read_checkpoint(f.get(), usable_checkpoint(f.get()), w, x);
  }
  const std::vector<double> sx = stored(old, "shift_x"), sy = stored(old, "shift_y");
  REQUIRE(sx.size() == w.contacts.size());
  REQUIRE(sy.size() == w.contacts.size());
  std::size_t wrong = 0, wrapped = 0;
  for (std::size_t k = 0; k < sx.size(); ++k) {
    wrong += static_cast<double>(w.contacts.image_x[k]) * w.box.length != sx[k] ||
             static_cast<double>(w.contacts.image_y[k]) != sy[k];
    wrapped += w.contacts.image_x[k] != 0 || w.contacts.image_y[k] != 0;
  }
  CHECK(wrong == 0);
  CHECK(wrapped > 0); // pairs across the periodic boundaries are in the file

  // Written back, the datasets hold the old file's values (a zero's sign aside).
  const std::string again = dir.file("again.h5");
  {
    const hid_t f = H5Fcreate(again.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(f >= 0);
    write_checkpoint(f, checkpoint_group, w, x);
    H5Fclose(f);
  }
  CHECK(stored(again, "shift_x") == sx);
  CHECK(stored(again, "shift_y") == sy);

  // A shift that is not a whole number of boxes is damage, named as such (the dataset
  // rewritten with its checksum, so that only the value is wrong).
  {
    h5::Handle f = h5::open_file(again, true);
    const std::string path = std::string(checkpoint_group) + "/contacts/shift_x";
    std::vector<double> bad = sx;
    bad[0] = 0.5 * w.box.length;
    const hid_t ds = H5Dopen2(f.get(), path.c_str(), H5P_DEFAULT);
    REQUIRE(ds >= 0);
    REQUIRE(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, bad.data()) >= 0);
    H5Adelete(ds, "crc32");
    h5::write_attr(ds, "crc32",
                   static_cast<std::int64_t>(h5::crc32(bad.data(), bad.size() * sizeof(double))));
    H5Dclose(ds);
  }
  World broken;
  h5::Handle f = h5::open_file(again);
  try {
    read_checkpoint(f.get(), checkpoint_group, broken, x);
    FAIL("a half-box shift was read");
  } catch (const std::exception& e) {
    CHECK(std::string(e.what()).find("not a whole number of box images") != std::string::npos);
  }
}
