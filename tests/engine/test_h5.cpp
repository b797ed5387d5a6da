// The one HDF5 layer (engine/h5, issue 12): one-line errors naming the cause, the object and the
// file, no HDF5 stack unless verbose; real write failures (the kernel's file-size limit) become
// h5::IoError; the space reservation refuses before it writes and gives back what a burst did
// not use, and the run file's estimates bound what its bursts add.
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include <doctest/doctest.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include "engine/checkpoint.hpp"
#include "engine/h5.hpp"
#include "engine/run_file.hpp"
#include "support/scene_runner.hpp"
#include "systems/plan.hpp"

namespace fs = std::filesystem;
using namespace av;

namespace {

struct Scratch {
  fs::path dir = fs::temp_directory_path() / ("avalanche_test_h5_" + std::to_string(getpid()));
  Scratch() { fs::create_directories(dir); }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::string file(const std::string& name) const { return (dir / name).string(); }
};

/// What `f` writes to stderr (fd 2), captured through a temporary file.
template <class F> std::string stderr_of(F&& f) {
  std::fflush(stderr);
  const std::string path = (fs::temp_directory_path() /
                            ("avalanche_test_h5_stderr_" + std::to_string(getpid()) + ".txt"))
                               .string();
  const int saved = dup(STDERR_FILENO);
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  dup2(fd, STDERR_FILENO);
  close(fd);
  f();
  std::fflush(stderr);
  dup2(saved, STDERR_FILENO);
  close(saved);
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fs::remove(path);
  return text;
}

/// The message of the h5::Error `f` throws ("" if none).
template <class F> std::string error_of(F&& f, bool* io = nullptr) {
  try {
    f();
  } catch (const h5::IoError& e) {
    if (io)
      *io = true;
    return e.what();
  } catch (const h5::Error& e) {
    if (io)
      *io = false;
    return e.what();
  }
  return "";
}

/// A soft RLIMIT_FSIZE for this process, SIGXFSZ ignored, both restored at scope exit.
struct FileSizeLimit {
  struct rlimit saved {};
  void (*old_handler)(int);
  explicit FileSizeLimit(rlim_t bytes) : old_handler(std::signal(SIGXFSZ, SIG_IGN)) {
    REQUIRE(getrlimit(RLIMIT_FSIZE, &saved) == 0);
    struct rlimit lim = saved;
    lim.rlim_cur = bytes;
    REQUIRE(setrlimit(RLIMIT_FSIZE, &lim) == 0);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &saved);
    std::signal(SIGXFSZ, old_handler);
  }
};

bool one_line(const std::string& s) {
  return !s.empty() && s.find('\n') == std::string::npos;
}

} // namespace

TEST_CASE("h5: failures are one line naming the cause, the object and the file; no HDF5 stack") {
  Scratch tmp;
  const std::string missing = tmp.file("missing.h5");
  bool io = true;
  std::string msg;
  const std::string printed =
      stderr_of([&] { msg = error_of([&] { h5::open_file(missing); }, &io); });
  CHECK(one_line(msg));
  CHECK(msg.find("No such file or directory") != std::string::npos);
  CHECK(msg.find(missing) != std::string::npos);
  CHECK_FALSE(io); // a wrong path is not a storage failure
  CHECK(printed.empty());

  const std::string text = tmp.file("text.h5");
  std::ofstream(text) << "not hdf5\n";
  msg = error_of([&] { h5::open_file(text); });
  CHECK(msg.find("not an HDF5 file") != std::string::npos);
  CHECK(msg.find(text) != std::string::npos);

  const std::string path = tmp.file("a.h5");
  h5::Handle f = h5::create_file(path, false);
  h5::Handle g = h5::create_group(f.get(), "series/more");
  msg = error_of([&] { h5::read_dataset<double>(g.get(), "sigma"); });
  CHECK(one_line(msg));
  CHECK(msg.find("/series/more/sigma in " + path) != std::string::npos);
  msg = error_of([&] { h5::read_attr_int(g.get(), "count"); });
  CHECK(msg.find("attribute count") != std::string::npos);
  CHECK(msg.find("/series/more in " + path) != std::string::npos);
  // An existing file is refused atomically without overwrite.
  f.reset();
  msg = error_of([&] { h5::create_file(path, false); });
  CHECK(msg.find(path) != std::string::npos);

  h5::set_verbose(true);
  const std::string stack = stderr_of([&] { error_of([&] { h5::open_file(missing); }); });
  h5::set_verbose(false);
  CHECK(stack.find("HDF5-DIAG") != std::string::npos);
}

