#pragma once
/// \file
/// Thin RAII over the HDF5 C API: handles, attributes and appendable 1-D datasets.
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <hdf5.h>

namespace av::h5 {

/// Owns one hid_t and closes it with the matching H5*close.
class Handle {
public:
  Handle() = default;
  Handle(hid_t id, herr_t (*closer)(hid_t), const std::string& what);
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  explicit operator bool() const { return id_ >= 0; }
  void reset();

private:
  hid_t id_ = -1;
  herr_t (*closer_)(hid_t) = nullptr;
};

Handle create_group(hid_t parent, const std::string& name);
Handle open_group(hid_t parent, const std::string& name);
bool exists(hid_t parent, const std::string& path);

void write_attr(hid_t obj, const std::string& name, double v);
void write_attr(hid_t obj, const std::string& name, std::int64_t v);
void write_attr(hid_t obj, const std::string& name, const std::string& v);

/// Writes a whole 1-D dataset at once, with a `units` attribute.
void write_dataset(hid_t parent, const std::string& name, std::span<const double> v,
                   const std::string& units);
void write_dataset(hid_t parent, const std::string& name, std::span<const std::int64_t> v,
                   const std::string& units);

/// A chunked, unlimited 1-D dataset that grows by appends.
template <class T> class Appendable {
public:
  Appendable() = default;
  Appendable(hid_t parent, const std::string& name, const std::string& units,
             std::size_t chunk = 4096);
  /// Reopens an existing dataset (restart).
  static Appendable open(hid_t parent, const std::string& name);
  void append(std::span<const T> v);
  std::size_t size() const { return size_; }

private:
  Handle ds_;
  std::size_t size_ = 0;
};

} // namespace av::h5
