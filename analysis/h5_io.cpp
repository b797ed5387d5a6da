#include "analysis/h5_io.hpp"

#include <stdexcept>

namespace av::analysis {

namespace {

void close_any(hid_t id) {
  if (id < 0)
    return;
  switch (H5Iget_type(id)) {
  case H5I_FILE:
    H5Fclose(id);
    break;
  case H5I_GROUP:
    H5Gclose(id);
    break;
  case H5I_DATASET:
    H5Dclose(id);
    break;
  case H5I_DATASPACE:
    H5Sclose(id);
    break;
  case H5I_DATATYPE:
    H5Tclose(id);
    break;
  case H5I_ATTR:
    H5Aclose(id);
    break;
  default:
    break;
  }
}

[[noreturn]] void fail(const std::string& what) {
  throw std::runtime_error(what);
}

template <class T> std::vector<T> read_numeric(hid_t loc, const std::string& path, hid_t mem) {
  if (!h5_exists(loc, path))
    return {};
  H5Id ds(H5Dopen2(loc, path.c_str(), H5P_DEFAULT));
  if (!ds.valid())
    fail("cannot open dataset " + path);
  H5Id sp(H5Dget_space(ds.get()));
  const hssize_t n = H5Sget_simple_extent_npoints(sp.get());
  std::vector<T> out(static_cast<std::size_t>(n > 0 ? n : 0));
  if (!out.empty() && H5Dread(ds.get(), mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    fail("cannot read dataset " + path);
  return out;
}

template <class T>
void write_numeric(hid_t loc, const std::string& name, const std::vector<T>& v, hid_t mem,
                   hid_t file_type, const std::string& units) {
  const hsize_t n = v.size();
  H5Id sp(H5Screate_simple(1, &n, nullptr));
  H5Id ds(
      H5Dcreate2(loc, name.c_str(), file_type, sp.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!ds.valid())
    fail("cannot create dataset " + name);
  if (n > 0 && H5Dwrite(ds.get(), mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
    fail("cannot write dataset " + name);
  write_attr(ds.get(), "units", units);
}

std::optional<std::string> read_string_attr(hid_t attr) {
  H5Id type(H5Aget_type(attr));
  if (H5Tget_class(type.get()) != H5T_STRING)
    return std::nullopt;
  if (H5Tis_variable_str(type.get()) > 0) {
    H5Id mem(H5Tcopy(H5T_C_S1));
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    char* buf = nullptr;
    if (H5Aread(attr, mem.get(), &buf) < 0)
      return std::nullopt;
    std::string s = buf ? buf : "";
    H5free_memory(buf);
    return s;
  }
  const std::size_t sz = H5Tget_size(type.get());
  std::string s(sz, '\0');
  H5Id mem(H5Tcopy(H5T_C_S1));
  H5Tset_size(mem.get(), sz);
  H5Tset_strpad(mem.get(), H5T_STR_NULLPAD);
  H5Tset_cset(mem.get(), H5Tget_cset(type.get())); // no ASCII<->UTF-8 conversion exists
  if (H5Aread(attr, mem.get(), s.data()) < 0)
    return std::nullopt;
  s.resize(s.find('\0') == std::string::npos ? s.size() : s.find('\0'));
  return s;
}

herr_t collect_attr(hid_t obj, const char* name, const H5A_info_t*, void* op) {
  auto& out = *static_cast<std::map<std::string, AttrValue>*>(op);
  H5Id attr(H5Aopen(obj, name, H5P_DEFAULT));
  H5Id type(H5Aget_type(attr.get()));
  H5Id sp(H5Aget_space(attr.get()));
  if (H5Sget_simple_extent_npoints(sp.get()) != 1)
    return 0; // arrays are not scene parameters
  switch (H5Tget_class(type.get())) {
  case H5T_FLOAT: {
    double v = 0;
    if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &v) >= 0)
      out[name] = v;
    break;
  }
  case H5T_INTEGER: {
    std::int64_t v = 0;
    if (H5Aread(attr.get(), H5T_NATIVE_INT64, &v) >= 0)
      out[name] = v;
    break;
  }
  case H5T_STRING:
    if (auto s = read_string_attr(attr.get()))
      out[name] = *s;
    break;
  default:
    break;
  }
  return 0;
}

} // namespace

H5Id& H5Id::operator=(H5Id&& o) noexcept {
  if (this != &o) {
    close_any(id_);
    id_ = o.id_;
    o.id_ = H5I_INVALID_HID;
  }
  return *this;
}

H5Id::~H5Id() {
  close_any(id_);
}

H5Id open_file_read(const std::string& path) {
  H5Id f;
  H5E_BEGIN_TRY {
    f = H5Id(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  }
  H5E_END_TRY;
  if (!f.valid())
    fail("cannot open HDF5 file '" + path + "'");
  return f;
}

H5Id create_file(const std::string& path) {
  H5Id f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
  if (!f.valid())
    fail("cannot create HDF5 file '" + path + "'");
  return f;
}

bool h5_exists(hid_t loc, const std::string& path) {
  // H5Lexists needs every intermediate link checked, from the top.
  std::size_t pos = path.starts_with('/') ? 1 : 0;
  while (pos <= path.size()) {
    std::size_t end = path.find('/', pos);
    if (end == std::string::npos)
      end = path.size();
    if (end > pos) {
      const std::string prefix = path.substr(0, end);
      htri_t ok = 0;
      H5E_BEGIN_TRY {
        ok = H5Lexists(loc, prefix.c_str(), H5P_DEFAULT);
      }
      H5E_END_TRY;
      if (ok <= 0)
        return false;
    }
    pos = end + 1;
  }
  return true;
}

H5Id open_group(hid_t loc, const std::string& path) {
  H5Id g(H5Gopen2(loc, path.c_str(), H5P_DEFAULT));
  if (!g.valid())
    fail("cannot open group " + path);
  return g;
}

H5Id create_group(hid_t loc, const std::string& path) {
  H5Id lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  H5Id g(H5Gcreate2(loc, path.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT));
  if (!g.valid())
    fail("cannot create group " + path);
  return g;
}

std::vector<double> read_doubles(hid_t loc, const std::string& path) {
  return read_numeric<double>(loc, path, H5T_NATIVE_DOUBLE);
}

std::vector<std::int64_t> read_int64(hid_t loc, const std::string& path) {
  return read_numeric<std::int64_t>(loc, path, H5T_NATIVE_INT64);
}

std::map<std::string, AttrValue> read_attributes(hid_t obj) {
  std::map<std::string, AttrValue> out;
  hsize_t idx = 0;
  H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &idx, collect_attr, &out);
  return out;
}

std::optional<double> attr_double(hid_t obj, const std::string& name) {
  if (H5Aexists(obj, name.c_str()) <= 0)
    return std::nullopt;
  H5Id attr(H5Aopen(obj, name.c_str(), H5P_DEFAULT));
  H5Id type(H5Aget_type(attr.get()));
  const auto cls = H5Tget_class(type.get());
  if (cls != H5T_FLOAT && cls != H5T_INTEGER)
    return std::nullopt;
  double v = 0;
  if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &v) < 0)
    return std::nullopt;
  return v;
}

std::optional<std::string> attr_string(hid_t obj, const std::string& name) {
  if (H5Aexists(obj, name.c_str()) <= 0)
    return std::nullopt;
  H5Id attr(H5Aopen(obj, name.c_str(), H5P_DEFAULT));
  return read_string_attr(attr.get());
}

void write_doubles(hid_t loc, const std::string& name, const std::vector<double>& v,
                   const std::string& units) {
  write_numeric(loc, name, v, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, units);
}

void write_int64(hid_t loc, const std::string& name, const std::vector<std::int64_t>& v,
                 const std::string& units) {
  write_numeric(loc, name, v, H5T_NATIVE_INT64, H5T_STD_I64LE, units);
}

void write_scalar(hid_t loc, const std::string& name, double v, const std::string& units) {
  H5Id sp(H5Screate(H5S_SCALAR));
  H5Id ds(H5Dcreate2(loc, name.c_str(), H5T_IEEE_F64LE, sp.get(), H5P_DEFAULT, H5P_DEFAULT,
                     H5P_DEFAULT));
  if (!ds.valid())
    fail("cannot create dataset " + name);
  H5Dwrite(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v);
  write_attr(ds.get(), "units", units);
}

void write_attr(hid_t obj, const std::string& name, double v) {
  H5Id sp(H5Screate(H5S_SCALAR));
  H5Id a(H5Acreate2(obj, name.c_str(), H5T_IEEE_F64LE, sp.get(), H5P_DEFAULT, H5P_DEFAULT));
  H5Awrite(a.get(), H5T_NATIVE_DOUBLE, &v);
}

void write_attr(hid_t obj, const std::string& name, std::int64_t v) {
  H5Id sp(H5Screate(H5S_SCALAR));
  H5Id a(H5Acreate2(obj, name.c_str(), H5T_STD_I64LE, sp.get(), H5P_DEFAULT, H5P_DEFAULT));
  H5Awrite(a.get(), H5T_NATIVE_INT64, &v);
}

void write_attr(hid_t obj, const std::string& name, const std::string& v) {
  H5Id type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.get(), v.size() + 1); // room for the terminator
  H5Tset_strpad(type.get(), H5T_STR_NULLTERM);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  H5Id sp(H5Screate(H5S_SCALAR));
  H5Id a(H5Acreate2(obj, name.c_str(), type.get(), sp.get(), H5P_DEFAULT, H5P_DEFAULT));
  H5Awrite(a.get(), type.get(), v.c_str());
}

void write_attr(hid_t obj, const std::string& name, const std::vector<double>& v) {
  const hsize_t n = v.size();
  H5Id sp(H5Screate_simple(1, &n, nullptr));
  H5Id a(H5Acreate2(obj, name.c_str(), H5T_IEEE_F64LE, sp.get(), H5P_DEFAULT, H5P_DEFAULT));
  H5Awrite(a.get(), H5T_NATIVE_DOUBLE, v.data());
}

} // namespace av::analysis
