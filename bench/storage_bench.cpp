// avalanche-storage-bench: what the run file's storage filters cost, dataset by dataset. Takes
// a run file (e.g. N = 8192 with output.series_every = 1 over a short run), writes each of its
// datasets again into a scratch file the way the engine writes it (appends of --flush-rows
// rows, each followed by a flush, for /series and /avalanches; whole datasets for snapshots
// and the spectrum) once per storage: none (files before the checksums), checksummed
// (Fletcher32) and compressed (shuffle + deflate 1 + Fletcher32). One JSON line per dataset
// and storage: stored bytes, raw bytes, and the write's CPU time per element (median of
// --repeat). CPU time rather than wall time: the machine is shared. For counts that do not
// depend on the machine's load at all, run one storage under callgrind and compare totals:
//   valgrind --tool=callgrind avalanche-storage-bench RUN.h5 --only compressed --group series
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "engine/h5.hpp"

namespace {

namespace h5 = av::h5;

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Storage {
  const char* name;
  h5::Filters filters;
};
constexpr Storage storages[] = {
    {"none", h5::unfiltered}, {"checksummed", h5::checksummed}, {"compressed", h5::compressed}};

bool appended(const std::string& path) {
  return path.starts_with("/series/") || path.starts_with("/avalanches/");
}

/// Writes `v` as the engine would into a fresh file; returns the dataset's stored bytes.
template <class T>
std::uint64_t write_once(const std::string& scratch, const std::vector<T>& v, bool append,
                         std::size_t flush_rows, h5::Filters filters) {
  h5::Handle f = h5::create_file(scratch, true);
  if (append) {
    h5::Appendable<T> a(f.get(), "d", "1", h5::Appendable<T>::default_chunk, filters);
    for (std::size_t at = 0; at < v.size(); at += flush_rows) {
      const std::size_t n = std::min(flush_rows, v.size() - at);
      a.append(std::span<const T>(v.data() + at, n));
      h5::flush(f.get(), false);
    }
  } else {
    h5::write_dataset<T>(f.get(), "d", v, "1", filters);
    h5::flush(f.get(), false);
  }
  h5::Handle ds = h5::open_dataset(f.get(), "d");
  return H5Dget_storage_size(ds.get());
}

template <class T>
void measure(hid_t run, const std::string& path, const std::string& scratch, int repeat,
             std::size_t flush_rows, const std::string& only) {
  const std::vector<T> v = h5::read_dataset<T>(run, path);
  if (v.empty())
    return;
  const bool append = appended(path);
  for (const Storage& s : storages) {
    if (!only.empty() && only != s.name)
      continue;
    std::vector<double> cpu;
    std::uint64_t bytes = 0;
    for (int r = 0; r < repeat; ++r) {
      const double t0 = cpu_seconds();
      bytes = write_once(scratch, v, append, flush_rows, s.filters);
      cpu.push_back(cpu_seconds() - t0);
    }
    std::sort(cpu.begin(), cpu.end());
    nlohmann::json j{
        {"dataset", path},
        {"storage", s.name},
        {"elements", v.size()},
        {"raw_bytes", v.size() * sizeof(T)},
        {"stored_bytes", bytes},
        {"ratio", static_cast<double>(bytes) / static_cast<double>(v.size() * sizeof(T))},
        {"cpu_ns_per_element", 1e9 * cpu[cpu.size() / 2] / static_cast<double>(v.size())},
        {"repeat", repeat}};
    std::printf("%s\n", j.dump().c_str());
    std::fflush(stdout);
  }
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"avalanche-storage-bench: bytes and write cost of the run file's storage filters"};
  std::string run_path, only, group;
  int repeat = 5;
  std::size_t flush_rows = 10000;
  app.add_option("run", run_path, "run file to take the data from")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--repeat", repeat, "writes per dataset and storage (median CPU time)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--flush-rows", flush_rows, "rows per appended burst (series, avalanches)")
      ->check(CLI::Range(1, 1 << 30));
  app.add_option("--only", only, "one storage only: none, checksummed or compressed")
      ->check(CLI::IsMember({"none", "checksummed", "compressed"}));
  app.add_option("--group", group, "only datasets below this group (series, avalanches, ...)");
  CLI11_PARSE(app, argc, argv);
  h5::skip_cleanup_at_exit();
  try {
    h5::Handle run = h5::open_file(run_path);
    const std::string scratch = (std::filesystem::temp_directory_path() /
                                 ("avalanche-storage-bench-" + std::to_string(getpid()) + ".h5"))
                                    .string();
    for (const std::string& path : h5::dataset_paths(run.get())) {
      if (path.starts_with("/checkpoint"))
        continue; // the checkpoint's layout is the checkpoint's (engine/checkpoint.cpp)
      if (!group.empty() && !path.starts_with("/" + group + "/"))
        continue;
      h5::Handle ds = h5::open_dataset(run.get(), path);
      h5::Handle type(H5Dget_type(ds.get()));
      if (H5Tget_class(type.get()) == H5T_FLOAT)
        measure<double>(run.get(), path, scratch, repeat, flush_rows, only);
      else
        measure<std::int64_t>(run.get(), path, scratch, repeat, flush_rows, only);
    }
    std::filesystem::remove(scratch);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "avalanche-storage-bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