TEST_CASE("h5: typed datasets, attributes and appends round trip") {
  Scratch tmp;
  h5::Handle f = h5::create_file(tmp.file("t.h5"), true);
  const std::vector<double> d{1.5, -2, 1e-300};
  const std::vector<std::int64_t> i{-1, 0, std::int64_t{1} << 60};
  const std::vector<std::uint32_t> u{0, 4294967295u};
  const std::vector<std::uint8_t> b{0, 255, 7};
  h5::write_dataset<double>(f.get(), "d", d, "m/t0^2");
  h5::write_dataset<std::int64_t>(f.get(), "i", i, "1");
  h5::write_dataset<std::uint32_t>(f.get(), "u", u, "");
  h5::write_dataset<std::uint8_t>(f.get(), "b", b, "");
  CHECK(h5::read_dataset<double>(f.get(), "d") == d);
  CHECK(h5::read_dataset<std::int64_t>(f.get(), "i") == i);
  CHECK(h5::read_dataset<std::uint32_t>(f.get(), "u") == u);
  CHECK(h5::read_dataset<std::uint8_t>(f.get(), "b") == b);
  h5::Handle ds = h5::open_dataset(f.get(), "d");
  CHECK(h5::attr_string(ds.get(), "units") == "m/t0^2");

  h5::write_attr(f.get(), "s", std::string());
  h5::write_attr(f.get(), "x", 2.5);
  h5::write_attr(f.get(), "x", 3.5); // replaced
  h5::write_attr(f.get(), "n", std::int64_t{7});
  const auto all = h5::read_attributes(f.get());
  CHECK(std::get<std::string>(all.at("s")).empty());
  CHECK(std::get<double>(all.at("x")) == 3.5);
  CHECK(h5::attr_double(f.get(), "n") == 7.0); // integers read as numbers
  CHECK_FALSE(h5::attr_int(f.get(), "x"));     // a float is not an integer

  h5::Appendable<double> a(f.get(), "grow", "1", 4);
  // The first element allocates a whole chunk, with its 4-byte checksum.
  CHECK(a.growth(1) == 4 * sizeof(double) + 4);
  a.append(std::vector<double>{1, 2, 3});
  CHECK(a.growth(1) == 0); // the chunk has room
  CHECK(a.growth(6) == 2 * (4 * sizeof(double) + 4));
  a.append(std::vector<double>{4, 5});
  h5::truncate_dataset(f.get(), "grow", 4);
  CHECK(h5::read_dataset<double>(f.get(), "grow") == std::vector<double>{1, 2, 3, 4});
  CHECK(h5::Appendable<double>::open(f.get(), "grow").chunk() == 4);
}

TEST_CASE("h5: attribute checksums cover values, not creation order") {
  Scratch tmp;
  h5::Handle f = h5::create_file(tmp.file("c.h5"), true);
  h5::Handle a = h5::create_group(f.get(), "a"), b = h5::create_group(f.get(), "b");
  h5::write_attr(a.get(), "x", 1.0);
  h5::write_attr(a.get(), "y", std::string("s"));
  h5::write_attr(b.get(), "y", std::string("s"));
  h5::write_attr(b.get(), "x", 1.0);
  const char* none[] = {"unused"};
  CHECK(h5::attributes_crc(a.get(), none) == h5::attributes_crc(b.get(), none));
  h5::write_attr(b.get(), "x", std::nextafter(1.0, 2.0));
  CHECK(h5::attributes_crc(a.get(), none) != h5::attributes_crc(b.get(), none));
  const char* skip_x[] = {"x"};
  CHECK(h5::attributes_crc(a.get(), skip_x) == h5::attributes_crc(b.get(), skip_x));
}

