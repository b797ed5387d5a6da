#pragma once
/// \file
/// The one HDF5 layer: RAII handles, typed reads and writes, attributes, chunked appends,
/// flushes and disk-space reservation. The engine's run file and checkpoint, the run-file
/// reader (analysis, export, restart) and the analysis' STATS.h5 writer all use it, so every
/// I/O rule lives here once.
///
/// Errors: every failed HDF5 call throws h5::Error with one line that names the cause, what
/// was being done, the object and the file ("No space left on device writing /series/sigma in
/// out.h5"). HDF5's automatic printing of its error stack is switched off; set_verbose(true)
/// (the CLI's `--verbose`) prints the stack before the exception is thrown. Failures of the
/// storage itself (no space left, file-size limit, quota, device error, a truncated file) and
/// checksum mismatches throw h5::IoError.
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include <hdf5.h>

namespace av::h5 {

/// An HDF5 operation failed; what() is one line naming the cause, the object and the file.
class Error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// The storage failed or returned damaged data: no space left, file-size limit, quota, a
/// device error, a truncated file, a checksum that does not match (CLI exit status 4).
class IoError : public Error {
public:
  explicit IoError(const std::string& what, int error_number = 0)
      : Error(what), errno_(error_number) {}
  /// The errno of the failing system call (ENOSPC, EFBIG, ...), 0 if none.
  int error_number() const { return errno_; }

private:
  int errno_;
};

/// Bytes as the layer's messages (and the resource checks) write them: "118 GB", "3.2 MB".
std::string human_bytes(double bytes);

/// Keeps HDF5 from closing files in an exit handler (H5dont_atexit; call before any other HDF5
/// call). A file whose last flush failed half-way stays open inside HDF5, and closing it again
/// at exit crashes the library; the operating system closes the descriptor anyway. The CLI
/// calls this; every file it opens is closed by its Handle before exit.
void skip_cleanup_at_exit();

/// Print HDF5's own error stack (to stderr) before each h5::Error is thrown.
void set_verbose(bool on);
bool verbose();

/// Owns one HDF5 identifier (file, group, dataset, attribute, dataspace, datatype, property
/// list) and closes it with the matching H5*close.
class Handle {
public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_) { o.id_ = H5I_INVALID_HID; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  explicit operator bool() const { return id_ >= 0; }
  /// Closes quietly (destructors cannot report).
  void reset() noexcept;
  /// Closes and throws h5::Error if closing failed (a file's last flush).
  void close();

private:
  hid_t id_ = H5I_INVALID_HID;
};

/// The element types datasets and appends take.
template <class T>
concept Element = std::is_same_v<T, double> || std::is_same_v<T, std::int64_t> ||
    std::is_same_v<T, std::uint32_t> || std::is_same_v<T, std::uint8_t>;

// ---- files -------------------------------------------------------------------------------

/// Creates `path`. Without `overwrite` an existing file is refused atomically (H5F_ACC_EXCL).
Handle create_file(const std::string& path, bool overwrite);
/// Opens an existing file read-only or read-write.
Handle open_file(const std::string& path, bool writable = false);
/// The name of the file `obj` belongs to.
std::string file_name(hid_t obj);
/// The absolute path of `obj` inside its file ("/series/sigma").
std::string object_path(hid_t obj);

/// Makes sure the file system holds `bytes` more for `file` before a write burst: reserves
/// them with fallocate(2) at the end of the file, so the writes that follow cannot run out
/// of space half-way (a half-written HDF5 file does not reopen). Throws h5::IoError naming
/// `what`, the file, the bytes needed and the bytes free when the space is not there; the file
/// is then exactly as before. flush() gives back what the burst did not use.
void reserve(hid_t file, std::uint64_t bytes, const std::string& what);
/// H5Fflush; with `give_back`, then trims what is left of a reservation (the end of a burst).
void flush(hid_t file, bool give_back = true);
/// The size of the file as HDF5 sees it (bytes).
std::uint64_t file_size(hid_t file);

/// Test hook (also the environment variable AVALANCHE_TEST_DISK_BYTES, read once): reserve()
/// behaves as if the file system were full once a file would grow past `bytes` (0 = off).
void set_disk_limit_for_tests(std::uint64_t bytes);
/// Test hook (environment variable AVALANCHE_TEST_NO_RESERVE=1): reserve() does nothing, so a
/// full disk surfaces inside HDF5's own writes.
void set_reserve_enabled_for_tests(bool on);

// ---- groups and links --------------------------------------------------------------------

/// Creates a group; intermediate groups of a slash-separated path are created too.
Handle create_group(hid_t parent, const std::string& path);
Handle open_group(hid_t parent, const std::string& path);
/// True if every link of the slash-separated `path` exists below `parent`.
bool exists(hid_t parent, const std::string& path);
/// Unlinks `name` (its space is reused by later writes).
void remove(hid_t parent, const std::string& name);
/// Renames a link within `parent`.
void move(hid_t parent, const std::string& from, const std::string& to);
/// The names of a group's links, in name order.
std::vector<std::string> children(hid_t group);

// ---- attributes --------------------------------------------------------------------------

/// An attribute value as read back (integers as int64, every float as double).
using AttrValue = std::variant<double, std::int64_t, std::string>;

/// Scalar attributes; an existing attribute of the same name is replaced.
void write_attr(hid_t obj, const std::string& name, double v);
void write_attr(hid_t obj, const std::string& name, std::int64_t v);
void write_attr(hid_t obj, const std::string& name, const std::string& v);
/// A 1-D double attribute.
void write_attr(hid_t obj, const std::string& name, const std::vector<double>& v);
bool has_attr(hid_t obj, const std::string& name);
void delete_attr(hid_t obj, const std::string& name);

/// Every scalar attribute of an object (numbers and strings; arrays and other types skipped).
std::map<std::string, AttrValue> read_attributes(hid_t obj);
/// A numeric attribute as double (integers converted); nullopt if absent or not a number.
std::optional<double> attr_double(hid_t obj, const std::string& name);
std::optional<std::int64_t> attr_int(hid_t obj, const std::string& name);
std::optional<std::string> attr_string(hid_t obj, const std::string& name);
/// A required attribute; throws h5::Error naming it when it is missing or unreadable.
double read_attr_double(hid_t obj, const std::string& name);
std::int64_t read_attr_int(hid_t obj, const std::string& name);
std::string read_attr_string(hid_t obj, const std::string& name);

/// CRC-32 of an object's attributes in name order (name and value bytes, strings as text),
/// leaving out those in `skip` (engine/checkpoint.cpp).
std::uint32_t attributes_crc(hid_t obj, std::span<const char* const> skip);
/// CRC-32 (the zlib/PNG polynomial, Boost.CRC) of raw bytes.
std::uint32_t crc32(const void* data, std::size_t bytes);

// ---- datasets ----------------------------------------------------------------------------

/// How the chunks of a dataset are stored. Every non-empty 1-D dataset the layer writes is
/// chunked with a Fletcher32 checksum that HDF5 verifies on every read: a chunk whose bytes
/// changed on disk is refused (h5::IoError naming the dataset and the file), never returned.
/// `compress` adds byte shuffle and deflate (zlib level 1) in front of the checksum, which then
/// covers the stored (compressed) bytes. `unfiltered` writes what files before the checksums
/// held: whole datasets contiguous, appended ones chunked without filters (the checkpoint, which
/// carries its own CRC-32s; the bench's baseline; tests of old files).
struct Filters {
  bool checksum = true;
  bool compress = false;
};
inline constexpr Filters checksummed{};
inline constexpr Filters compressed{.checksum = true, .compress = true};
inline constexpr Filters unfiltered{.checksum = false, .compress = false};

/// What a dataset's creation property list says about it (`avalanche verify`).
struct DatasetInfo {
  bool chunked = false;
  bool checksum = false;   ///< Fletcher32
  bool compressed = false; ///< deflate
  std::size_t chunk = 0;   ///< elements per chunk (chunked only)
  std::size_t length = 0;
};
DatasetInfo dataset_info(hid_t parent, const std::string& path);
/// Reads every chunk of a dataset of any type that holds elements in [begin, end) (one chunk
/// in memory at a time), so HDF5 verifies each checksum; throws h5::IoError naming the dataset
/// on a damaged chunk.
void read_through(hid_t parent, const std::string& path, std::size_t begin = 0,
                  std::size_t end = SIZE_MAX);
/// The paths of every dataset below `group`, in name order ("/series/sigma", ...).
std::vector<std::string> dataset_paths(hid_t group);
/// Where a dataset's chunk `index` lies in the file: byte offset and stored size (a contiguous
/// dataset is one "chunk" 0). Tests damage files there.
std::pair<std::uint64_t, std::uint64_t> chunk_location(hid_t parent, const std::string& path,
                                                       std::size_t index);

/// Writes a whole 1-D dataset at once (little-endian, chunked per `filters`; an empty or an
/// unfiltered one is contiguous), with a `units` attribute unless `units` is empty.
/// Returns the open dataset for more attributes.
template <Element T>
Handle write_dataset(hid_t parent, const std::string& name, std::span<const T> v,
                     const std::string& units, Filters filters = checksummed);
/// A scalar double dataset with a `units` attribute.
Handle write_scalar(hid_t parent, const std::string& name, double v, const std::string& units);
/// Reads a whole 1-D numeric dataset converted to T; throws if it does not exist.
template <Element T> std::vector<T> read_dataset(hid_t parent, const std::string& path);
/// Reads a whole 1-D dataset into `out`, which must hold exactly dataset_length() elements.
template <Element T>
void read_dataset_into(hid_t parent, const std::string& path, std::span<T> out);
/// Elements in a 1-D dataset.
std::size_t dataset_length(hid_t parent, const std::string& path);
/// Shrinks a chunked 1-D dataset to `n` elements (n must not exceed its length).
void truncate_dataset(hid_t parent, const std::string& path, std::size_t n);
Handle open_dataset(hid_t parent, const std::string& path);

/// Bytes a chunked dataset of `size` elements may grow by when `n` more are appended: the whole
/// chunks they start (a chunk is allocated in full when first written), with their checksums.
/// A compressed chunk may be stored anew at every append to it, so its growth is bounded by the
/// whole chunk each time (deflate never stores more than the raw bytes plus a little).
std::uint64_t append_growth(std::size_t size, std::size_t n, std::size_t chunk,
                            std::size_t element_bytes, bool compressed = false);

/// A chunked, unlimited 1-D dataset that grows by appends.
template <Element T> class Appendable {
public:
  static constexpr std::size_t default_chunk = 4096;
  Appendable() = default;
  Appendable(hid_t parent, const std::string& name, const std::string& units,
             std::size_t chunk = default_chunk, Filters filters = checksummed);
  /// Reopens an existing dataset (restart).
  static Appendable open(hid_t parent, const std::string& name);
  void append(std::span<const T> v);
  std::size_t size() const { return size_; }
  std::size_t chunk() const { return chunk_; }
  /// Bytes the file may grow by when `n` more elements are appended (append_growth).
  std::uint64_t growth(std::size_t n) const {
    return append_growth(size_, n, chunk_, sizeof(T), compressed_);
  }

private:
  Handle ds_;
  std::size_t size_ = 0;
  std::size_t chunk_ = default_chunk;
  bool compressed_ = false;
};

} // namespace av::h5
