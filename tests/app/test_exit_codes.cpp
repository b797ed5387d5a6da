// Every CLI error maps to the README's exit statuses (issue 12): 0 done, 1 other errors, 2 bad
// input (CLI11's own errors included, and runs that cannot fit), 3 a numerical blow-up, 4 an I/O
// error. 130 and 143 (SIGINT, SIGTERM) are run by test_restart.cpp ("SIGTERM and SIGINT write a
// checkpoint and stop cleanly"). Each failing case leaves no run file, and says what is wrong on
// stderr in one line (CLI11 adds its "Run with --help" line).
#include <filesystem>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <sys/resource.h>

#include "support/run_files.hpp"

namespace fs = std::filesystem;
using namespace av::test;

namespace {

struct Case {
  std::string what;
  std::vector<std::string> args;
  int code;
  std::string says; ///< a part of the message
  std::vector<std::string> env = {};
};

} // namespace

TEST_CASE("every CLI error exits with its documented status and a one-line message") {
  TempDir dir("exit_codes");
  const std::string scene = dir.write("scene.toml", checkpointed_scene);
  const std::string out = dir.file("out.h5"), done = dir.file("done.h5");
  const std::string not_a_run = dir.file("plain.h5");
  {
    const hid_t f = H5Fcreate(not_a_run.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    H5Fclose(f);
  }
  const std::string bad_toml = dir.write("bad.toml", "[particles\nn = 3\n");
  const std::vector<std::string> quiet = {"--threads", "1", "--quiet"};
  auto run = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = {"run", scene, "-o", out, "--threads", "1", "--quiet"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  REQUIRE(run_binary({"run", scene, "-o", done, "--threads", "1", "--quiet", "--set",
                      "shear.steps=200"}) == 0);
  const std::string done_bytes = read_text(done);

  const std::vector<Case> cases = {
      {"keys", {"keys"}, 0, ""},
      {"help", {"--help"}, 0, ""},
      {"a run", run({"--set", "shear.steps=100"}), 0, ""},
      // 1: other errors
      {"existing output", {"run", scene, "-o", done, "--threads", "1"}, 1, "--overwrite"},
      {"export of a file that is not a run", {"export", not_a_run}, 1, "not an avalanche run"},
      {"analyze of a file that is not HDF5",
       {"analyze", scene, "-o", dir.file("s.h5")},
       1,
       "not an HDF5 file"},
      // 2: bad input, CLI11's errors included
      {"no subcommand", {}, 2, "subcommand"},
      {"unknown subcommand", {"frobnicate"}, 2, "subcommand"},
      {"unknown option", run({"--bogus"}), 2, "--bogus"},
      {"--threads 0", run({"--threads", "0"}), 2, "--threads"},
      {"--threads not a number", run({"--threads", "two"}), 2, "--threads"},
      {"missing scene file", {"run", dir.file("none.toml")}, 2, "none.toml"},
      {"run without a scene", {"run", "-o", out}, 2, "scene"},
      {"--restart with --overwrite", {"run", "--restart", done, "--overwrite"}, 2, "--overwrite"},
      {"unknown key", run({"--set", "particles.colour=1"}), 2, "particles.colour"},
      {"malformed TOML", {"run", bad_toml, "-o", out}, 2, "line 1"},
      {"memory", run({"--set", "particles.n=1000000000"}), 2, "of memory"},
      {"index overflow", run({"--set", "particles.n=5000000000"}), 2, "32-bit particle index"},
      {"bad analyze option",
       {"analyze", done, "-o", dir.file("s.h5"), "--pdf-bins", "0"},
       2,
       "--pdf-bins"},
      // 3: a numerical blow-up (a time step far beyond what the packing was made with)
      {"blow-up", run({"--set", "shear.dt=5.5", "--set", "shear.strain_step=5.5e-4"}), 3,
       "numerical blow-up"},
      // 4: I/O errors
      {"disk full", run({}), 4, "No space left on device", {"AVALANCHE_TEST_DISK_BYTES=1600000"}},
  };
  for (const Case& c : cases) {
    CAPTURE(c.what);
    fs::remove(out);
    const CliResult r = run_cli(dir, c.args, c.env);
    INFO("stderr: ", r.err);
    CHECK(r.code == c.code);
    CHECK(r.err.find(c.says) != std::string::npos);
    if (c.code != 0) {
      CHECK(r.lines() >= 1);
      CHECK(r.lines() <= 2); // CLI11's errors add "Run with --help for more information."
      CHECK(r.err.find("HDF5-DIAG") == std::string::npos);
      if (c.code != 3 && c.code != 4) // a blow-up and a full disk keep what they wrote
        CHECK_FALSE(fs::exists(out));
    }
  }
  CHECK(read_text(done) == done_bytes); // never touched without --overwrite
}

TEST_CASE("a run file that will not fit on its disk is refused before anything is written") {
  TempDir dir("exit_disk");
  const std::string scene = dir.write("scene.toml", checkpointed_scene);
  const std::string out = dir.file("out.h5");
  // A 64 KiB file-size limit, inherited by the child (restored here at once).
  struct rlimit saved {};
  REQUIRE(getrlimit(RLIMIT_FSIZE, &saved) == 0);
  struct rlimit small = saved;
  small.rlim_cur = 64 * 1024;
  REQUIRE(setrlimit(RLIMIT_FSIZE, &small) == 0);
  const pid_t pid = spawn({"run", scene, "-o", out, "--threads", "1"}, {}, dir.file("err.txt"));
  REQUIRE(setrlimit(RLIMIT_FSIZE, &saved) == 0);
  const int code = exit_code(wait_status(pid));
  const std::string err = read_text(dir.file("err.txt"));
  INFO("stderr: ", err);
  CHECK(code == 2);
  CHECK(err.find("output.path: the run file needs about") != std::string::npos);
  CHECK(err.find("ulimit -f") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
}
