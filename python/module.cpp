// The Python module `avalanche`: Scene, Simulation (views, systems, observables), RunFile,
// analyze(). docs/PYTHON.md is its guide.
#include "python/bindings.hpp"

#include "avalanche/version.hpp"
#include "engine/blow_up.hpp"
#include "engine/h5.hpp"

namespace av::python {
namespace {

// The module's exception types; they live as long as the interpreter (deliberately never
// released: a static py::object would be decremented after the interpreter is gone).
PyObject* scene_error = nullptr;
PyObject* blow_up = nullptr;

void raise(PyObject* type, const char* what,
           const std::vector<std::pair<const char*, py::object>>& attrs) {
  py::object inst = py::reinterpret_borrow<py::object>(type)(what);
  for (const auto& [name, value] : attrs)
    inst.attr(name) = value;
  PyErr_SetObject(type, inst.ptr());
}

} // namespace
} // namespace av::python

PYBIND11_MODULE(avalanche, m) {
  using namespace av::python;
  // Docstrings carry their own signatures (bindings.hpp: inspect.signature reads them).
  py::options options;
  options.disable_function_signatures();
  m.doc() = "avalanche: sheared frictional disks and their avalanches, driven from Python.\n"
            "Scene, Simulation, RunFile and analyze() call the C++ engine; see docs/PYTHON.md.";
  m.attr("__version__") = av::engine_version;

  scene_error = py::exception<av::SceneError>(m, "SceneError", PyExc_ValueError).inc_ref().ptr();
  py::setattr(m.attr("SceneError"), "__doc__",
              py::str("A scene problem (a ValueError): `key` names the offending section.key "
                      "(or the file), the message says what is wrong."));
  blow_up = py::exception<av::BlowUp>(m, "BlowUp", PyExc_RuntimeError).inc_ref().ptr();
  py::setattr(m.attr("BlowUp"), "__doc__",
              py::str("A numerical blow-up (a RuntimeError): `cause` says what broke, `step` "
                      "where; the run file holds the last good state and is marked failed."));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p)
        std::rethrow_exception(p);
    } catch (const av::SceneError& e) {
      raise(scene_error, e.what(), {{"key", py::str(e.key())}});
    } catch (const av::BlowUp& e) {
      raise(blow_up, e.what(), {{"cause", py::str(e.cause())}, {"step", py::int_(e.step())}});
    } catch (const av::h5::IoError& e) {
      // OSError(errno, message) is the errno's subclass (ENOSPC, EFBIG: OSError itself).
      py::object err =
          e.error_number() != 0
              ? py::reinterpret_borrow<py::object>(PyExc_OSError)(e.error_number(), e.what())
              : py::reinterpret_borrow<py::object>(PyExc_OSError)(e.what());
      PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(err.ptr())), err.ptr());
    }
  });

  bind_scene(m);
  bind_simulation(m);
  bind_results(m);
}
