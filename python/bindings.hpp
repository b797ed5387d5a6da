#pragma once
/// \file
/// Shared pieces of the Python module (module.cpp): the scene <-> Python conversions and the
/// numpy helpers the binding files use. The module holds no engine logic: every call goes to
/// the engine's own functions (engine/scene.hpp, app/simulation.hpp, analysis/).
#include <cerrno>
#include <filesystem>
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

// ---- signatures and docstrings ---------------------------------------------------------
// The module turns pybind11's own signature lines off (module.cpp) and writes each docstring
// as `NAME(TEXT)\n--\n\nTYPED\n\nDOC`: CPython reads the first part as the function's
// __text_signature__, so inspect.signature() and help() show the parameters and defaults (a
// text signature holds no annotations); TYPED, the signature as a stub writes it, is the
// docstring's first line, which python/make_stubs.py turns into the .pyi stubs. The typed
// signature is written once, by hand, next to the py::arg list, and checked against it when
// the module is imported: a name, a default or a keyword-only marker that differs fails the
// import (std::logic_error naming the function).

/// The parameters of a typed signature "name(self, a: int, *, b: str = 'x') -> T", split.
struct Signature {
  std::string name;
  std::vector<std::string> params; ///< as written: "self", "a: int", "*", "b: str = 'x'"
  std::string result;              ///< "T" (empty without "->")
};
Signature parse_signature(const std::string& typed);

/// A parameter's name ("b") and default ("'x'", empty without one).
std::pair<std::string, std::string> param_name_default(const std::string& param);

/// The docstring of a function with typed signature `typed` and text `doc` (see above).
std::string signed_doc(const std::string& typed, const std::string& doc);

/// What one py::arg / py::kw_only says: "name", "name=repr(default)", "*", "/"; empty for
/// other extras (doc strings, policies).
inline std::string arg_text(const py::arg_v& a) {
  return std::string(a.name) + "=" +
         (a.descr ? std::string(a.descr) : std::string(py::repr(a.value)));
}
inline std::string arg_text(const py::arg& a) {
  return a.name;
}
inline std::string arg_text(const py::kw_only&) {
  return "*";
}
inline std::string arg_text(const py::pos_only&) {
  return "/";
}
template <class T> std::string arg_text(const T&) {
  return {};
}

/// Throws std::logic_error when the typed signature and the py::arg list disagree.
void check_signature(const std::string& typed, const std::vector<std::string>& args);

/// The docstring of a binding with typed signature `typed`, checked against its extras.
template <class... Extra>
std::string checked_doc(const std::string& typed, const std::string& doc, const Extra&... extra) {
  std::vector<std::string> args;
  (args.push_back(arg_text(extra)), ...);
  check_signature(typed, args);
  return signed_doc(typed, doc);
}

/// c.def / m.def with a typed signature (see above): `typed` names the function.
template <class Target, class F, class... Extra>
Target& def(Target& t, const std::string& typed, F&& f, const std::string& doc,
            const Extra&... extra) {
  const std::string text = checked_doc(typed, doc, extra...);
  t.def(parse_signature(typed).name.c_str(), std::forward<F>(f), extra..., text.c_str());
  return t;
}

/// Constructors: `typed` is "__init__(self, ...) -> None".
template <class Class, class Init, class... Extra>
Class& def_init(Class& c, const std::string& typed, Init&& init, const std::string& doc,
                const Extra&... extra) {
  const std::string text = checked_doc(typed, doc, extra...);
  c.def(std::forward<Init>(init), extra..., text.c_str());
  return c;
}

template <class Class, class F, class... Extra>
Class& def_static(Class& c, const std::string& typed, F&& f, const std::string& doc,
                  const Extra&... extra) {
  const std::string text = checked_doc(typed, doc, extra...);
  c.def_static(parse_signature(typed).name.c_str(), std::forward<F>(f), extra..., text.c_str());
  return c;
}

/// "type: doc" of a property or field "name: type"; sets `name`.
inline std::string typed_property_doc(const std::string& name_type, const std::string& doc,
                                      std::string& name) {
  const auto colon = name_type.find(": ");
  name = name_type.substr(0, colon);
  return name_type.substr(colon + 2) + ": " + doc;
}

/// A read-only property "name: type" whose doc starts "type: " (the stubs' source).
template <class Class, class Getter>
Class& property(Class& c, const std::string& name_type, Getter&& get, const std::string& doc) {
  std::string name;
  const std::string text = typed_property_doc(name_type, doc, name);
  c.def_property_readonly(name.c_str(), std::forward<Getter>(get), text.c_str());
  return c;
}

/// A read-only field "name: type" of a struct (def_readonly), documented as property().
template <class Class, class D, class C>
Class& field(Class& c, const std::string& name_type, const D C::*pm, const std::string& doc) {
  std::string name;
  const std::string text = typed_property_doc(name_type, doc, name);
  c.def_readonly(name.c_str(), pm, text.c_str());
  return c;
}

/// Raises an OSError subclass (`type`: PyExc_FileNotFoundError, ...) naming `path`.
[[noreturn]] inline void raise_os_error(PyObject* type, int err, const std::string& message,
                                        const std::string& path) {
  py::object inst = py::reinterpret_borrow<py::object>(type)(err, message, path);
  PyErr_SetObject(type, inst.ptr());
  throw py::error_already_set();
}

/// FileNotFoundError unless `path` exists (`what` says what it should be: "run file").
inline void require_file(const std::string& path, const char* what) {
  if (!std::filesystem::exists(path))
    raise_os_error(PyExc_FileNotFoundError, ENOENT, std::string("no such ") + what, path);
}

/// A numpy array that takes over `v` (no copy: the array owns the vector).
template <class T> py::array_t<T> to_numpy(std::vector<T>&& v) {
  auto* owned = new std::vector<T>(std::move(v));
  py::capsule free_it(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>({owned->size()}, {sizeof(T)}, owned->data(), free_it);
}

} // namespace av::python
