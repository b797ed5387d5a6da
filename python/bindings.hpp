#pragma once
/// \file
/// Shared pieces of the Python module (module.cpp): the scene <-> Python conversions and the
/// numpy helpers the binding files use. The module holds no engine logic: every call goes to
/// the engine's own functions (engine/scene.hpp, app/simulation.hpp, analysis/).
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "engine/scene.hpp"

namespace av::python {

namespace py = pybind11;

void bind_scene(py::module_& m);
void bind_simulation(py::module_& m);
void bind_results(py::module_& m);

/// `section.key=value` overrides (the CLI's --set) from a dict {"section.key": value} or
/// {"section": {"key": value}}; None gives none. A value is written as the TOML literal of its
/// Python type (bool, int, float, str), so the scene table checks types exactly as in a file.
std::vector<std::string> overrides_from(const py::handle& values);

/// A scene value as a Python object (float, int, bool or str).
py::object to_python(const SceneValue& v);

/// An integer argument (int or numpy integer); TypeError naming `what` otherwise.
inline long long as_integer(const py::handle& v, const char* what) {
  if (PyBool_Check(v.ptr()) || !PyIndex_Check(v.ptr()))
    throw py::type_error(std::string(what) + " must be an integer, got " +
                         std::string(py::str(v.get_type().attr("__name__"))));
  return py::reinterpret_steal<py::int_>(PyNumber_Index(v.ptr())).cast<long long>();
}

/// A real argument (float, int or anything with __float__); TypeError naming `what` otherwise.
inline double as_real(const py::handle& v, const char* what) {
  if (PyUnicode_Check(v.ptr()) || PyBool_Check(v.ptr()) || !py::hasattr(v, "__float__"))
    throw py::type_error(std::string(what) + " must be a number, got " +
                         std::string(py::str(v.get_type().attr("__name__"))));
  return v.cast<double>();
}

/// A file name from a str or an os.PathLike (pathlib.Path).
inline std::string fspath(const py::handle& p) {
  return py::module_::import("os").attr("fspath")(p).cast<std::string>();
}

/// A numpy array that takes over `v` (no copy: the array owns the vector).
template <class T> py::array_t<T> to_numpy(std::vector<T>&& v) {
  auto* owned = new std::vector<T>(std::move(v));
  py::capsule free_it(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>({owned->size()}, {sizeof(T)}, owned->data(), free_it);
}

} // namespace av::python
