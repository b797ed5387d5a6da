// Scene: the engine's scene table (engine/scene.hpp) from Python. Every key, type check, bound
// and message is the table's: a key added there appears here with nothing to change.
#include <cstdio>
#include <sstream>

#include <toml++/toml.h>

#include "app/run_command.hpp"
#include "python/bindings.hpp"

namespace av::python {
namespace {

std::string full_key(const SceneKey& k) {
  return std::string(k.section) + "." + k.key;
}

/// The TOML literal of a Python scalar, typed as Python types it.
std::string toml_literal(const std::string& key, const py::handle& v) {
  if (PyBool_Check(v.ptr()))
    return v.ptr() == Py_True ? "true" : "false";
  if (PyIndex_Check(v.ptr())) // int, numpy integers
    return py::str(py::reinterpret_steal<py::object>(PyNumber_Index(v.ptr())));
  if (PyFloat_Check(v.ptr()) || py::hasattr(v, "__float__")) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v.cast<double>());
    std::string s = buf;
    if (s.find_first_of(".ein") == std::string::npos)
      s += ".0"; // a float stays a float: an integer key given 2.0 is refused as in a file
    return s;
  }
  if (PyUnicode_Check(v.ptr())) {
    std::ostringstream os;
    os << toml::value<std::string>(v.cast<std::string>());
    return os.str();
  }
  throw SceneError(key, "expected a number, an integer, true/false or a string, got " +
                            std::string(py::str(v.get_type().attr("__name__"))));
}

SceneConfig parse(const std::string& toml, const py::handle& values, const py::handle& set,
                  const std::string& source) {
  std::vector<std::string> ov = overrides_from(values);
  for (std::string& s : overrides_from(set))
    ov.push_back(std::move(s));
  return parse_scene(toml, ov, source);
}

/// A scene file's required sections, empty: every key at its default.
constexpr const char* empty_scene = "[particles]\n[contact]\n[shear]\n";

const SceneValue* find(const std::vector<std::pair<SceneKey, SceneValue>>& values,
                       const std::string& key) {
  for (const auto& [k, v] : values)
    if (full_key(k) == key)
      return &v;
  return nullptr;
}

py::dict to_dict(const SceneConfig& s, bool nested) {
  py::dict out;
  for (const auto& [k, v] : scene_values(s)) {
    if (!nested) {
      out[py::str(full_key(k))] = to_python(v);
      continue;
    }
    py::str section(k.section);
    if (!out.contains(section))
      out[section] = py::dict();
    out[section].cast<py::dict>()[py::str(k.key)] = to_python(v);
  }
  return out;
}

std::string repr(const SceneConfig& s) {
  const auto defaults = scene_values(SceneConfig{});
  std::string text = "Scene(";
  bool first = true;
  for (const auto& [k, v] : scene_values(s)) {
    const SceneValue* d = find(defaults, full_key(k));
    if (d && *d == v)
      continue;
    text +=
        std::string(first ? "" : ", ") + full_key(k) + "=" + std::string(py::repr(to_python(v)));
    first = false;
  }
  return text + ")";
}

} // namespace

std::vector<std::string> overrides_from(const py::handle& values) {
  std::vector<std::string> out;
  if (values.is_none())
    return out;
  if (!py::isinstance<py::dict>(values))
    throw py::type_error("scene values are a dict {\"section.key\": value} or "
                         "{\"section\": {\"key\": value}}, got " +
                         std::string(py::str(values.get_type().attr("__name__"))));
  for (const auto& [k, v] : values.cast<py::dict>()) {
    const std::string key = py::str(k);
    if (py::isinstance<py::dict>(v)) {
      for (const auto& [k2, v2] : v.cast<py::dict>()) {
        const std::string full = key + "." + std::string(py::str(k2));
        out.push_back(full + "=" + toml_literal(full, v2));
      }
      continue;
    }
    if (key.find('.') == std::string::npos)
      throw SceneError(key, "not a section.key (a section takes a dict of its keys)");
    out.push_back(key + "=" + toml_literal(key, v));
  }
  return out;
}

py::object to_python(const SceneValue& v) {
  return std::visit([](const auto& x) -> py::object { return py::cast(x); }, v);
}

