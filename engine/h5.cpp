#include "engine/h5.hpp"

#include <type_traits>

namespace av::h5 {
namespace {

template <class T> hid_t native() {
  if constexpr (std::is_same_v<T, double>)
    return H5T_NATIVE_DOUBLE;
  else
    return H5T_NATIVE_INT64;
}

void check(herr_t e, const std::string& what) {
  if (e < 0)
    throw std::runtime_error("HDF5: " + what + " failed");
}

} // namespace

Handle::Handle(hid_t id, herr_t (*closer)(hid_t), const std::string& what)
    : id_(id), closer_(closer) {
  if (id < 0)
    throw std::runtime_error("HDF5: " + what + " failed");
}

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    closer_ = o.closer_;
    o.id_ = -1;
  }
  return *this;
}

void Handle::reset() {
  if (id_ >= 0 && closer_)
    closer_(id_);
  id_ = -1;
}

Handle create_group(hid_t parent, const std::string& name) {
  return Handle(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                "create group " + name);
}

Handle open_group(hid_t parent, const std::string& name) {
  return Handle(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), H5Gclose, "open group " + name);
}

bool exists(hid_t parent, const std::string& path) {
  // Check each component, as H5Lexists requires the intermediate links to exist.
  std::size_t pos = 0;
  while (true) {
    pos = path.find('/', pos + 1);
    const std::string part = path.substr(0, pos);
    if (!part.empty() && H5Lexists(parent, part.c_str(), H5P_DEFAULT) <= 0)
      return false;
    if (pos == std::string::npos)
      return true;
  }
}

namespace {
void write_attr_raw(hid_t obj, const std::string& name, hid_t type, const void* data) {
  if (H5Aexists(obj, name.c_str()) > 0)
    check(H5Adelete(obj, name.c_str()), "delete attribute " + name);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "scalar space");
  Handle a(H5Acreate2(obj, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
           "create attribute " + name);
  check(H5Awrite(a.get(), type, data), "write attribute " + name);
}
} // namespace

void write_attr(hid_t obj, const std::string& name, double v) {
  write_attr_raw(obj, name, H5T_NATIVE_DOUBLE, &v);
}
void write_attr(hid_t obj, const std::string& name, std::int64_t v) {
  write_attr_raw(obj, name, H5T_NATIVE_INT64, &v);
}
void write_attr(hid_t obj, const std::string& name, const std::string& v) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
  check(H5Tset_size(type.get(), std::max<std::size_t>(1, v.size())), "string size");
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "string cset");
  write_attr_raw(obj, name, type.get(), v.c_str());
}

template <class T>
static void write_dataset_t(hid_t parent, const std::string& name, std::span<const T> v,
                            const std::string& units) {
  const hsize_t n = v.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose, "space " + name);
  Handle ds(H5Dcreate2(parent, name.c_str(), native<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT,
                       H5P_DEFAULT),
            H5Dclose, "create dataset " + name);
  if (n)
    check(H5Dwrite(ds.get(), native<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
          "write " + name);
  write_attr(ds.get(), "units", units);
}

void write_dataset(hid_t parent, const std::string& name, std::span<const double> v,
                   const std::string& units) {
  write_dataset_t(parent, name, v, units);
}
void write_dataset(hid_t parent, const std::string& name, std::span<const std::int64_t> v,
                   const std::string& units) {
  write_dataset_t(parent, name, v, units);
}

template <class T>
Appendable<T>::Appendable(hid_t parent, const std::string& name, const std::string& units,
                          std::size_t chunk) {
  const hsize_t zero = 0, unlimited = H5S_UNLIMITED, ch = chunk;
  Handle space(H5Screate_simple(1, &zero, &unlimited), H5Sclose, "space " + name);
  Handle plist(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "dcpl");
  check(H5Pset_chunk(plist.get(), 1, &ch), "chunk " + name);
  ds_ = Handle(H5Dcreate2(parent, name.c_str(), native<T>(), space.get(), H5P_DEFAULT, plist.get(),
                          H5P_DEFAULT),
               H5Dclose, "create dataset " + name);
  write_attr(ds_.get(), "units", units);
}

template <class T> Appendable<T> Appendable<T>::open(hid_t parent, const std::string& name) {
  Appendable a;
  a.ds_ = Handle(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose, "open dataset " + name);
  Handle space(H5Dget_space(a.ds_.get()), H5Sclose, "space " + name);
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space.get(), &n, nullptr);
  a.size_ = n;
  return a;
}

template <class T> void Appendable<T>::append(std::span<const T> v) {
  if (v.empty())
    return;
  const hsize_t start = size_, count = v.size(), total = size_ + v.size();
  check(H5Dset_extent(ds_.get(), &total), "extend dataset");
  Handle file_space(H5Dget_space(ds_.get()), H5Sclose, "file space");
  check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, &start, nullptr, &count, nullptr),
        "select");
  Handle mem_space(H5Screate_simple(1, &count, nullptr), H5Sclose, "mem space");
  check(H5Dwrite(ds_.get(), native<T>(), mem_space.get(), file_space.get(), H5P_DEFAULT, v.data()),
        "append");
  size_ = total;
}

template class Appendable<double>;
template class Appendable<std::int64_t>;

} // namespace av::h5
