#include "engine/h5.hpp"

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <boost/crc.hpp>

namespace av::h5 {
namespace {

std::atomic<bool> verbose_errors{false};

// HDF5 keeps its error-stack settings per thread (Debian builds it thread-safe): every entry
// point switches the automatic printing off on the calling thread once.
void quiet() {
  thread_local bool done = false;
  if (!done) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    done = true;
  }
}

// ---- errors ------------------------------------------------------------------------------

struct Cause {
  std::string text;
  int error_number = 0;
  bool damaged_file = false;
};

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r')
      c = ' ';
  return s;
}

// The most specific entry of the stack says what really went wrong; the low-level driver
// entries carry "errno = N, error message = '...'" in their description.
herr_t take_deepest(unsigned n, const H5E_error2_t* e, void* data) {
  if (n != 0)
    return 0;
  Cause& c = *static_cast<Cause*>(data);
  const std::string desc = one_line(e->desc ? e->desc : "");
  if (const auto p = desc.find("errno = "); p != std::string::npos)
    c.error_number = std::atoi(desc.c_str() + p + 8);
  std::string os_message;
  if (const auto p = desc.find("error message = '"); p != std::string::npos) {
    const auto end = desc.find('\'', p + 17);
    os_message = desc.substr(p + 17, end == std::string::npos ? end : end - p - 17);
  }
  // A file shorter than its superblock says, or addresses past its end: damaged on disk.
  c.damaged_file = e->min_num == H5E_TRUNCATED || e->min_num == H5E_OVERFLOW;
  // A chunk whose Fletcher32 checksum does not match, or whose deflate stream is broken (the
  // checksum is checked first, so this is a chunk damaged before the checksums existed).
  const bool bad_checksum = desc.find("Fletcher32") != std::string::npos;
  const bool bad_stream = e->maj_num == H5E_PLINE || desc.starts_with("inflate()");
  if (bad_checksum || bad_stream) {
    c.damaged_file = true;
    c.text = bad_checksum ? "damaged data (a chunk's Fletcher32 checksum does not match)"
                          : "damaged data (a chunk does not decompress)";
  } else if (!os_message.empty())
    c.text = desc.starts_with("unable to lock file")
                 ? "the file is in use by another process (" + os_message + ")"
                 : os_message;
  else if (desc.starts_with("file signature not found"))
    c.text = "not an HDF5 file (file signature not found)";
  else if (!desc.empty())
    c.text = desc;
  else if (char* minor = H5Eget_minor(e->min_num)) {
    c.text = minor;
    H5free_memory(minor);
  }
  return 0;
}

// Reads (and clears) the current thread's error stack. Must run before any other HDF5 call,
// which would reset the stack.
Cause take_cause() {
  Cause c;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, take_deepest, &c);
  if (verbose_errors.load(std::memory_order_relaxed))
    H5Eprint2(H5E_DEFAULT, stderr);
  H5Eclear2(H5E_DEFAULT);
  if (c.text.empty())
    c.text = "HDF5 error";
  return c;
}

bool storage_failure(const Cause& c) {
  switch (c.error_number) {
  case ENOSPC:
  case EFBIG:
  case EDQUOT:
  case EIO:
  case EROFS:
    return true;
  default:
    return c.damaged_file;
  }
}

[[noreturn]] void raise(const Cause& c, const std::string& doing) {
  const std::string msg = c.text + " " + doing;
  if (storage_failure(c))
    throw IoError(msg, c.error_number);
  throw Error(msg);
}

std::string join(const std::string& base, const std::string& name) {
  if (name.empty())
    return base;
  if (name.starts_with('/') || base.empty())
    return name;
  return base == "/" ? "/" + name : base + "/" + name;
}

// "/series/sigma in out.h5" for `name` below `loc`.
std::string where(hid_t loc, const std::string& name) {
  const std::string file = file_name(loc);
  return join(object_path(loc), name) + (file.empty() ? "" : " in " + file);
}

/// Throws for a failed call on `name` below `loc`; `doing` is a gerund ("writing").
[[noreturn]] void fail(hid_t loc, const std::string& name, const std::string& doing) {
  const Cause c = take_cause();
  raise(c, doing + " " + where(loc, name));
}

void check(herr_t status, hid_t loc, const std::string& name, const std::string& doing) {
  if (status < 0)
    fail(loc, name, doing);
}

Handle checked(hid_t id, hid_t loc, const std::string& name, const std::string& doing) {
  if (id < 0)
    fail(loc, name, doing);
  return Handle(id);
}

// ---- types -------------------------------------------------------------------------------

