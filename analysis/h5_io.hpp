#pragma once
/// \file h5_io.hpp
/// Thin RAII helpers over the HDF5 C API for the analysis (read run files, write STATS.h5).

#include <hdf5.h>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace av::analysis {

/// Owning HDF5 identifier; closes with the matching H5*close on destruction.
class H5Id {
public:
  H5Id() = default;
  explicit H5Id(hid_t id) : id_(id) {}
  H5Id(const H5Id&) = delete;
  H5Id& operator=(const H5Id&) = delete;
  H5Id(H5Id&& o) noexcept : id_(o.id_) { o.id_ = H5I_INVALID_HID; }
  H5Id& operator=(H5Id&& o) noexcept;
  ~H5Id();
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

private:
  hid_t id_ = H5I_INVALID_HID;
};

/// A root or group attribute value as read from a file.
using AttrValue = std::variant<double, std::int64_t, std::string>;

/// Opens an existing file read-only; throws std::runtime_error naming the file on failure.
H5Id open_file_read(const std::string& path);
/// Creates (truncates) a file for writing.
H5Id create_file(const std::string& path);

/// True if every component of the slash-separated `path` exists below `loc`.
bool h5_exists(hid_t loc, const std::string& path);
/// Opens an existing group; throws on failure.
H5Id open_group(hid_t loc, const std::string& path);
/// Creates a group (intermediate groups included).
H5Id create_group(hid_t loc, const std::string& path);

/// Reads a 1-D numeric dataset converted to double (empty if it does not exist).
std::vector<double> read_doubles(hid_t loc, const std::string& path);
/// Reads a 1-D integer dataset converted to int64 (empty if it does not exist).
std::vector<std::int64_t> read_int64(hid_t loc, const std::string& path);

/// All attributes of an object (numbers and strings; other types are skipped).
std::map<std::string, AttrValue> read_attributes(hid_t obj);
std::optional<double> attr_double(hid_t obj, const std::string& name);
std::optional<std::string> attr_string(hid_t obj, const std::string& name);

/// Writes a 1-D double dataset with a `units` string attribute.
void write_doubles(hid_t loc, const std::string& name, const std::vector<double>& v,
                   const std::string& units);
/// Writes a 1-D int64 dataset with a `units` string attribute.
void write_int64(hid_t loc, const std::string& name, const std::vector<std::int64_t>& v,
                 const std::string& units);
/// Writes a scalar double dataset with a `units` attribute.
void write_scalar(hid_t loc, const std::string& name, double v, const std::string& units);
void write_attr(hid_t obj, const std::string& name, double v);
void write_attr(hid_t obj, const std::string& name, std::int64_t v);
void write_attr(hid_t obj, const std::string& name, const std::string& v);
void write_attr(hid_t obj, const std::string& name, const std::vector<double>& v);

} // namespace av::analysis
