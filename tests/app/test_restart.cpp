// Checkpoint and restart (issue 6): a restarted run is bitwise identical to an uninterrupted one;
// a run killed with SIGKILL stays readable and restartable; SIGINT/SIGTERM checkpoint and stop.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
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
#include "engine/scene.hpp"
#include "support/scene_runner.hpp"

namespace fs = std::filesystem;
using namespace av;

namespace {

// N = 128 at a large strain step: a few thousand steps hold dozens of rebuilds and avalanches,
// and the whole file runs in a few seconds.
const char* scene_text = R"(
[particles]
n = 128
seed = 3
[contact]
mu = 0.1
[packing]
grow_steps = 2000
relax_steps = 2000
[shear]
strain_step = 1e-4
steady_from = 0.05
steps = 3000
[output]
series_every = 10
snapshot_every = 0.07
checkpoint_every = 500
[analysis]
spectrum = true
spectrum_segment = 256
)";

/// A fresh directory per test case, removed at the end.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() /
             ("avalanche_test_app_" + name + "_" + std::to_string(getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string file(const std::string& name) const { return (path / name).string(); }
  std::string scene() const {
    const std::string p = file("scene.toml");
    std::FILE* f = std::fopen(p.c_str(), "w");
    std::fputs(scene_text, f);
    std::fclose(f);
    return p;
  }
};

app::RunOptions options(const std::string& out, int threads = 1) {
  app::RunOptions o;
  o.output = out;
  o.threads = threads;
  o.progress = false;
  o.quiet = true;
  return o;
}

// ---- reading a run file back: every object's bytes, keyed by path ----------------------------

/// path -> raw bytes (in native layout) of each dataset, and path@attr -> bytes of each
/// attribute, strings as their text.
using Contents = std::map<std::string, std::vector<unsigned char>>;

std::vector<unsigned char> read_attr_bytes(hid_t attr) {
  const hid_t ftype = H5Aget_type(attr);
  std::vector<unsigned char> bytes;
  if (H5Tget_class(ftype) == H5T_STRING) {
    bytes.resize(H5Tget_size(ftype));
    H5Aread(attr, ftype, bytes.data());
  } else {
    const hid_t mtype = H5Tget_native_type(ftype, H5T_DIR_ASCEND);
    const hid_t space = H5Aget_space(attr);
    bytes.resize(H5Tget_size(mtype) *
                 static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
    H5Aread(attr, mtype, bytes.data());
    H5Sclose(space);
    H5Tclose(mtype);
  }
  H5Tclose(ftype);
  return bytes;
}

struct Walk {
  Contents* out;
  const std::set<std::string>* skip_attrs;
};

void read_attrs(hid_t obj, const std::string& path, Walk& walk) {
  const int n = H5Aget_num_attrs(obj);
  for (int k = 0; k < n; ++k) {
    const hid_t a = H5Aopen_idx(obj, static_cast<unsigned>(k));
    char name[256] = {};
    H5Aget_name(a, sizeof name, name);
    if (!walk.skip_attrs->count(name))
      (*walk.out)[path + "@" + name] = read_attr_bytes(a);
    H5Aclose(a);
  }
}

herr_t visit(hid_t root, const char* name, const H5O_info_t* info, void* data) {
  Walk& walk = *static_cast<Walk*>(data);
  const std::string path = name;
  const hid_t obj = H5Oopen(root, name, H5P_DEFAULT);
  read_attrs(obj, path, walk);
  if (info->type == H5O_TYPE_DATASET) {
    const hid_t ftype = H5Dget_type(obj);
    const hid_t mtype = H5Tget_native_type(ftype, H5T_DIR_ASCEND);
    const hid_t space = H5Dget_space(obj);
    std::vector<unsigned char> bytes(H5Tget_size(mtype) *
                                     static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
    if (!bytes.empty())
      H5Dread(obj, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
    (*walk.out)[path] = std::move(bytes);
    H5Sclose(space);
    H5Tclose(mtype);
    H5Tclose(ftype);
  } else {
    (*walk.out)[path + "/"] = {};
  }
  H5Oclose(obj);
  return 0;
}

/// Everything in a run file except the attributes named in `skip`.
Contents contents(const std::string& path, const std::set<std::string>& skip) {
  Contents out;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE_MESSAGE(f >= 0, "cannot open ", path);
  Walk walk{&out, &skip};
  const hid_t root = H5Gopen2(f, "/", H5P_DEFAULT);
  read_attrs(root, "", walk);
  H5Gclose(root);
  H5Ovisit(f, H5_INDEX_NAME, H5_ITER_NATIVE, visit, &walk);
  H5Fclose(f);
  return out;
}

/// Checks that two run files hold the same objects with the same bytes.
void check_identical(const std::string& a, const std::string& b, std::set<std::string> skip = {},
                     std::size_t min_objects = 100) {
  // Where the file lives and how often it was restarted may differ; the physics may not.
  skip.insert({"output.path", "scene_toml", "run.restarts"});
  const Contents ca = contents(a, skip), cb = contents(b, skip);
  std::vector<std::string> only_a, only_b, differ;
  for (const auto& [k, v] : ca) {
    auto it = cb.find(k);
    if (it == cb.end())
      only_a.push_back(k);
    else if (it->second != v)
      differ.push_back(k);
  }
  for (const auto& [k, v] : cb)
    if (!ca.count(k))
      only_b.push_back(k);
  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (std::size_t k = 0; k < v.size() && k < 12; ++k)
      s += v[k] + " ";
    return s;
  };
  CHECK_MESSAGE(only_a.empty(), "only in ", a, ": ", join(only_a));
  CHECK_MESSAGE(only_b.empty(), "only in ", b, ": ", join(only_b));
  CHECK_MESSAGE(differ.empty(), "different: ", join(differ));
  CHECK(ca.size() > min_objects); // the walk saw the file (series, events, snapshots, checkpoint)
}

template <class T> std::vector<T> read_dataset(const std::string& file, const std::string& name) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(f >= 0);
  const hid_t ds = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  REQUIRE_MESSAGE(ds >= 0, name, " in ", file);
  const hid_t space = H5Dget_space(ds);
  std::vector<T> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  const hid_t type = std::is_same_v<T, double> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64;
  if (!v.empty())
    H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(space);
  H5Dclose(ds);
  H5Fclose(f);
  return v;
}

std::int64_t int_attr(const std::string& file, const std::string& object, const std::string& name) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(f >= 0);
  const hid_t a = H5Aopen_by_name(f, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE_MESSAGE(a >= 0, object, "@", name, " in ", file);
  std::int64_t v = -1;
  H5Aread(a, H5T_NATIVE_INT64, &v);
  H5Aclose(a);
  H5Fclose(f);
  return v;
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

// ---- child processes: the built `avalanche` binary ------------------------------------------

pid_t spawn(const std::vector<std::string>& args, const std::vector<std::string>& env = {}) {
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    for (const std::string& e : env)
      putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(AVALANCHE_BIN));
    for (const std::string& a : args)
      argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(AVALANCHE_BIN, argv.data());
    _exit(127);
  }
  return pid;
}

int wait_status(pid_t pid) {
  int status = 0;
  REQUIRE(waitpid(pid, &status, 0) == pid);
  return status;
}

/// Exit code of a child that must have exited (not been killed).
int run_binary(const std::vector<std::string>& args, const std::vector<std::string>& env = {}) {
  const int status = wait_status(spawn(args, env));
  REQUIRE_MESSAGE(WIFEXITED(status), "avalanche was killed by signal ", WTERMSIG(status));
  return WEXITSTATUS(status);
}

} // namespace

TEST_CASE("a restarted run is bitwise identical to an uninterrupted one") {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TempDir dir("bitwise");
  const std::string scene = dir.scene();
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
  run_fresh(dir.scene(), part, {"shear.steps=600"});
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
  const std::string scene = dir.scene();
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
    const pid_t pid = spawn({"run", dir.scene(), "-o", out, "--threads", "1", "--quiet", "--set",
                             "shear.steps=100000000", "--set", "output.checkpoint_every=0"});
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
  CHECK(strain[1] == doctest::Approx(0.5).epsilon(1e-12));
  CHECK(strain[2] == doctest::Approx(0.505).epsilon(1e-12));
  CHECK(strain.back() == doctest::Approx(0.51).epsilon(1e-9));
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
  sys::prepare_shear(s, d, w);
  sys::neighbor_configure(w, s.neighbor.skin, sys::ParticleOrder::cells);
  sys::initial_forces(s, d, w);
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