/// The HDF5 types of an element: in memory, and as stored (little-endian IEEE and two's
/// complement, whatever the writing machine).
struct Types {
  hid_t memory, stored;
};
template <class T> Types types_of() {
  if constexpr (std::is_same_v<T, double>)
    return {H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE};
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return {H5T_NATIVE_INT64, H5T_STD_I64LE};
  else if constexpr (std::is_same_v<T, std::uint32_t>)
    return {H5T_NATIVE_UINT32, H5T_STD_U32LE};
  else
    return {H5T_NATIVE_UINT8, H5T_STD_U8LE};
}
template <class T> hid_t native() {
  return types_of<T>().memory;
}
template <class T> hid_t stored() {
  return types_of<T>().stored;
}

// ---- disk space --------------------------------------------------------------------------

std::atomic<std::uint64_t> disk_limit{0};
std::atomic<bool> reserve_enabled{true};

void read_test_environment() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (const char* v = std::getenv("AVALANCHE_TEST_DISK_BYTES"); v && *v)
      disk_limit = std::strtoull(v, nullptr, 10);
    if (const char* v = std::getenv("AVALANCHE_TEST_NO_RESERVE"); v && std::strcmp(v, "1") == 0)
      reserve_enabled = false;
  });
}

int descriptor(hid_t file) {
  void* handle = nullptr;
  if (H5Fget_vfd_handle(file, H5P_DEFAULT, &handle) < 0 || !handle)
    fail(file, "", "getting the file descriptor of");
  return *static_cast<int*>(handle); // the default (sec2) driver's handle is an int fd
}

