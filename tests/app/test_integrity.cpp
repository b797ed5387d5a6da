// Run-file integrity (issue 21): a byte flipped inside a chunk of any kind of dataset is refused
// by every reader with the dataset's name, and `avalanche verify` lists it; a run killed and
// restarted twice verifies as continuous, a file with a missing piece does not; compressed and
// uncompressed files analyse alike; files written before the checksums still read.
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <tuple>
#include <vector>

#include <doctest/doctest.h>
#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include "analysis/analyze.hpp"
#include "app/simulation.hpp"
#include "app/verify_command.hpp"
#include "engine/h5.hpp"
#include "engine/run_reader.hpp"
#include "support/run_files.hpp"

namespace fs = std::filesystem;
using namespace av;
using namespace av::test;

namespace {

/// Flips one byte in the middle of chunk `index` of `dataset`, where HDF5 says it lies.
void flip_byte(const std::string& file, const std::string& dataset, std::size_t index = 0) {
  std::uint64_t at = 0, size = 0;
  {
    h5::Handle f = h5::open_file(file);
    std::tie(at, size) = h5::chunk_location(f.get(), dataset, index);
  }
  REQUIRE(size > 0);
  const int fd = ::open(file.c_str(), O_RDWR);
  REQUIRE(fd >= 0);
  const off_t where = static_cast<off_t>(at + size / 2);
  unsigned char b = 0;
  REQUIRE(pread(fd, &b, 1, where) == 1);
  b ^= 0x5a;
  REQUIRE(pwrite(fd, &b, 1, where) == 1);
  ::close(fd);
}

/// `avalanche verify FILE` with the verdict on stdout captured.
CliResult verify_cli(const TempDir& dir, const std::string& file) {
  const std::string out = dir.file("verify.txt");
  const std::string cmd = std::string(AVALANCHE_BIN) + " verify " + file + " > " + out + " 2>&1";
  CliResult r;
  const int status = std::system(cmd.c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = read_text(out);
  return r;
}

std::string error_of(const std::function<void()>& f, bool* io) {
  try {
    f();
  } catch (const h5::IoError& e) {
    *io = true;
    return e.what();
  } catch (const std::exception& e) {
    *io = false;
    return e.what();
  }
  return {};
}

const std::vector<std::string> quiet = {"--threads", "1", "--quiet"};

std::vector<std::string> with(std::vector<std::string> head, const std::vector<std::string>& t) {
  head.insert(head.end(), t.begin(), t.end());
  return head;
}

/// Rewrites every dataset below `group` of `file` with `filters` (same values, same units).
void restore_as(const std::string& file, const std::string& group, h5::Filters filters) {
  h5::Handle f = h5::open_file(file, true);
  h5::Handle g = h5::open_group(f.get(), group);
  for (const std::string& path : h5::dataset_paths(g.get())) {
    const auto slash = path.rfind('/');
    h5::Handle parent = h5::open_group(f.get(), path.substr(0, slash));
    const std::string name = path.substr(slash + 1);
    std::string units;
    {
      h5::Handle ds = h5::open_dataset(f.get(), path);
      units = h5::attr_string(ds.get(), "units").value_or("");
    }
    bool integer = false;
    {
      h5::Handle ds = h5::open_dataset(f.get(), path);
      h5::Handle type(H5Dget_type(ds.get()));
      integer = H5Tget_class(type.get()) == H5T_INTEGER;
    }
    if (integer) {
      const auto v = h5::read_dataset<std::int64_t>(f.get(), path);
      h5::remove(parent.get(), name);
      h5::write_dataset<std::int64_t>(parent.get(), name, v, units, filters);
    } else {
      const auto v = h5::read_dataset<double>(f.get(), path);
      h5::remove(parent.get(), name);
      h5::write_dataset<double>(parent.get(), name, v, units, filters);
    }
  }
}

} // namespace

TEST_CASE("integrity: a flipped byte in any kind of dataset is refused by every reader") {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TempDir dir("integrity_flip");
  const std::string scene = dir.write("scene.toml", checkpointed_scene);
  const std::string good = dir.file("good.h5");
  REQUIRE(run_binary(with({"run", scene, "-o", good}, quiet)) == 0);
  CHECK(verify_cli(dir, good).code == 0);

  // Every chunked dataset carries a checksum, and the columns chosen for it are compressed.
  {
    h5::Handle f = h5::open_file(good);
    CHECK(h5::attr_int(f.get(), "format_version") == 2);
    for (const std::string& path : h5::dataset_paths(f.get())) {
      const h5::DatasetInfo info = h5::dataset_info(f.get(), path);
      CAPTURE(path);
      if (path.starts_with("/checkpoint/")) // contiguous, with its own CRC-32s
        CHECK((!info.chunked && h5::has_attr(h5::open_dataset(f.get(), path).get(), "crc32")));
      else
        CHECK((info.checksum || info.length == 0));
    }
    CHECK(h5::dataset_info(f.get(), "/series/step").compressed);
    CHECK(!h5::dataset_info(f.get(), "/snapshots/0/x").compressed);
    CHECK(h5::dataset_info(f.get(), "/snapshots/0/species").compressed);
    CHECK(!h5::dataset_info(f.get(), "/avalanches/total/size").compressed);
  }

  struct Kind {
    std::string dataset;
    std::vector<std::string> reader; ///< the command that reads it ({} = analyze)
    std::string named = dataset;     ///< how the messages name it
  };
  const std::string xyz = dir.file("out.xyz");
  const std::vector<Kind> kinds = {
      {"/series/sigma", {}},                                  // series, compressed
      {"/series/contacts", {}},                               // series, integers
      {"/avalanches/total/size", {}},                         // catalogue, checksum only
      {"/avalanches/normal/duration", {}},                    // catalogue, compressed
      {"/spectrum/power", {}},                                // spectrum
      {"/snapshots/0/x", {"export", "", "-o", xyz}},          // snapshot column
      {"/snapshots/1/contacts/i", {"export", "", "-o", xyz}}, // snapshot contacts, compressed
      {"/checkpoint/particles/x", {"run", "--restart", ""}, "dataset x of /checkpoint/particles"},
  };
  for (const Kind& k : kinds) {
    CAPTURE(k.dataset);
    const std::string bad = dir.file("bad.h5");
    fs::copy_file(good, bad, fs::copy_options::overwrite_existing);
    flip_byte(bad, k.dataset);

    // The command that reads it: one line naming the file and the dataset, exit status 4.
    std::vector<std::string> args = k.reader;
    if (args.empty())
      args = {"analyze", bad, "-o", dir.file("stats.h5"), "-q"};
    for (auto& a : args)
      if (a.empty())
        a = bad;
    const CliResult r = run_cli(dir, with(args, {}));
    CAPTURE(r.err);
    CHECK(r.code == 4);
    CHECK(r.lines() == 1);
    CHECK(r.err.find(k.named) != std::string::npos);
    CHECK(r.err.find(bad) != std::string::npos);

    // The library's reader, which the Python RunFile calls, refuses it the same way.
    if (!k.dataset.starts_with("/snapshots") && !k.dataset.starts_with("/checkpoint")) {
      bool io = false;
      const std::string msg = error_of([&] { read_run(bad); }, &io);
      CHECK(io);
      CHECK(msg.find(k.dataset) != std::string::npos);
    }

    // verify lists it and fails with the I/O status.
    const CliResult v = verify_cli(dir, bad);
    CHECK(v.code == 4);
    CHECK(v.err.find("DAMAGED") != std::string::npos);
    CHECK(v.err.find(k.named) != std::string::npos);
    const app::FileReport report = app::verify_file(bad);
    if (k.dataset.starts_with("/checkpoint/")) {
      CHECK(report.damaged() == 0); // contiguous: its CRC-32 is what finds it
      CHECK(report.checkpoint.damaged);
      CHECK(!report.checkpoint.restartable);
    } else {
      CHECK(report.damaged() == 1);
    }
  }

  // figures reads STATS.h5, whose datasets carry checksums too.
  {
    const std::string stats = dir.file("stats.h5");
    REQUIRE(run_binary({"analyze", good, "-o", stats, "-q"}) == 0);
    std::string damaged;
    {
      h5::Handle f = h5::open_file(stats);
      for (const std::string& path : h5::dataset_paths(f.get()))
        if (damaged.empty() && path.starts_with("/groups/") &&
            h5::dataset_info(f.get(), path).chunked)
          damaged = path;
    }
    REQUIRE(!damaged.empty());
    flip_byte(stats, damaged);
    const CliResult r = run_cli(dir, {"figures", stats, "-o", dir.file("figures")});
    CAPTURE(r.err);
    CHECK(r.code == 4);
    CHECK(r.lines() == 1);
    CHECK(r.err.find(damaged) != std::string::npos);
    CHECK(r.err.find(stats) != std::string::npos);
  }

  // A damaged chunk the restart appends to is refused before the file changes.
  {
    const std::string bad = dir.file("bad_series.h5");
    fs::copy_file(good, bad, fs::copy_options::overwrite_existing);
    flip_byte(bad, "/series/sigma");
    const auto before = fs::file_size(bad);
    const CliResult r =
        run_cli(dir, with({"run", "--restart", bad, "--set", "shear.steps=3100"}, quiet));
    CHECK(r.code == 4);
    CHECK(r.lines() == 1);
    CHECK(r.err.find("/series/sigma") != std::string::npos);
    CHECK(fs::file_size(bad) == before);
    CHECK(int_attr(bad, "/", "complete") == 1);
  }
}

TEST_CASE("integrity: a run killed and restarted twice verifies as continuous; gaps do not") {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TempDir dir("integrity_restarts");
  const std::string scene = dir.write("scene.toml", checkpointed_scene);
  const std::string full = dir.file("full.h5"), run = dir.file("run.h5");
  REQUIRE(run_binary(with({"run", scene, "-o", full}, quiet)) == 0);

  // Flushes far more often than it checkpoints: each kill leaves rows past the checkpoint,
  // which the restart must cut back and write again, not repeat.
  const std::string kill = std::string(app::sigkill_at_step_env);
  const std::vector<std::string> often = {"--set", "output.flush_seconds=1e-4"};
  int status =
      wait_status(spawn(with(with({"run", scene, "-o", run}, quiet), often), {kill + "=1230"}));
  REQUIRE(WIFSIGNALED(status));
  app::FileReport r = app::verify_file(run);
  CHECK(r.sound()); // incomplete, but it restarts
  CHECK(!r.complete);
  CHECK(r.checkpoint.restartable);
  CHECK(r.checkpoint.step == 1000);
  status =
      wait_status(spawn(with(with({"run", "--restart", run}, quiet), often), {kill + "=2240"}));
  REQUIRE(WIFSIGNALED(status));
  REQUIRE(run_binary(with({"run", "--restart", run}, quiet)) == 0);

  r = app::verify_file(run);
  CAPTURE(app::verdict_line(r));
  CHECK(r.sound());
  CHECK(r.complete);
  CHECK(r.restarts == 2);
  CHECK(r.continuity.empty());
  CHECK(r.unchecked() == 0);
  check_identical(full, run, {"output.flush_seconds", "run.restarts"});
  CHECK(verify_cli(dir, run).code == 0);

  // A piece missing from the series between two restarts: a gap.
  {
    const std::string gap = dir.file("gap.h5");
    fs::copy_file(run, gap);
    {
      h5::Handle f = h5::open_file(gap, true);
      h5::Handle g = h5::open_group(f.get(), "series");
      for (const std::string& path : h5::dataset_paths(g.get())) {
        const std::string name = path.substr(path.rfind('/') + 1);
        h5::Handle ds = h5::open_dataset(f.get(), path);
        h5::Handle type(H5Dget_type(ds.get()));
        const bool integer = H5Tget_class(type.get()) == H5T_INTEGER;
        ds.reset();
        auto cut = [](auto v) { // rows 100-119 (steps 1000-1190) go missing
          v.erase(v.begin() + 100, v.begin() + 120);
          return v;
        };
        h5::remove(g.get(), name);
        if (integer)
          h5::write_dataset<std::int64_t>(
              g.get(), name, cut(h5::read_dataset<std::int64_t>(h5::open_file(run).get(), path)),
              "1");
        else
          h5::write_dataset<double>(
              g.get(), name, cut(h5::read_dataset<double>(h5::open_file(run).get(), path)), "1");
      }
    }
    const app::FileReport bad = app::verify_file(gap);
    CHECK(!bad.sound());
    REQUIRE(bad.continuity.size() == 1);
    CHECK(bad.continuity[0].find("a gap, step 1200 follows step 990") != std::string::npos);
    const CliResult v = verify_cli(dir, gap);
    CHECK(v.code == 1);
    CHECK(v.err.find("NOT SOUND") != std::string::npos);
  }

  // The killed file without the rows its checkpoint continues from: it does not restart.
  {
    const std::string cut = dir.file("cut.h5");
    fs::copy_file(full, cut);
    {
      h5::Handle f = h5::open_file(cut, true);
      h5::write_attr(f.get(), "complete", std::int64_t{0});
      h5::Handle g = h5::open_group(f.get(), "series");
      for (const std::string& path : h5::dataset_paths(g.get()))
        h5::truncate_dataset(f.get(), path, 50);
    }
    const app::FileReport bad = app::verify_file(cut);
    CHECK(!bad.sound());
    CHECK(!bad.checkpoint.restartable);
    CHECK(bad.checkpoint.problem.find("/series holds 50 of the 301 rows") != std::string::npos);
    CHECK(verify_cli(dir, cut).code == 1);
  }

  // A checkpoint dataset gone: it does not restart either.
  {
    const std::string gone = dir.file("gone.h5");
    fs::copy_file(full, gone);
    {
      h5::Handle f = h5::open_file(gone, true);
      h5::write_attr(f.get(), "complete", std::int64_t{0});
      h5::Handle g = h5::open_group(f.get(), "checkpoint/particles");
      h5::remove(g.get(), "vx");
    }
    const app::FileReport bad = app::verify_file(gone);
    CHECK(!bad.sound());
    CHECK(!bad.checkpoint.restartable);
    CHECK(!bad.checkpoint.problem.empty());
  }
}

TEST_CASE("integrity: compressed and uncompressed files give identical analyses") {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TempDir dir("integrity_compression");
  const std::string scene = dir.write("scene.toml", checkpointed_scene);
  const std::string run = dir.file("run.h5");
  REQUIRE(run_binary(with({"run", scene, "-o", run}, quiet)) == 0);
  analysis::AnalyzeOptions o;
  o.mle.bootstrap = 50;
  const std::string packed = analysis::summary_json(analysis::analyze_runs({run}, o)).dump();
  {
    h5::Handle f = h5::open_file(run);
    CHECK(h5::dataset_info(f.get(), "/series/sigma").compressed);
  }
  // The same values stored as files before the checksums stored them: no filter at all.
  for (const char* group : {"series", "avalanches", "spectrum"})
    restore_as(run, group, {.checksum = false, .compress = false});
  {
    h5::Handle f = h5::open_file(run);
    CHECK(!h5::dataset_info(f.get(), "/series/sigma").compressed);
    CHECK(!h5::dataset_info(f.get(), "/series/sigma").checksum);
  }
  const std::string plain = analysis::summary_json(analysis::analyze_runs({run}, o)).dump();
  CHECK(packed == plain);
  // verify says what the uncompressed copy lacks.
  const app::FileReport r = app::verify_file(run);
  CHECK(r.sound());
  REQUIRE(r.lacks.size() == 1);
  CHECK(r.lacks[0].find("Fletcher32 checksums") != std::string::npos);
}

TEST_CASE("integrity: a run file written before the checksums reads, verifies and restarts") {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TempDir dir("integrity_old");
  const std::string old = unpack_old_format_run(dir, "old.h5");

  const Run run = read_run(old);
  CHECK(run.complete);
  CHECK(!run.series.strain.empty());
  CHECK(run.total.present);
  const app::FileReport r = app::verify_file(old);
  CAPTURE(app::verdict_line(r));
  CHECK(r.sound());
  CHECK(r.format_version == 1);
  CHECK(r.unchecked() > 0);
  REQUIRE(r.lacks.size() == 1);
  CHECK(r.lacks[0].find("written before run-file format 2") != std::string::npos);
  CHECK(r.checkpoint.restartable);
  CHECK(verify_cli(dir, old).code == 0);

  // It continues: the old datasets keep their layout, the file verifies as continuous.
  REQUIRE(run_binary(with({"run", "--restart", old, "--set", "shear.steps=400"}, quiet)) == 0);
  const app::FileReport after = app::verify_file(old);
  CAPTURE(app::verdict_line(after));
  CHECK(after.sound());
  CHECK(after.restarts == 1);
}
