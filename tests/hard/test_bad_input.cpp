// Bad input: one clear error naming the key or the path, non-zero exit, no file that looks
// complete.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>

#include <doctest/doctest.h>

#include <unistd.h>

#include "app/run_command.hpp"
#include "engine/run_reader.hpp"
#include "support/scene_runner.hpp"

using namespace av;

namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  const auto dir = fs::temp_directory_path() / ("avalanche-bad-input-" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir;
}

SceneConfig tiny() {
  SceneConfig s = test::small_scene(64, 0.1);
  s.shear.steps = 200;
  return s;
}

app::RunOptions quiet() {
  app::RunOptions o;
  o.quiet = true;
  o.progress = false;
  return o;
}

struct Cli {
  int status;
  std::string err;
};

// Runs the avalanche binary with `args`, capturing stderr.
Cli cli(const std::string& args) {
  const fs::path err = temp_dir() / "stderr.txt";
  const std::string cmd =
      std::string(AVALANCHE_BIN) + " " + args + " 2> " + err.string() + " > /dev/null";
  const int raw = std::system(cmd.c_str());
  std::ifstream in(err);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, text};
}

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = temp_dir() / name;
  std::ofstream(p) << text;
  return p;
}

const char* good_scene = R"([particles]
n = 64
[contact]
mu = 0.1
[packing]
grow_steps = 500
relax_steps = 100
[shear]
strain_step = 1e-4
steps = 100
steady_from = 0.0
)";

} // namespace

TEST_CASE("an unwritable output path is refused, naming the path") {
  SceneConfig s = tiny();
  s.output.path = "/nonexistent-dir/sub/run.h5";
  CHECK_THROWS_WITH(app::run_scene(s, quiet()), doctest::Contains("/nonexistent-dir/sub"));
  const std::string dir = temp_dir().string();
  s.output.path = dir; // a directory, not a file
  CHECK_THROWS_WITH(app::run_scene(s, quiet()), doctest::Contains(dir.c_str()));
}

TEST_CASE("an existing output file is refused unless --overwrite") {
  SceneConfig s = tiny();
  s.output.path = (temp_dir() / "exists.h5").string();
  fs::remove(s.output.path);
  app::run_scene(s, quiet());
  const auto size = fs::file_size(s.output.path);
  CHECK_THROWS_WITH(app::run_scene(s, quiet()), doctest::Contains("exists"));
  CHECK(fs::file_size(s.output.path) == size); // untouched
  app::RunOptions o = quiet();
  o.overwrite = true;
  CHECK_NOTHROW(app::run_scene(s, o));
  CHECK(read_run(s.output.path).complete);
}

TEST_CASE("the CLI: bad scenes exit 2 naming the key and leave no run file") {
  const fs::path out = temp_dir() / "cli.h5";
  struct Case {
    std::string scene, key;
  };
  const std::vector<Case> cases = {
      {std::string(good_scene) + "[output]\ncolour = 1\n", "output.colour"},
      {std::string(good_scene) + "[bogus]\nx = 1\n", "bogus"},
      {"[particles\nn = 3\n", "malformed TOML"},
      {std::string(good_scene).replace(std::string(good_scene).find("n = 64"), 6, "n = \"64\""),
       "particles.n"},
      {std::string(good_scene).replace(std::string(good_scene).find("n = 64"), 6, "n = 1"),
       "particles.n"},
      {std::string(good_scene).replace(std::string(good_scene).find("mu = 0.1"), 8, "mu = -1"),
       "contact.mu"},
      {std::string(good_scene).replace(std::string(good_scene).find("mu = 0.1"), 8, "mu = nan"),
       "contact.mu"},
      {std::string(good_scene).replace(std::string(good_scene).find("mu = 0.1"), 8, "mu = inf"),
       "contact.mu"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.key);
    fs::remove(out);
    const fs::path scene = write("bad.toml", c.scene);
    const Cli r = cli("run " + scene.string() + " -o " + out.string());
    CHECK(r.status == 2);
    CHECK(r.err.find(c.key) != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1); // one clear line
    CHECK_FALSE(fs::exists(out));
  }
  for (const std::string ov :
       {"particles.phi=1.0", "particles.phi=0", "shear.dt=0", "shear.dt=-1",
        "contact.restitution=1.5", "contact.restitution=0", "particles.n=-5", "shear.dt=nan"}) {
    CAPTURE(ov);
    fs::remove(out);
    const fs::path scene = write("good.toml", good_scene);
    const Cli r = cli("run " + scene.string() + " -o " + out.string() + " --set " + ov);
    CHECK(r.status == 2);
    CHECK(r.err.find(ov.substr(0, ov.find('='))) != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
}

TEST_CASE("the CLI: unwritable and existing outputs exit 1 naming the path") {
  const fs::path scene = write("good.toml", good_scene);
  const Cli r = cli("run " + scene.string() + " -o /nonexistent-dir/run.h5");
  CHECK(r.status == 1);
  CHECK(r.err.find("/nonexistent-dir") != std::string::npos);
  const fs::path out = temp_dir() / "twice.h5";
  fs::remove(out);
  CHECK(cli("run " + scene.string() + " -o " + out.string()).status == 0);
  const Cli again = cli("run " + scene.string() + " -o " + out.string());
  CHECK(again.status == 1);
  CHECK(again.err.find(out.string()) != std::string::npos);
  CHECK(again.err.find("--overwrite") != std::string::npos);
  CHECK(cli("run " + scene.string() + " -o " + out.string() + " --overwrite").status == 0);
}