TEST_CASE("h5: a write the kernel refuses (file-size limit) is an IoError naming the file") {
  Scratch tmp;
  const std::string path = tmp.file("limited.h5");
  h5::Handle f = h5::create_file(path, true);
  h5::flush(f.get());
  const auto size = fs::file_size(path);
  const std::vector<double> big(200000, 1.0);
  {
    const FileSizeLimit limit(size + 4096);
    // The reservation is refused before anything is written.
    bool io = false;
    std::string msg = error_of([&] { h5::reserve(f.get(), 1 << 20, "a test burst"); }, &io);
    CHECK(io);
    CHECK(one_line(msg));
    CHECK(msg.find("File too large writing a test burst to " + path) != std::string::npos);
    CHECK(msg.find("ulimit -f") != std::string::npos);
    CHECK(fs::file_size(path) == size);
    // Without one, HDF5's own write fails (in H5Dwrite or at the flush).
    msg = error_of(
        [&] {
          h5::write_dataset<double>(f.get(), "big", big, "1");
          h5::flush(f.get());
        },
        &io);
    CHECK(io);
    CHECK(one_line(msg));
    CHECK(msg.find("File too large") != std::string::npos);
    CHECK(msg.find(path) != std::string::npos);
  }
  // With the limit gone, writes go through again and the file closes and reopens cleanly.
  h5::write_dataset<double>(f.get(), "again", big, "1");
  CHECK_NOTHROW(f.close());
  h5::Handle r = h5::open_file(path);
  CHECK(h5::read_dataset<double>(r.get(), "again") == big);
}

TEST_CASE("h5: the test injection fills the disk; a flush gives back an unused reservation") {
  Scratch tmp;
  const std::string path = tmp.file("r.h5");
  h5::Handle f = h5::create_file(path, true);
  h5::flush(f.get());
  h5::reserve(f.get(), 8 << 20, "a burst");
  CHECK(fs::file_size(path) >= (8u << 20));
  h5::write_dataset<double>(f.get(), "small", std::vector<double>(100, 2.0), "1");
  h5::flush(f.get());
  CHECK(fs::file_size(path) == h5::file_size(f.get()));
  CHECK(fs::file_size(path) < (1u << 20));

  h5::set_disk_limit_for_tests(fs::file_size(path) + 1000);
  bool io = false;
  const std::string msg = error_of([&] { h5::reserve(f.get(), 4096, "the next burst"); }, &io);
  h5::set_disk_limit_for_tests(0);
  CHECK(io);
  CHECK(msg.find("No space left on device writing the next burst to " + path) != std::string::npos);
  CHECK(msg.find("AVALANCHE_TEST_DISK_BYTES") != std::string::npos);
}

TEST_CASE("run file: every burst stays within the space it reserved") {
  Scratch tmp;
  SceneConfig s = test::small_scene(256, 0.1);
  s.output.path = tmp.file("run.h5");
  s.output.series_every = 1;
  s.output.snapshot_every = 0.01;
  s.analysis.spectrum = true;
  s.analysis.spectrum_segment = 64;
  const Derived d = derive(s);
  World w = test::packed(s);
  RunFile out(s.output.path, true);
  out.write_header(s, d);
  sys::Plan plan = sys::make_plan(s, d, &out);
  Schedule steps(plan.systems);
  for (int k = 1; k <= 600; ++k) {
    steps.run_step_sequential(w);
    if (k % 50 == 0) {
      sys::flush_online(*plan.state, out);
      out.flush(w.box.strain);
    }
    if (k % 200 == 0) {
      CheckpointExtras x;
      out.write_checkpoint(w, x);
    }
  }
  out.write_snapshot(w);
  out.mark_complete(w.box.strain);
  CHECK(out.snapshots_written() > 3);
  CHECK(out.last_checkpoint_step() == 600);
  CHECK(out.reservation_overruns() == 0);
  CHECK(out.has_data());
  CHECK_FALSE(out.damaged());
}