// What the file may still grow by: the file system's free space, the file-size limit.
std::string room_left(int fd, off_t size) {
  std::string room;
  struct statvfs fs {};
  if (fstatvfs(fd, &fs) == 0)
    room =
        human_bytes(static_cast<double>(fs.f_bavail) * static_cast<double>(fs.f_frsize)) + " free";
  struct rlimit lim {};
  if (getrlimit(RLIMIT_FSIZE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY) {
    const double left =
        std::max(0.0, static_cast<double>(lim.rlim_cur) - static_cast<double>(size));
    room += (room.empty() ? "" : ", ") + std::string("the file-size limit (ulimit -f) allows ") +
            human_bytes(left) + " more";
  }
  if (const std::uint64_t limit = disk_limit.load())
    room = human_bytes(std::max(0.0, static_cast<double>(limit) - static_cast<double>(size))) +
           " free (AVALANCHE_TEST_DISK_BYTES)";
  return room;
}

// ---- attributes --------------------------------------------------------------------------

std::optional<std::string> read_string(hid_t attr) {
  Handle type(H5Aget_type(attr));
  if (!type || H5Tget_class(type.get()) != H5T_STRING)
    return std::nullopt;
  if (H5Tis_variable_str(type.get()) > 0) {
    Handle mem(H5Tcopy(H5T_C_S1));
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    char* buf = nullptr;
    if (H5Aread(attr, mem.get(), &buf) < 0)
      return std::nullopt;
    std::string s = buf ? buf : "";
    H5free_memory(buf);
    return s;
  }
  const std::size_t size = H5Tget_size(type.get());
  std::string s(size, '\0');
  Handle mem(H5Tcopy(H5T_C_S1));
  H5Tset_size(mem.get(), size);
  H5Tset_strpad(mem.get(), H5T_STR_NULLPAD);
  H5Tset_cset(mem.get(), H5Tget_cset(type.get())); // no ASCII <-> UTF-8 conversion exists
  if (H5Aread(attr, mem.get(), s.data()) < 0)
    return std::nullopt;
  s.resize(std::min(s.size(), s.find('\0')));
  return s;
}

bool scalar(hid_t attr) {
  Handle space(H5Aget_space(attr));
  return space && H5Sget_simple_extent_npoints(space.get()) == 1;
}

std::optional<AttrValue> read_value(hid_t attr) {
  Handle type(H5Aget_type(attr));
  if (!type || !scalar(attr))
    return std::nullopt;
  switch (H5Tget_class(type.get())) {
  case H5T_FLOAT: {
    double v = 0;
    if (H5Aread(attr, H5T_NATIVE_DOUBLE, &v) >= 0)
      return v;
    break;
  }
  case H5T_INTEGER: {
    std::int64_t v = 0;
    if (H5Aread(attr, H5T_NATIVE_INT64, &v) >= 0)
      return v;
    break;
  }
  case H5T_STRING:
    if (auto s = read_string(attr))
      return *s;
    break;
  default:
    break;
  }
  return std::nullopt;
}

herr_t collect(hid_t obj, const char* name, const H5A_info_t*, void* op) {
  Handle attr(H5Aopen(obj, name, H5P_DEFAULT));
  if (attr)
    if (auto v = read_value(attr.get()))
      (*static_cast<std::map<std::string, AttrValue>*>(op))[name] = *v;
  return 0;
}

Handle open_attr(hid_t obj, const std::string& name) {
  return checked(H5Aopen(obj, name.c_str(), H5P_DEFAULT), obj, "",
                 "opening attribute " + name + " of");
}

void write_attr_raw(hid_t obj, const std::string& name, hid_t file_type, hid_t mem_type,
                    hid_t space, const void* data) {
  if (H5Aexists(obj, name.c_str()) > 0)
    check(H5Adelete(obj, name.c_str()), obj, "", "replacing attribute " + name + " of");
  Handle a = checked(H5Acreate2(obj, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT), obj,
                     "", "creating attribute " + name + " of");
  check(H5Awrite(a.get(), mem_type, data), obj, "", "writing attribute " + name + " of");
}

struct CrcWalk {
  boost::crc_32_type crc;
  std::span<const char* const> skip;
};

herr_t crc_one(hid_t obj, const char* name, const H5A_info_t*, void* op) {
  CrcWalk& w = *static_cast<CrcWalk*>(op);
  for (const char* s : w.skip)
    if (std::strcmp(s, name) == 0)
      return 0;
  w.crc.process_bytes(name, std::strlen(name) + 1);
  Handle attr(H5Aopen(obj, name, H5P_DEFAULT));
  Handle type(attr ? H5Aget_type(attr.get()) : H5I_INVALID_HID);
  Handle space(attr ? H5Aget_space(attr.get()) : H5I_INVALID_HID);
  if (!type || !space)
    return -1;
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  switch (H5Tget_class(type.get())) {
  case H5T_FLOAT: {
    std::vector<double> v(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
    if (!v.empty() && H5Aread(attr.get(), H5T_NATIVE_DOUBLE, v.data()) < 0)
      return -1;
    w.crc.process_bytes(v.data(), v.size() * sizeof(double));
    break;
  }
  case H5T_INTEGER: {
    std::vector<std::int64_t> v(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
    if (!v.empty() && H5Aread(attr.get(), H5T_NATIVE_INT64, v.data()) < 0)
      return -1;
    w.crc.process_bytes(v.data(), v.size() * sizeof(std::int64_t));
    break;
  }
  default: {
    const auto s = read_string(attr.get());
    if (!s)
      return -1;
    w.crc.process_bytes(s->data(), s->size());
  }
  }
  return 0;
}

// ---- chunked layout ----------------------------------------------------------------------

/// Elements of the chunk write_dataset uses for a whole dataset: 1 MiB (HDF5's default chunk
/// cache), so a large snapshot column is checked piece by piece.
template <class T> constexpr std::size_t whole_chunk = (std::size_t{1} << 20) / sizeof(T);

/// Bytes a stored chunk of `raw` bytes may take: its Fletcher32 checksum, and deflate's worst
/// case for data it cannot shrink (5 bytes per 16 kB stored block plus the zlib frame).
std::uint64_t stored_chunk_bytes(std::uint64_t raw, bool compressed) {
  return raw + 4 + (compressed ? 5 * (raw / 16384 + 1) + 16 : 0);
}

/// A dataset-creation property list: 1-D chunks of `chunk` elements, shuffle + deflate when
/// asked, then Fletcher32 (last, so that it covers the bytes as stored and is checked first).
Handle chunked_layout(hid_t parent, const std::string& name, std::size_t chunk, Filters f) {
  Handle plist = checked(H5Pcreate(H5P_DATASET_CREATE), parent, name, "chunking");
  const hsize_t ch = std::max<std::size_t>(chunk, 1);
  check(H5Pset_chunk(plist.get(), 1, &ch), parent, name, "chunking");
  if (f.compress) {
    check(H5Pset_shuffle(plist.get()), parent, name, "setting the shuffle filter of");
    check(H5Pset_deflate(plist.get(), 1), parent, name, "setting the deflate filter of");
  }
  if (f.checksum)
    check(H5Pset_fletcher32(plist.get()), parent, name, "setting the checksum of");
  return plist;
}

/// A dataset-access property list whose chunk cache holds one chunk of `chunk_bytes`: an
/// appended dataset only ever touches its last chunk, and HDF5's default cache (1 MiB per open
/// dataset) would keep up to 32 filled chunks of each growing column in memory for the whole
/// run (24 MiB over the 25 columns of a long run).
Handle one_chunk_cache(hid_t parent, const std::string& name, std::size_t chunk_bytes) {
  Handle dapl = checked(H5Pcreate(H5P_DATASET_ACCESS), parent, name, "opening");
  check(H5Pset_chunk_cache(dapl.get(), 11, chunk_bytes, 1.0), parent, name,
        "sizing the chunk cache of");
  return dapl;
}

herr_t collect_dataset(hid_t, const char* name, const H5O_info_t* info, void* op) {
  if (info->type == H5O_TYPE_DATASET)
    static_cast<std::vector<std::string>*>(op)->push_back(name);
  return 0;
}

} // namespace

std::string human_bytes(double bytes) {
  char buf[48];
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB"};
  int k = 0;
  while (bytes >= 1024 && k < 5) {
    bytes /= 1024;
    ++k;
  }
  std::snprintf(buf, sizeof buf, k == 0 ? "%.0f %s" : "%.3g %s", bytes, units[k]);
  return buf;
}

// ---- verbosity, handles -------------------------------------------------------------------

void skip_cleanup_at_exit() {
  H5dont_atexit();
}

void set_verbose(bool on) {
  verbose_errors = on;
}
bool verbose() {
  return verbose_errors;
}

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    o.id_ = H5I_INVALID_HID;
  }
  return *this;
}

