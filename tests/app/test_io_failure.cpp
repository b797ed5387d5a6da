// Full disks and damaged checkpoints (issue 12). A disk that fills during a run stops it with exit
// status 4 and one line that says where the last good checkpoint is; the file stays readable,
// `complete = 0`; restarted with room, it ends bitwise equal to a run that never failed. The disk
// fills three ways: the layer's injection point (AVALANCHE_TEST_DISK_BYTES, always), the kernel's
// file-size limit set on the stopped run (prlimit, always), and a real tmpfs that fills (its own
// ctest entry, app.full_disk_tmpfs, reported as skipped where mounting is not allowed). A flipped
// byte in a checkpoint is refused on restart and leaves the file as it was.
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <hdf5.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "app/run_failure.hpp"
#include "engine/run_reader.hpp"
#include "support/run_files.hpp"

namespace fs = std::filesystem;
using namespace av;
using namespace av::test;

namespace {

/// Arguments of a run of the test scene into `out` that flushes every 256 steps.
std::vector<std::string> run_args(const std::string& scene, const std::string& out) {
  return {
      "run", scene, "-o", out, "--threads", "1", "--quiet", "--set", "output.flush_seconds=1e-4"};
}

std::vector<std::string> restart_args(const std::string& file) {
  return {"run", "--restart", file, "--threads", "1", "--quiet"};
}

/// A run of the test scene that never failed.
std::string reference(const TempDir& dir, const std::string& scene) {
  const std::string full = dir.file("full.h5");
  REQUIRE(run_binary(run_args(scene, full)) == 0);
  return full;
}

/// The outcome every disk that fills after the first checkpoint must have; then the restart
/// with room, which must reproduce the uninterrupted run.
void check_stopped_then_restart(const CliResult& r, const std::string& file,
                                const std::string& cause, const std::string& full) {
  INFO("stderr: ", r.err);
  CHECK(r.code == 4);
  CHECK(r.lines() == 1);
  CHECK(r.err.find("HDF5-DIAG") == std::string::npos);
  CHECK(r.err.find(cause) != std::string::npos);
  CHECK(r.err.find("verified checkpoint at step 500") != std::string::npos);
  CHECK(r.err.find("avalanche run --restart " + file) != std::string::npos);
  // Readable as of its last flush, marked incomplete.
  const Run run = read_run(file);
  CHECK_FALSE(run.complete);
  REQUIRE(run.series.present);
  CHECK(run.series.strain.back() >= 0.05);
  CHECK(int_attr(file, "checkpoint", "box.step") == 500);

  REQUIRE(run_binary(restart_args(file)) == 0);
  check_identical(full, file, {"output.flush_seconds"});
  CHECK(int_attr(file, "/", "complete") == 1);
}

/// Starts the run stopped (SIGSTOP) right after step 700, between its checkpoint at 500 and the
/// one at 1000; returns its pid.
pid_t start_stopped(const TempDir& dir, const std::string& scene, const std::string& out,
                    std::vector<std::string> env = {}) {
  env.push_back("AVALANCHE_TEST_SIGSTOP_AT_STEP=700");
  const pid_t pid = spawn(run_args(scene, out), env, dir.file("stderr.txt"));
  int status = 0;
  REQUIRE(waitpid(pid, &status, WUNTRACED) == pid);
  REQUIRE_MESSAGE(WIFSTOPPED(status), "the run ended before step 700");
  return pid;
}

CliResult resume(const TempDir& dir, pid_t pid) {
  REQUIRE(kill(pid, SIGCONT) == 0);
  CliResult r;
  r.code = exit_code(wait_status(pid));
  r.err = read_text(dir.file("stderr.txt"));
  return r;
}

/// Lets the stopped run's file grow by `room` bytes at most (the kernel's file-size limit).
void limit_file_size(pid_t pid, const std::string& file, rlim_t room) {
  const rlim_t cap = static_cast<rlim_t>(fs::file_size(file)) + room;
  const struct rlimit lim { cap, cap };
  REQUIRE_MESSAGE(prlimit(pid, RLIMIT_FSIZE, &lim, nullptr) == 0, std::strerror(errno));
}

/// Flips one bit of the byte at `offset` of `file`.
void flip_bit(const std::string& file, std::uint64_t offset) {
  std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
  REQUIRE(f);
  f.seekg(static_cast<std::streamoff>(offset));
  char c = 0;
  f.read(&c, 1);
  c = static_cast<char>(c ^ 0x10);
  f.seekp(static_cast<std::streamoff>(offset));
  f.write(&c, 1);
  REQUIRE(f);
}

/// Where the raw data of a contiguous dataset starts in its file.
std::uint64_t data_offset(const std::string& file, const std::string& dataset) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(f >= 0);
  const hid_t ds = H5Dopen2(f, dataset.c_str(), H5P_DEFAULT);
  REQUIRE(ds >= 0);
  const haddr_t at = H5Dget_offset(ds);
  H5Dclose(ds);
  H5Fclose(f);
  REQUIRE(at != HADDR_UNDEF);
  return at;
}

