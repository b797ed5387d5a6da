#pragma once
// Helpers of the tests that run whole runs: temporary directories, reading a run file back object
// by object, and the built `avalanche` binary as a child process (AVALANCHE_BIN).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <fcntl.h>
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

namespace av::test {

/// N = 128 at a large strain step: a few thousand steps hold dozens of rebuilds and avalanches,
/// checkpoints every 500 steps, snapshots, the online spectrum; a whole run takes well under a
/// second.
inline constexpr const char* checkpointed_scene = R"(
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
  std::filesystem::path path;
  explicit TempDir(const std::string& name)
      : path(std::filesystem::temp_directory_path() /
             ("avalanche_test_" + name + "_" + std::to_string(getpid()))) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path / name).string(); }
  /// Writes `text` to `name` in the directory; returns its path.
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = file(name);
    std::ofstream(p) << text;
    return p;
  }
};

#ifdef AVALANCHE_SOURCE_DIR
/// tests/data/old-format-run.h5.gz (a run file of run-file format 1, tests/data/README.md)
/// unpacked into `dir` as `name`; returns its path.
inline std::string unpack_old_format_run(const TempDir& dir, const std::string& name) {
  const std::string out = dir.file(name);
  const std::string fixture =
      std::string(AVALANCHE_SOURCE_DIR) + "/tests/data/old-format-run.h5.gz";
  REQUIRE(std::system(("gzip -dc " + fixture + " > " + out).c_str()) == 0);
  return out;
}
#endif

// ---- reading a run file back: every object's bytes, keyed by path ----------------------------

/// path -> raw bytes (in native layout) of each dataset, and path@attr -> bytes of each
/// attribute, strings as their text.
using Contents = std::map<std::string, std::vector<unsigned char>>;

inline std::vector<unsigned char> read_attr_bytes(hid_t attr) {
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

inline void read_attrs(hid_t obj, const std::string& path, Walk& walk) {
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

inline herr_t visit(hid_t root, const char* name, const H5O_info_t* info, void* data) {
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
inline Contents contents(const std::string& path, const std::set<std::string>& skip) {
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
inline void check_identical(const std::string& a, const std::string& b,
                            std::set<std::string> skip = {}, std::size_t min_objects = 100) {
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

inline std::int64_t int_attr(const std::string& file, const std::string& object,
                             const std::string& name) {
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

// ---- child processes: the built `avalanche` binary ------------------------------------------

/// Starts `avalanche args...` with extra environment entries; with `stderr_path`, stderr goes
/// there and stdout to /dev/null (else both are inherited).
inline pid_t spawn(const std::vector<std::string>& args, const std::vector<std::string>& env = {},
                   const std::string& stderr_path = {}) {
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    for (const std::string& e : env)
      putenv(const_cast<char*>(e.c_str()));
    if (!stderr_path.empty()) { // stderr to the file, stdout (help, tables) away
      const int fd = open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int null = open("/dev/null", O_WRONLY);
      if (fd < 0 || null < 0 || dup2(fd, STDERR_FILENO) < 0 || dup2(null, STDOUT_FILENO) < 0)
        _exit(126);
      close(fd);
      close(null);
    }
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

inline int wait_status(pid_t pid) {
  int status = 0;
  REQUIRE(waitpid(pid, &status, 0) == pid);
  return status;
}

/// Exit code of a child that must have exited (not been killed).
inline int exit_code(int status) {
  REQUIRE_MESSAGE(WIFEXITED(status), "avalanche was killed by signal ", WTERMSIG(status));
  return WEXITSTATUS(status);
}

inline int run_binary(const std::vector<std::string>& args,
                      const std::vector<std::string>& env = {}) {
  return exit_code(wait_status(spawn(args, env)));
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// What a finished child left: its exit code and what it wrote to stderr.
struct CliResult {
  int code = -1;
  std::string err;
  /// Lines written to stderr.
  long lines() const { return static_cast<long>(std::count(err.begin(), err.end(), '\n')); }
};

/// Runs `avalanche args...` to its end, capturing stderr in `dir`.
inline CliResult run_cli(const TempDir& dir, const std::vector<std::string>& args,
                         const std::vector<std::string>& env = {}) {
  const std::string err = dir.file("stderr.txt");
  CliResult r;
  r.code = exit_code(wait_status(spawn(args, env, err)));
  r.err = read_text(err);
  return r;
}

} // namespace av::test