namespace {
herr_t close_id(hid_t id) {
  switch (H5Iget_type(id)) {
  case H5I_FILE:
    return H5Fclose(id);
  case H5I_GROUP:
    return H5Gclose(id);
  case H5I_DATASET:
    return H5Dclose(id);
  case H5I_DATASPACE:
    return H5Sclose(id);
  case H5I_DATATYPE:
    return H5Tclose(id);
  case H5I_ATTR:
    return H5Aclose(id);
  case H5I_GENPROP_LST:
    return H5Pclose(id);
  default:
    return H5Idec_ref(id) < 0 ? -1 : 0;
  }
}
} // namespace

void Handle::reset() noexcept {
  if (id_ >= 0) {
    quiet();
    close_id(id_);
    H5Eclear2(H5E_DEFAULT);
  }
  id_ = H5I_INVALID_HID;
}

void Handle::close() {
  if (id_ < 0)
    return;
  quiet();
  const bool is_file = H5Iget_type(id_) == H5I_FILE;
  const std::string name = is_file ? file_name(id_) : where(id_, "");
  const herr_t status = close_id(id_);
  id_ = H5I_INVALID_HID;
  if (status < 0) {
    const Cause c = take_cause();
    raise(c, "closing " + name);
  }
}

// ---- files -------------------------------------------------------------------------------

Handle create_file(const std::string& path, bool overwrite) {
  quiet();
  const hid_t f =
      H5Fcreate(path.c_str(), overwrite ? H5F_ACC_TRUNC : H5F_ACC_EXCL, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0)
    raise(take_cause(), "creating " + path);
  return Handle(f);
}

Handle open_file(const std::string& path, bool writable) {
  quiet();
  const hid_t f = H5Fopen(path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0)
    raise(take_cause(), std::string("opening ") + path + (writable ? " for writing" : ""));
  return Handle(f);
}

namespace {
// HDF5's two-call name getters: the length first, then the text.
template <class Get> std::string name_from(Get&& get) {
  const ssize_t n = get(nullptr, 0);
  if (n <= 0)
    return {};
  std::string s(static_cast<std::size_t>(n) + 1, '\0');
  get(s.data(), s.size());
  s.resize(static_cast<std::size_t>(n));
  return s;
}
} // namespace

std::string file_name(hid_t obj) {
  quiet();
  return name_from([&](char* buf, std::size_t size) { return H5Fget_name(obj, buf, size); });
}

std::string object_path(hid_t obj) {
  quiet();
  return name_from([&](char* buf, std::size_t size) { return H5Iget_name(obj, buf, size); });
}

void set_disk_limit_for_tests(std::uint64_t bytes) {
  read_test_environment();
  disk_limit = bytes;
}

void set_reserve_enabled_for_tests(bool on) {
  read_test_environment();
  reserve_enabled = on;
}