TEST_CASE("h5: every dataset is checksummed; a flipped byte is refused naming the dataset") {
  Scratch tmp;
  const std::string path = tmp.file("sums.h5");
  std::vector<double> ramp(10000);
  for (std::size_t k = 0; k < ramp.size(); ++k)
    ramp[k] = 0.5 * static_cast<double>(k);
  {
    h5::Handle f = h5::create_file(path, true);
    h5::write_dataset<double>(f.get(), "plain", ramp, "1");
    h5::write_dataset<double>(f.get(), "packed", ramp, "1", h5::compressed);
    h5::write_dataset<double>(f.get(), "empty", std::vector<double>{}, "1");
    h5::write_dataset<double>(f.get(), "old", ramp, "1", {.checksum = false, .compress = false});
    h5::Appendable<std::int64_t> a(f.get(), "grow", "1", 1000, h5::compressed);
    std::vector<std::int64_t> steps(2500);
    for (std::size_t k = 0; k < steps.size(); ++k)
      steps[k] = static_cast<std::int64_t>(10 * k);
    a.append(steps);
    a.append(steps);
    CHECK(a.growth(1) == h5::append_growth(5000, 1, 1000, 8, true));
  }
  h5::Handle f = h5::open_file(path);
  const h5::DatasetInfo plain = h5::dataset_info(f.get(), "plain");
  CHECK((plain.chunked && plain.checksum && !plain.compressed && plain.length == 10000));
  const h5::DatasetInfo packed = h5::dataset_info(f.get(), "packed");
  CHECK((packed.checksum && packed.compressed));
  CHECK(!h5::dataset_info(f.get(), "empty").chunked);
  CHECK(!h5::dataset_info(f.get(), "old").checksum);
  const h5::DatasetInfo grow = h5::dataset_info(f.get(), "grow");
  CHECK((grow.chunk == 1000 && grow.length == 5000 && grow.compressed && grow.checksum));
  CHECK(h5::Appendable<std::int64_t>::open(f.get(), "grow").growth(1) ==
        h5::append_growth(5000, 1, 1000, 8, true));
  CHECK(h5::read_dataset<double>(f.get(), "packed") == ramp);
  CHECK(h5::dataset_paths(f.get()) ==
        std::vector<std::string>{"/empty", "/grow", "/old", "/packed", "/plain"});
  for (const char* name : {"plain", "packed", "empty", "old", "grow"})
    CHECK_NOTHROW(h5::read_through(f.get(), name));
  // The compressed ramp is stored in a fraction of its bytes; the checksum adds 4 a chunk.
  CHECK(h5::chunk_location(f.get(), "packed", 0).second < 80000 / 4);
  CHECK(h5::chunk_location(f.get(), "plain", 0).second == 80000 + 4);
  CHECK(h5::chunk_location(f.get(), "old", 0).second == 80000);
  f.reset();

  // A flipped byte in each: the checksummed ones are refused, the old one reads back wrong.
  for (const char* name : {"plain", "packed", "grow", "old"}) {
    CAPTURE(name);
    const std::string copy = tmp.file(std::string("flip_") + name + ".h5");
    fs::copy_file(path, copy, fs::copy_options::overwrite_existing);
    std::uint64_t at = 0, size = 0;
    {
      h5::Handle g = h5::open_file(copy);
      std::tie(at, size) = h5::chunk_location(g.get(), name, 0);
    }
    const int fd = ::open(copy.c_str(), O_RDWR);
    REQUIRE(fd >= 0);
    unsigned char b = 0;
    REQUIRE(pread(fd, &b, 1, static_cast<off_t>(at + size / 3)) == 1);
    b ^= 0x01;
    REQUIRE(pwrite(fd, &b, 1, static_cast<off_t>(at + size / 3)) == 1);
    ::close(fd);
    h5::Handle g = h5::open_file(copy);
    if (std::string(name) == "old") {
      CHECK(h5::read_dataset<double>(g.get(), name) != ramp); // what the checksums prevent
      continue;
    }
    bool io = false;
    const std::string msg = error_of([&] { h5::read_through(g.get(), name); }, &io);
    CHECK(io);
    CHECK(msg == "damaged data (a chunk's Fletcher32 checksum does not match) reading /" +
                     std::string(name) + " in " + copy);
    if (std::string(name) != "grow") {
      const std::string again = error_of([&] { h5::read_dataset<double>(g.get(), name); }, &io);
      CHECK(io);
      CHECK(again == msg);
    }
  }
}