/// The single place in `file` where the 8 bytes of double attribute `object@name` are stored,
/// if they occur exactly once.
std::optional<std::uint64_t> unique_attribute_offset(const std::string& file,
                                                     const std::string& object,
                                                     const std::string& name) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(f >= 0);
  const hid_t a = H5Aopen_by_name(f, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE(a >= 0);
  double v = 0;
  H5Aread(a, H5T_NATIVE_DOUBLE, &v);
  H5Aclose(a);
  H5Fclose(f);
  const std::string bytes = read_text(file), pattern(reinterpret_cast<const char*>(&v), 8);
  const auto first = bytes.find(pattern);
  if (first == std::string::npos || bytes.find(pattern, first + 1) != std::string::npos)
    return std::nullopt;
  return first;
}

} // namespace

TEST_CASE("a disk that fills (injected at the layer's space reservation) stops the run cleanly; "
          "the restart equals an uninterrupted run") {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TempDir dir("disk_injected");
  const std::string scene = dir.write("scene.toml", checkpointed_scene);
  const std::string full = reference(dir, scene), part = dir.file("part.h5");
  // Room for the header, the first flushes and the checkpoint at step 500, not for the next.
  const CliResult r = run_cli(dir, run_args(scene, part), {"AVALANCHE_TEST_DISK_BYTES=1600000"});
  CHECK(read_run(part).attrs.count("failure") == 1); // it still took the failure record
  check_stopped_then_restart(r, part, "No space left on device", full);
}