void reserve(hid_t file, std::uint64_t bytes, const std::string& what) {
  quiet();
  read_test_environment();
  if (!reserve_enabled || bytes == 0)
    return;
  const int fd = descriptor(file);
  struct stat st {};
  if (fstat(fd, &st) != 0)
    throw IoError(std::string(std::strerror(errno)) + " checking the size of " + file_name(file),
                  errno);
  const off_t size = st.st_size;
  const std::uint64_t limit = disk_limit.load();
  int rc = 0;
  if (limit && static_cast<std::uint64_t>(size) + bytes > limit) {
    rc = ENOSPC;
  } else {
    // Linux fallocate, not posix_fallocate: where the file system cannot reserve (NFS v3, some
    // FUSE), glibc's emulation would write a byte into every block of a checkpoint-sized range.
    do
      rc = fallocate(fd, 0, size, static_cast<off_t>(bytes)) == 0 ? 0 : errno;
    while (rc == EINTR);
    if (rc == EOPNOTSUPP || rc == ENOSYS || rc == EINVAL) {
      // The file system cannot reserve: check that the space is there at least.
      struct statvfs fs {};
      rc = fstatvfs(fd, &fs) == 0 &&
                   static_cast<double>(fs.f_bavail) * static_cast<double>(fs.f_frsize) <
                       static_cast<double>(bytes)
               ? ENOSPC
               : 0;
    }
  }
  if (rc == 0)
    return;
  if (ftruncate(fd, size) != 0) {
    // Could not give back a partial reservation: the file keeps zeros past HDF5's end, which
    // it ignores.
  }
  throw IoError(std::string(std::strerror(rc)) + " writing " + what + " to " + file_name(file) +
                    " (needs about " + human_bytes(static_cast<double>(bytes)) + "; " +
                    room_left(fd, size) + ")",
                rc);
}

void flush(hid_t file, bool give_back) {
  quiet();
  if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) {
    const Cause c = take_cause();
    raise(c, "flushing " + file_name(file));
  }
  // Give back the part of a reservation the burst did not use: HDF5 tracks the end of what it
  // wrote itself and does not shrink a file it did not grow.
  hsize_t used = 0;
  if (!give_back || !reserve_enabled || H5Fget_filesize(file, &used) < 0)
    return;
  const int fd = descriptor(file);
  struct stat st {};
  if (fstat(fd, &st) == 0 && static_cast<hsize_t>(st.st_size) > used &&
      ftruncate(fd, static_cast<off_t>(used)) != 0)
    throw IoError(std::string(std::strerror(errno)) + " trimming " + file_name(file), errno);
}

std::uint64_t file_size(hid_t file) {
  quiet();
  hsize_t size = 0;
  if (H5Fget_filesize(file, &size) < 0)
    fail(file, "", "reading the size of");
  return size;
}

// ---- groups and links --------------------------------------------------------------------

Handle create_group(hid_t parent, const std::string& path) {
  quiet();
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  return checked(H5Gcreate2(parent, path.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), parent,
                 path, "creating group");
}

Handle open_group(hid_t parent, const std::string& path) {
  quiet();
  return checked(H5Gopen2(parent, path.c_str(), H5P_DEFAULT), parent, path, "opening group");
}

bool exists(hid_t parent, const std::string& path) {
  quiet();
  // H5Lexists needs every intermediate link checked, from the top.
  std::size_t pos = path.starts_with('/') ? 1 : 0;
  while (pos <= path.size()) {
    std::size_t end = path.find('/', pos);
    if (end == std::string::npos)
      end = path.size();
    if (end > pos && H5Lexists(parent, path.substr(0, end).c_str(), H5P_DEFAULT) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    pos = end + 1;
  }
  return true;
}

void remove(hid_t parent, const std::string& name) {
  quiet();
  check(H5Ldelete(parent, name.c_str(), H5P_DEFAULT), parent, name, "removing");
}

void move(hid_t parent, const std::string& from, const std::string& to) {
  quiet();
  check(H5Lmove(parent, from.c_str(), parent, to.c_str(), H5P_DEFAULT, H5P_DEFAULT), parent, from,
        "renaming to " + to);
}

std::vector<std::string> children(hid_t group) {
  quiet();
  H5G_info_t info{};
  check(H5Gget_info(group, &info), group, "", "listing");
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i)
    names.push_back(name_from([&](char* buf, std::size_t size) {
      return H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, buf, size, H5P_DEFAULT);
    }));
  return names;
}

// ---- attributes --------------------------------------------------------------------------

void write_attr(hid_t obj, const std::string& name, double v) {
  quiet();
  Handle space(H5Screate(H5S_SCALAR));
  write_attr_raw(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, space.get(), &v);
}

void write_attr(hid_t obj, const std::string& name, std::int64_t v) {
  quiet();
  Handle space(H5Screate(H5S_SCALAR));
  write_attr_raw(obj, name, H5T_STD_I64LE, H5T_NATIVE_INT64, space.get(), &v);
}

void write_attr(hid_t obj, const std::string& name, const std::string& v) {
  quiet();
  Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.get(), v.size() + 1); // a C string: the terminator is stored
  H5Tset_strpad(type.get(), H5T_STR_NULLTERM);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  Handle space(H5Screate(H5S_SCALAR));
  write_attr_raw(obj, name, type.get(), type.get(), space.get(), v.c_str());
}