void bind_scene(py::module_& m) {
  py::class_<SceneConfig> scene(m, "Scene", R"(Every parameter of a run: the engine's scene table.

Scene(values=None, *, set=None) builds one from a dict, flat {"particles.n": 512} or nested
{"particles": {"n": 512}}; keys not given keep their defaults (avalanche keys). Scene.load(path,
set=...) reads a TOML scene file, as `avalanche run --set`. Values are checked by the engine's
table (type, bounds, combinations): a bad key or value raises SceneError (a ValueError) whose
`key` names it. A Scene is immutable; scene.set({...}) returns a changed copy.)");
  def_init(scene,
           "__init__(self, values: dict[str, Any] | None = None, *, set: dict[str, Any] | None = "
           "None) -> None",
           py::init([](const py::object& values, const py::object& set) {
             return parse(empty_scene, values, set, "scene");
           }),
           "A scene from a dict of values (flat or nested) and `set` on top; other keys keep "
           "their defaults.",
           py::arg("values") = py::none(), py::kw_only(), py::arg("set") = py::none());
  def_static(
      scene, "load(path: str | os.PathLike[str], *, set: dict[str, Any] | None = None) -> Scene",
      [](const py::object& path, const py::object& set) {
        const std::string file = fspath(path);
        require_file(file, "scene file");
        return load_scene(file, overrides_from(set));
      },
      "Reads a TOML scene file and applies `set` ({\"section.key\": value}), as "
      "`avalanche run SCENE --set section.key=value`; FileNotFoundError if it is missing.",
      py::arg("path"), py::kw_only(), py::arg("set") = py::none());
  def_static(
      scene,
      "from_toml(text: str, *, set: dict[str, Any] | None = None, source: str = 'scene') -> Scene",
      [](const std::string& text, const py::object& set, const std::string& source) {
        return parse(text, py::none(), set, source);
      },
      "A scene from TOML text (`source` names it in messages).", py::arg("text"), py::kw_only(),
      py::arg("set") = py::none(), py::arg("source") = "scene");
  def(
      scene, "set(self, values: dict[str, Any]) -> Scene",
      [](const SceneConfig& s, const py::object& values) {
        return parse(to_toml(s), values, py::none(), "scene");
      },
      "A copy with `values` ({\"section.key\": value}) applied.", py::arg("values"));
  def(
      scene, "__getitem__(self, key: str) -> float | int | bool | str",
      [](const SceneConfig& s, const std::string& key) {
        const auto values = scene_values(s);
        if (const SceneValue* v = find(values, key))
          return to_python(*v);
        throw py::key_error(key);
      },
      "The value of \"section.key\"; KeyError for an unknown key.", py::arg("key"));
  def(
      scene, "__contains__(self, key: str, /) -> bool",
      [](const SceneConfig& s, const std::string& key) {
        return find(scene_values(s), key) != nullptr;
      },
      "Whether \"section.key\" is a scene key.");
  def(
      scene, "keys(self) -> list[str]",
      [](const SceneConfig& s) {
        py::list out;
        for (const auto& [k, v] : scene_values(s))
          out.append(full_key(k));
        return out;
      },
      "Every key, \"section.key\", in the table's order.");
  def(
      scene, "__iter__(self) -> Iterator[str]",
      [](const SceneConfig& s) {
        py::list keys;
        for (const auto& [k, v] : scene_values(s))
          keys.append(full_key(k));
        return py::iter(keys);
      },
      "Iterates over the keys.");
  def(
      scene, "__len__(self) -> int", [](const SceneConfig& s) { return scene_values(s).size(); },
      "The number of keys.");
  def(scene, "to_dict(self, nested: bool = False) -> dict[str, Any]", &to_dict,
      "Every key and its value: {\"section.key\": value}, or {section: {key: value}} with "
      "nested=True (Scene(d) takes either back).",
      py::arg("nested") = false);
  def(scene, "toml(self) -> str", &to_toml,
      "The resolved scene as TOML (every key, defaults included).");
  def(scene, "plan(self) -> str", &app::plan_text,
      "The systems this scene schedules, in order, with what they read and write (as "
      "`avalanche plan`).");
  property(
      scene, "derived: dict[str, float]",
      [](const SceneConfig& s) {
        const Derived d = derive(s);
        py::dict out;
        out["k_n"] = d.k_n, out["eta_n"] = d.eta_n, out["k_t"] = d.k_t;
        out["eta_t"] = d.eta_t, out["d_small"] = d.d_small, out["d_large"] = d.d_large;
        out["box_length"] = d.box_length, out["collision_time"] = d.collision_time;
        return out;
      },
      "Constants derived from the scene: k_n, eta_n, k_t, eta_t (m/t0^2, m/t0), d_small, "
      "d_large, box_length (d0), collision_time (t0).");
  property(scene, "total_steps: int", &total_steps, "Steps the run takes.");
  def(
      scene, "__eq__(self, other: object, /) -> bool",
      [](const SceneConfig& a, const py::object& other) {
        if (!py::isinstance<SceneConfig>(other))
          return false;
        const auto va = scene_values(a), vb = scene_values(other.cast<const SceneConfig&>());
        for (std::size_t k = 0; k < va.size(); ++k)
          if (va[k].second != vb[k].second)
            return false;
        return true;
      },
      "Equal when every key has the same value.");
  scene.attr("__hash__") = py::none();
  scene.def("__repr__", &repr);

  def(
      m, "keys() -> list[dict[str, Any]]",
      [] {
        py::list out;
        for (const auto& [k, v] : scene_values(SceneConfig{})) {
          py::dict row;
          row["key"] = full_key(k);
          row["default"] = to_python(v);
          row["units"] = k.units;
          row["doc"] = k.doc;
          out.append(row);
        }
        return out;
      },
      "Every scene key with its default, units and meaning (as `avalanche keys`).");
}

} // namespace av::python