TEST_CASE("a start whose first data burst finds the disk full leaves no file") {
  TempDir dir("disk_at_start");
  const std::string scene = dir.write("scene.toml", checkpointed_scene);
  const std::string out = dir.file("run.h5");
  const CliResult r = run_cli(dir, run_args(scene, out), {"AVALANCHE_TEST_DISK_BYTES=400000"});
  INFO("stderr: ", r.err);
  CHECK(r.code == 4);
  CHECK(r.lines() == 1);
  CHECK(r.err.find("No space left on device") != std::string::npos);
  CHECK(r.err.find("was removed") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("any error before the first data burst removes the file; after it the file stays") {
  TempDir dir("failed_start");
  const SceneConfig s = parse_scene(checkpointed_scene);
  for (const bool flushed : {false, true}) {
    CAPTURE(flushed);
    const std::string path = dir.file("run.h5");
    try {
      RunFile out(path, true);
      const app::DiscardOnFailedStart guard(out);
      out.write_header(s, derive(s));
      if (flushed)
        out.flush(0.0);
      throw std::runtime_error("packing failed"); // any error, not only I/O
    } catch (const std::runtime_error&) {
    }
    CHECK(fs::exists(path) == flushed);
  }
  { // no error: the file stays even without data
    const std::string path = dir.file("ok.h5");
    RunFile out(path, true);
    const app::DiscardOnFailedStart guard(out);
    out.write_header(s, derive(s));
  }
  CHECK(fs::exists(dir.file("ok.h5")));
}

TEST_CASE("the kernel's file-size limit reached during a run: the same clean stop and restart") {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TempDir dir("disk_fsize");
  const std::string scene = dir.write("scene.toml", checkpointed_scene);
  const std::string full = reference(dir, scene), part = dir.file("part.h5");
  const pid_t pid = start_stopped(dir, scene, part);
  limit_file_size(pid, part, 4096); // real refusals from write(2) and fallocate(2): EFBIG
  const CliResult r = resume(dir, pid);
  check_stopped_then_restart(r, part, "File too large", full);
}

TEST_CASE("a write that fails inside HDF5 (no reservation) ends in one line and exit 4, not a "
          "crash") {
  // What a full disk did before the reservation: HDF5's stack on stderr, then a segmentation
  // fault. The file may be damaged here; the message says so.
  TempDir dir("disk_unreserved");
  const std::string scene = dir.write("scene.toml", checkpointed_scene);
  const std::string part = dir.file("part.h5");
  const pid_t pid = start_stopped(dir, scene, part, {"AVALANCHE_TEST_NO_RESERVE=1"});
  limit_file_size(pid, part, 4096);
  const CliResult r = resume(dir, pid);
  INFO("stderr: ", r.err);
  CHECK(r.code == 4);
  CHECK(r.lines() == 1);
  CHECK(r.err.find("HDF5-DIAG") == std::string::npos);
  CHECK(r.err.find("File too large") != std::string::npos);
  CHECK(r.err.find(part) != std::string::npos);
}

TEST_CASE("a checkpoint with a flipped byte is refused on restart and the file is left as it was") {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TempDir dir("checksum");
  const std::string scene = dir.write("scene.toml", checkpointed_scene);
  const std::string good = dir.file("good.h5");
  REQUIRE(run_binary({"run", scene, "-o", good, "--threads", "1", "--quiet", "--set",
                      "shear.steps=1000"}) == 0);
  const std::vector<std::string> more = {"--set", "shear.steps=1500"};

  auto refused = [&](const std::string& file, const std::string& what) {
    const std::string before = read_text(file);
    std::vector<std::string> args = restart_args(file);
    args.insert(args.end(), more.begin(), more.end());
    const CliResult r = run_cli(dir, args);
    INFO("stderr: ", r.err);
    CHECK(r.code == 4);
    CHECK(r.lines() == 1);
    CHECK(r.err.find("checkpoint damaged") != std::string::npos);
    CHECK(r.err.find(what) != std::string::npos);
    CHECK(r.err.find("CRC-32") != std::string::npos);
    CHECK(read_text(file) == before); // refused before anything changed
  };

  SUBCASE("a byte of a dataset") {
    const std::string bad = dir.file("bad_data.h5");
    fs::copy_file(good, bad);
    flip_bit(bad, data_offset(bad, "/checkpoint/particles/vx") + 8 * 17 + 3);
    refused(bad, "dataset vx of /checkpoint/particles");
  }
  SUBCASE("a byte of an attribute") {
    const std::string bad = dir.file("bad_attr.h5");
    fs::copy_file(good, bad);
    std::optional<std::uint64_t> at;
    for (const char* name : {"neighbor.strain_ref", "neighbor.offset_ref", "obs.sxx", "obs.syy"})
      if (!at)
        at = unique_attribute_offset(bad, "/checkpoint", name);
    REQUIRE_MESSAGE(at, "no checkpoint attribute whose bytes are unique in the file");
    flip_bit(bad, *at);
    refused(bad, "the attributes of /checkpoint");
  }
  // The intact file continues.
  std::vector<std::string> args = restart_args(good);
  args.insert(args.end(), more.begin(), more.end());
  CHECK(run_binary(args) == 0);
}

TEST_SUITE("tmpfs") {
  TEST_CASE("a real file system that fills during a run (a 16 MiB tmpfs)") {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    TempDir dir("disk_tmpfs");
    const std::string scene = dir.write("scene.toml", checkpointed_scene);
    const std::string full = reference(dir, scene);
    const fs::path mnt = dir.path / "mnt";
    fs::create_directories(mnt);
    if (mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=16m") != 0) {
      const std::string why = std::strerror(errno);
      std::printf("SKIPPED: cannot mount a tmpfs here (%s); the injected and the file-size-limit "
                  "variants ran in the app test\n",
                  why.c_str());
      fs::remove_all(dir.path);
      std::exit(77); // ctest: SKIP_RETURN_CODE
    }
    struct Unmount {
      std::string at;
      ~Unmount() { umount2(at.c_str(), MNT_DETACH); }
    } unmount{mnt.string()};
    const std::string part = (mnt / "part.h5").string();
    const pid_t pid = start_stopped(dir, scene, part);
    {
      // Someone else fills the disk while the run is stopped.
      std::ofstream filler(mnt / "filler", std::ios::binary);
      const std::string block(1 << 16, 'x');
      while (filler.write(block.data(), static_cast<std::streamsize>(block.size())))
        filler.flush();
    }
    const CliResult r = resume(dir, pid);
    fs::remove(mnt / "filler"); // room again
    check_stopped_then_restart(r, part, "No space left on device", full);
  }
}