void write_attr(hid_t obj, const std::string& name, const std::vector<double>& v) {
  quiet();
  const hsize_t n = v.size();
  Handle space(H5Screate_simple(1, &n, nullptr));
  write_attr_raw(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, space.get(), v.data());
}

bool has_attr(hid_t obj, const std::string& name) {
  quiet();
  const htri_t e = H5Aexists(obj, name.c_str());
  if (e < 0)
    fail(obj, "", "looking for attribute " + name + " of");
  return e > 0;
}

void delete_attr(hid_t obj, const std::string& name) {
  quiet();
  check(H5Adelete(obj, name.c_str()), obj, "", "deleting attribute " + name + " of");
}

std::map<std::string, AttrValue> read_attributes(hid_t obj) {
  quiet();
  std::map<std::string, AttrValue> out;
  hsize_t idx = 0;
  check(H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &idx, collect, &out), obj, "",
        "reading the attributes of");
  return out;
}

std::optional<double> attr_double(hid_t obj, const std::string& name) {
  if (!has_attr(obj, name))
    return std::nullopt;
  Handle a = open_attr(obj, name);
  const auto v = read_value(a.get());
  if (v && std::holds_alternative<double>(*v))
    return std::get<double>(*v);
  if (v && std::holds_alternative<std::int64_t>(*v))
    return static_cast<double>(std::get<std::int64_t>(*v));
  return std::nullopt;
}

std::optional<std::int64_t> attr_int(hid_t obj, const std::string& name) {
  if (!has_attr(obj, name))
    return std::nullopt;
  Handle a = open_attr(obj, name);
  const auto v = read_value(a.get());
  if (v && std::holds_alternative<std::int64_t>(*v))
    return std::get<std::int64_t>(*v);
  return std::nullopt;
}

std::optional<std::string> attr_string(hid_t obj, const std::string& name) {
  if (!has_attr(obj, name))
    return std::nullopt;
  Handle a = open_attr(obj, name);
  return read_string(a.get());
}

namespace {
template <class T> T required(std::optional<T> v, hid_t obj, const std::string& name) {
  if (!v)
    throw Error("attribute " + name + " missing or of the wrong type on " + where(obj, ""));
  return *v;
}
} // namespace

double read_attr_double(hid_t obj, const std::string& name) {
  return required(attr_double(obj, name), obj, name);
}
std::int64_t read_attr_int(hid_t obj, const std::string& name) {
  return required(attr_int(obj, name), obj, name);
}
std::string read_attr_string(hid_t obj, const std::string& name) {
  return required(attr_string(obj, name), obj, name);
}

std::uint32_t attributes_crc(hid_t obj, std::span<const char* const> skip) {
  quiet();
  CrcWalk walk;
  walk.skip = skip;
  hsize_t idx = 0;
  check(H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &idx, crc_one, &walk), obj, "",
        "checksumming the attributes of");
  return walk.crc.checksum();
}

std::uint32_t crc32(const void* data, std::size_t bytes) {
  boost::crc_32_type crc;
  crc.process_bytes(data, bytes);
  return crc.checksum();
}

// ---- datasets ----------------------------------------------------------------------------

template <Element T>
Handle write_dataset(hid_t parent, const std::string& name, std::span<const T> v,
                     const std::string& units, Filters filters) {
  quiet();
  const hsize_t n = v.size();
  Handle space = checked(H5Screate_simple(1, &n, nullptr), parent, name, "sizing");
  const bool chunked = n > 0 && (filters.checksum || filters.compress);
  Handle plist =
      chunked ? chunked_layout(parent, name, std::min<std::size_t>(n, whole_chunk<T>), filters)
              : Handle(H5Pcreate(H5P_DATASET_CREATE));
  Handle ds = checked(H5Dcreate2(parent, name.c_str(), stored<T>(), space.get(), H5P_DEFAULT,
                                 plist.get(), H5P_DEFAULT),
                      parent, name, "creating");
  if (n)
    check(H5Dwrite(ds.get(), native<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), parent, name,
          "writing");
  if (!units.empty())
    write_attr(ds.get(), "units", units);
  return ds;
}

Handle write_scalar(hid_t parent, const std::string& name, double v, const std::string& units) {
  quiet();
  Handle space(H5Screate(H5S_SCALAR));
  Handle ds = checked(H5Dcreate2(parent, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                                 H5P_DEFAULT, H5P_DEFAULT),
                      parent, name, "creating");
  check(H5Dwrite(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v), parent, name,
        "writing");
  write_attr(ds.get(), "units", units);
  return ds;
}

Handle open_dataset(hid_t parent, const std::string& path) {
  quiet();
  return checked(H5Dopen2(parent, path.c_str(), H5P_DEFAULT), parent, path, "opening dataset");
}

template <Element T> std::vector<T> read_dataset(hid_t parent, const std::string& path) {
  std::vector<T> out(dataset_length(parent, path));
  read_dataset_into(parent, path, std::span<T>(out));
  return out;
}

template <Element T>
void read_dataset_into(hid_t parent, const std::string& path, std::span<T> out) {
  Handle ds = open_dataset(parent, path);
  Handle space = checked(H5Dget_space(ds.get()), parent, path, "reading the extent of");
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0 || static_cast<std::size_t>(n) != out.size())
    throw Error(where(parent, path) + " holds " + std::to_string(n) + " elements, not " +
                std::to_string(out.size()));
  if (!out.empty())
    check(H5Dread(ds.get(), native<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), parent, path,
          "reading");
}

std::size_t dataset_length(hid_t parent, const std::string& path) {
  Handle ds = open_dataset(parent, path);
  Handle space = checked(H5Dget_space(ds.get()), parent, path, "reading the extent of");
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  return static_cast<std::size_t>(std::max<hssize_t>(n, 0));
}

void truncate_dataset(hid_t parent, const std::string& path, std::size_t n) {
  const std::size_t have = dataset_length(parent, path);
  if (n > have)
    throw Error(where(parent, path) + " holds " + std::to_string(have) +
                " elements, fewer than the " + std::to_string(n) + " asked to keep");
  if (n == have)
    return;
  Handle ds = open_dataset(parent, path);
  const hsize_t want = n;
  check(H5Dset_extent(ds.get(), &want), parent, path, "truncating");
}

DatasetInfo dataset_info(hid_t parent, const std::string& path) {
  DatasetInfo d;
  Handle ds = open_dataset(parent, path);
  d.length = dataset_length(parent, path);
  Handle plist = checked(H5Dget_create_plist(ds.get()), parent, path, "reading the layout of");
  if (H5Pget_layout(plist.get()) != H5D_CHUNKED)
    return d;
  d.chunked = true;
  hsize_t ch[H5S_MAX_RANK] = {};
  if (H5Pget_chunk(plist.get(), H5S_MAX_RANK, ch) >= 1)
    d.chunk = static_cast<std::size_t>(ch[0]);
  const int filters = H5Pget_nfilters(plist.get());
  for (int k = 0; k < filters; ++k) {
    unsigned flags = 0, config = 0;
    std::size_t nvalues = 0;
    const H5Z_filter_t id = H5Pget_filter2(plist.get(), static_cast<unsigned>(k), &flags, &nvalues,
                                           nullptr, 0, nullptr, &config);
    d.checksum = d.checksum || id == H5Z_FILTER_FLETCHER32;
    d.compressed = d.compressed || id == H5Z_FILTER_DEFLATE;
  }
  return d;
}

void read_through(hid_t parent, const std::string& path, std::size_t begin, std::size_t end) {
  quiet();
  Handle ds = open_dataset(parent, path);
  Handle type = checked(H5Dget_type(ds.get()), parent, path, "reading the type of");
  Handle mem =
      checked(H5Tget_native_type(type.get(), H5T_DIR_ASCEND), parent, path, "reading the type of");
  const std::size_t element = H5Tget_size(mem.get());
  Handle space = checked(H5Dget_space(ds.get()), parent, path, "reading the extent of");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank == 0) { // a scalar
    std::vector<unsigned char> one(element);
    check(H5Dread(ds.get(), mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, one.data()), parent, path,
          "reading");
    return;
  }
  if (rank != 1)
    throw Error(where(parent, path) + " is not one-dimensional");
  const DatasetInfo info = dataset_info(parent, path);
  const std::size_t n = std::min(info.length, end);
  const std::size_t piece = info.chunked ? info.chunk : std::max<std::size_t>(n, 1);
  std::vector<unsigned char> buf(std::min(n, piece) * element);
  for (std::size_t start = begin / piece * piece; start < n; start += piece) {
    const hsize_t at = start, count = std::min(piece, n - start);
    check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, &at, nullptr, &count, nullptr), parent,
          path, "reading");
    Handle mem_space = checked(H5Screate_simple(1, &count, nullptr), parent, path, "reading");
    check(H5Dread(ds.get(), mem.get(), mem_space.get(), space.get(), H5P_DEFAULT, buf.data()),
          parent, path, "reading");
  }
}

std::vector<std::string> dataset_paths(hid_t group) {
  quiet();
  std::vector<std::string> names;
  check(H5Ovisit2(group, H5_INDEX_NAME, H5_ITER_INC, collect_dataset, &names, H5O_INFO_BASIC),
        group, "", "listing the datasets of");
  const std::string base = object_path(group);
  for (std::string& name : names)
    name = join(base.empty() ? "/" : base, name);
  return names;
}

std::pair<std::uint64_t, std::uint64_t> chunk_location(hid_t parent, const std::string& path,
                                                       std::size_t index) {
  quiet();
  Handle ds = open_dataset(parent, path);
  if (!dataset_info(parent, path).chunked) {
    const haddr_t at = H5Dget_offset(ds.get());
    if (at == HADDR_UNDEF || index != 0)
      throw Error(where(parent, path) + " has no data at chunk " + std::to_string(index));
    return {at, H5Dget_storage_size(ds.get())};
  }
  Handle space = checked(H5Dget_space(ds.get()), parent, path, "reading the extent of");
  hsize_t offset[1] = {}, size = 0;
  unsigned mask = 0;
  haddr_t at = HADDR_UNDEF;
  check(H5Dget_chunk_info(ds.get(), space.get(), index, offset, &mask, &at, &size), parent, path,
        "locating chunk " + std::to_string(index) + " of");
  return {at, size};
}

template <Element T>
Appendable<T>::Appendable(hid_t parent, const std::string& name, const std::string& units,
                          std::size_t chunk, Filters filters)
    : chunk_(chunk), compressed_(filters.compress) {
  quiet();
  const hsize_t zero = 0, unlimited = H5S_UNLIMITED;
  Handle space = checked(H5Screate_simple(1, &zero, &unlimited), parent, name, "sizing");
  Handle plist = chunked_layout(parent, name, chunk, filters);
  Handle dapl = one_chunk_cache(parent, name, chunk * sizeof(T));
  ds_ = checked(H5Dcreate2(parent, name.c_str(), stored<T>(), space.get(), H5P_DEFAULT, plist.get(),
                           dapl.get()),
                parent, name, "creating");
  write_attr(ds_.get(), "units", units);
}

template <Element T> Appendable<T> Appendable<T>::open(hid_t parent, const std::string& name) {
  Appendable a;
  a.size_ = dataset_length(parent, name);
  const DatasetInfo info = dataset_info(parent, name);
  if (!info.chunked || info.chunk == 0)
    throw Error(where(parent, name) + " is not chunked and cannot grow");
  a.chunk_ = info.chunk;
  Handle dapl = one_chunk_cache(parent, name, a.chunk_ * sizeof(T));
  a.ds_ = checked(H5Dopen2(parent, name.c_str(), dapl.get()), parent, name, "opening dataset");
  a.compressed_ = info.compressed;
  return a;
}

template <Element T> void Appendable<T>::append(std::span<const T> v) {
  if (v.empty())
    return;
  quiet();
  const hsize_t start = size_, count = v.size(), total = size_ + v.size();
  const hid_t ds = ds_.get();
  check(H5Dset_extent(ds, &total), ds, "", "extending");
  Handle file_space = checked(H5Dget_space(ds), ds, "", "appending to");
  check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, &start, nullptr, &count, nullptr), ds,
        "", "appending to");
  Handle mem_space = checked(H5Screate_simple(1, &count, nullptr), ds, "", "appending to");
  check(H5Dwrite(ds, native<T>(), mem_space.get(), file_space.get(), H5P_DEFAULT, v.data()), ds, "",
        "writing");
  size_ = total;
}

std::uint64_t append_growth(std::size_t size, std::size_t n, std::size_t chunk,
                            std::size_t element_bytes, bool compressed) {
  if (n == 0)
    return 0;
  const auto chunks = [&](std::size_t k) { return (k + chunk - 1) / chunk; };
  // A compressed chunk that grows is stored anew: the partly filled last one counts again.
  const std::size_t touched =
      chunks(size + n) - chunks(size) + (compressed && size % chunk != 0 ? 1 : 0);
  return static_cast<std::uint64_t>(touched) *
         stored_chunk_bytes(chunk * element_bytes, compressed);
}

#define AV_H5_INSTANTIATE(T)                                                                       \
  template Handle write_dataset<T>(hid_t, const std::string&, std::span<const T>,                  \
                                   const std::string&, Filters);                                   \
  template std::vector<T> read_dataset<T>(hid_t, const std::string&);                              \
  template void read_dataset_into<T>(hid_t, const std::string&, std::span<T>);                     \
  template class Appendable<T>;
AV_H5_INSTANTIATE(double)
AV_H5_INSTANTIATE(std::int64_t)
AV_H5_INSTANTIATE(std::uint32_t)
AV_H5_INSTANTIATE(std::uint8_t)
#undef AV_H5_INSTANTIATE

} // namespace av::h5
