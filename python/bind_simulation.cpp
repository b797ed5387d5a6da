// Simulation: app/simulation.hpp's run loop from Python, numpy views of the stores, the plan's
// systems one by one. The GIL is released whenever the engine works; Ctrl-C is polled between
// steps and stops the run at a step boundary with a checkpoint written.
#include <chrono>
#include <climits>
#include <csignal>
#include <filesystem>
#include <functional>
#include <optional>
#include <set>

#include "app/run_command.hpp"
#include "app/simulation.hpp"
#include "engine/run_reader.hpp"
#include "python/bindings.hpp"

namespace av::python {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// A simulation and what its views need to know. Views hold it by shared_ptr, so the columns
/// they point into outlive the Python Simulation object.
struct Engine {
  std::unique_ptr<app::Simulation> sim;
  std::uint64_t epoch = 0; ///< bumped whenever views may have gone stale (run, rebuild)
  std::string key;         ///< canonical path of the run file, while it is open
  bool busy = false;       ///< the engine works (GIL released) on behalf of some thread

  void check_idle() const {
    if (busy)
      throw std::runtime_error("the simulation is busy (a run, system or save in another "
                               "thread)");
  }
  app::Simulation& get() {
    check_idle();
    if (!sim || sim->closed())
      throw std::runtime_error("the simulation is closed");
    return *sim;
  }
};

/// Marks the engine busy while it works without the GIL (taken and given back with the GIL).
struct Busy {
  Engine& e;
  explicit Busy(Engine& engine) : e(engine) { e.busy = true; }
  ~Busy() { e.busy = false; }
  Busy(const Busy&) = delete;
  Busy& operator=(const Busy&) = delete;
};

/// Run files open in a live Simulation of this process: a second one on the same file (a
/// restart, an overwrite) would corrupt it.
std::set<std::string>& open_files() {
  static std::set<std::string> files;
  return files;
}

std::string canonical(const std::string& path) {
  return fs::weakly_canonical(fs::absolute(path)).string();
}

void claim(const std::string& key) {
  if (open_files().count(key))
    throw std::runtime_error(key + ": open in a live Simulation of this process (close() it "
                                   "first)");
}

/// The Python-side Simulation: closes its run file when it goes away.
struct PySimulation {
  std::shared_ptr<Engine> e;
  explicit PySimulation(std::unique_ptr<app::Simulation> s) : e(std::make_shared<Engine>()) {
    e->key = canonical(s->scene().output.path);
    e->sim = std::move(s);
    open_files().insert(e->key);
  }
  PySimulation(const PySimulation&) = delete;
  PySimulation& operator=(const PySimulation&) = delete;
  void close() {
    if (!e->sim || e->sim->closed())
      return;
    e->check_idle();
    open_files().erase(e->key);
    Busy busy(*e);
    py::gil_scoped_release release;
    e->sim->close();
  }
  ~PySimulation() {
    try {
      close();
    } catch (const std::exception& ex) {
      PyErr_WarnEx(
          PyExc_RuntimeWarning,
          ("avalanche.Simulation: closing the run file failed: " + std::string(ex.what())).c_str(),
          1);
    }
  }
};

// ---- views --------------------------------------------------------------------------------

/// A numpy array on `col` (no copy) that keeps `e` alive.
template <class T> py::array view(const std::shared_ptr<Engine>& e, Column<T>& col, bool writable) {
  auto* keep = new std::shared_ptr<Engine>(e);
  py::capsule base(keep, [](void* p) { delete static_cast<std::shared_ptr<Engine>*>(p); });
  py::array a(py::dtype::of<T>(), {col.size()}, {sizeof(T)}, col.data(), base);
  if (!writable)
    a.attr("setflags")(py::arg("write") = false);
  return a;
}

/// One exposed column: its view and the engine's address of its data.
struct ColumnDef {
  const char* name;
  const char* doc;
  bool writable;
  std::function<py::array(const std::shared_ptr<Engine>&, World&)> view;
  std::function<std::uintptr_t(World&)> address;
};

template <class Store, class T>
ColumnDef column(const char* name, Store World::*store, Column<T> Store::*col, bool writable,
                 const char* doc) {
  return {
      name, doc, writable,
      [=](const std::shared_ptr<Engine>& e, World& w) { return view(e, w.*store.*col, writable); },
      [=](World& w) { return reinterpret_cast<std::uintptr_t>((w.*store.*col).data()); }};
}

const std::vector<ColumnDef>& particle_columns() {
  using P = ParticleStore;
  static const std::vector<ColumnDef> defs = {
      column("x", &World::particles, &P::x, true, "position x (d0), unwrapped between rebuilds"),
      column("y", &World::particles, &P::y, true, "position y (d0)"),
      column("vx", &World::particles, &P::vx, true, "peculiar velocity x (d0/t0)"),
      column("vy", &World::particles, &P::vy, true, "peculiar velocity y (d0/t0)"),
      column("omega", &World::particles, &P::omega, true, "spin about z (1/t0)"),
      column("fx", &World::particles, &P::fx, false, "contact force x (m d0/t0^2)"),
      column("fy", &World::particles, &P::fy, false, "contact force y (m d0/t0^2)"),
      column("torque", &World::particles, &P::torque, false, "contact torque (m d0^2/t0^2)"),
      column("radius", &World::particles, &P::radius, false, "radius (d0)"),
      column("inv_mass", &World::particles, &P::inv_mass, false, "1/m (1/m)"),
      column("inv_inertia", &World::particles, &P::inv_inertia, false, "1/I (1/(m d0^2))"),
      column("species", &World::particles, &P::species, false, "0 small, 1 large"),
      column("tag", &World::particles, &P::tag, false, "stable identity (snapshot order)"),
  };
  return defs;
}

const std::vector<ColumnDef>& contact_columns() {
  using C = ContactStore;
  static const std::vector<ColumnDef> defs = {
      column("i", &World::contacts, &C::i, false, "particle index (i < j)"),
      column("j", &World::contacts, &C::j, false, "particle index"),
      column("shift_x", &World::contacts, &C::shift_x, false, "periodic x shift of j (d0)"),
      column("shift_y", &World::contacts, &C::shift_y, false, "y image of j (-1, 0, 1)"),
      column("nx", &World::contacts, &C::nx, false, "unit normal from j to i, x"),
      column("ny", &World::contacts, &C::ny, false, "unit normal from j to i, y"),
      column("overlap", &World::contacts, &C::overlap, false,
             "(d_i + d_j)/2 - |r_ij| (d0); > 0 touching"),
      column("dist", &World::contacts, &C::dist, false, "|r_ij| (d0)"),
      column("xi_t", &World::contacts, &C::xi_t, false, "tangential spring history (d0)"),
      column("fn", &World::contacts, &C::fn, false, "normal force on i along n (m d0/t0^2)"),
      column("ft", &World::contacts, &C::ft, false, "tangential force on i along t (m d0/t0^2)"),
      column("sliding", &World::contacts, &C::sliding, false, "1 when the Coulomb cap is active"),
  };
  return defs;
}

/// The views of one store, valid while the engine's epoch is the one they were taken at.
template <int Which> struct Views {
  std::shared_ptr<Engine> e;
  std::uint64_t epoch;
  World& world() const {
    e->check_idle();
    if (e->epoch != epoch)
      throw std::runtime_error(
          "stale views: the simulation ran (or rebuilt its neighbor list, re-sorting the "
          "particles) since they were taken; take sim.particles / sim.contacts again");
    return e->sim->world();
  }
};
using ParticleViews = Views<0>;
using ContactViews = Views<1>;

const ColumnDef& find_column(const std::vector<ColumnDef>& defs, const std::string& name) {
  for (const ColumnDef& d : defs)
    if (name == d.name)
      return d;
  throw py::value_error("no column '" + name + "'");
}

template <class V>
void bind_views(py::module_& m, const char* name, const char* doc,
                const std::vector<ColumnDef>& defs, std::size_t (*size)(const World&)) {
  py::class_<V> c(m, name, doc);
  for (const ColumnDef& d : defs) {
    const std::string text = std::string(d.doc) + (d.writable ? "; writable" : "; read-only");
    c.def_property_readonly(
        d.name, [&d](const V& v) { return d.view(v.e, v.world()); }, text.c_str());
  }
  c.def("__len__", [size](const V& v) { return size(v.world()); })
      .def_property_readonly(
          "valid", [](const V& v) { return v.e->epoch == v.epoch; },
          "False once a run or a neighbor rebuild made these views stale.")
      .def_property_readonly("columns",
                             [&defs](const V&) {
                               py::list out;
                               for (const ColumnDef& d : defs)
                                 out.append(d.name);
                               return out;
                             })
      .def(
          "address",
          [&defs](const V& v, const std::string& column) {
            return find_column(defs, column).address(v.world());
          },
          py::arg("column"), "The engine's address of a column's data (views do not copy).");
}

// ---- running ------------------------------------------------------------------------------

/// Between steps, with the GIL taken at most every 20 ms: Ctrl-C (any pending Python signal
/// handler that raises) stops the run; the progress line goes to sys.stderr every half second.
/// Python runs signal handlers in the main thread only, so a run in another thread takes the
/// GIL only for its progress line.
struct Poll {
  bool progress = false;
  bool signals = true;
  std::int64_t first = 0, total = 0;
  Clock::time_point t0 = Clock::now(), last_check = t0, last_print = t0;
  std::optional<py::error_already_set> error;

  void print(const World& w, const char* end) const {
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    const std::string line = app::progress_line(w, w.box.step - first, total, elapsed);
    py::object err = py::module_::import("sys").attr("stderr");
    err.attr("write")("\r" + line + end);
    err.attr("flush")();
  }

  int operator()(const World& w) {
    const auto now = Clock::now();
    if ((!signals && !progress) || now - last_check < std::chrono::milliseconds(20))
      return 0;
    last_check = now;
    py::gil_scoped_acquire gil;
    try {
      if (signals && PyErr_CheckSignals() != 0)
        throw py::error_already_set();
      if (progress && now - last_print > std::chrono::milliseconds(500)) {
        print(w, "   ");
        last_print = now;
      }
    } catch (py::error_already_set& e) {
      error.emplace(std::move(e));
      return SIGINT;
    }
    return 0;
  }
};

py::dict run(PySimulation& self, const py::object& steps, const py::object& strain, bool progress) {
  app::Simulation& sim = self.e->get();
  if (!steps.is_none() && !strain.is_none())
    throw py::value_error("run(): give steps or strain, not both");
  const World& w = sim.world();
  app::Target target;
  if (!steps.is_none()) {
    const long long n = as_integer(steps, "run(): steps");
    if (n < 0)
      throw py::value_error("run(): steps must be >= 0, got " + std::to_string(n));
    target.step = n > LLONG_MAX - w.box.step ? LLONG_MAX : w.box.step + n;
  }
  if (!strain.is_none()) {
    target.strain = as_real(strain, "run(): strain");
    if (!std::isfinite(target.strain))
      throw py::value_error("run(): strain must be finite");
  }
  ++self.e->epoch;
  Poll poll;
  poll.progress = progress;
  const py::module_ threading = py::module_::import("threading");
  poll.signals = threading.attr("current_thread")().is(threading.attr("main_thread")());
  poll.first = w.box.step;
  poll.total = std::min(target.step, sim.end_step()) - poll.first;
  app::Control control;
  control.poll = [&poll](const World& world) { return poll(world); };
  app::RunSummary sum;
  {
    Busy busy(*self.e);
    py::gil_scoped_release release;
    sum = sim.advance(target, control);
  }
  if (progress)
    poll.print(w, "\n");
  if (poll.error)
    throw *poll.error; // KeyboardInterrupt, after the checkpoint
  py::dict out;
  out["steps"] = sum.steps;
  out["seconds"] = sum.seconds;
  out["particle_steps_per_second"] = sum.particle_steps_per_second;
  out["rebuilds"] = sum.rebuilds;
  out["first_step"] = sum.first_step;
  out["step"] = w.box.step;
  out["strain"] = w.box.strain;
  out["finished"] = sim.finished();
  return out;
}

app::SimulationOptions options(const py::object& threads) {
  app::SimulationOptions o;
  const long long t = threads.is_none() ? 0 : as_integer(threads, "threads");
  o.threads = static_cast<int>(t);
  if (!threads.is_none() && (t < 1 || t > 1024))
    throw py::value_error("threads must be in [1, 1024] (None = all cores)");
  o.quiet = true;
  return o;
}

std::unique_ptr<PySimulation> make(const SceneConfig& scene, const py::object& threads,
                                   const py::object& output, bool overwrite) {
  app::SimulationOptions o = options(threads);
  o.output = output.is_none() ? std::string() : fspath(output);
  o.overwrite = overwrite;
  claim(canonical(o.output.empty() ? scene.output.path : o.output));
  std::unique_ptr<app::Simulation> sim;
  {
    py::gil_scoped_release release;
    sim = std::make_unique<app::Simulation>(scene, o);
  }
  return std::make_unique<PySimulation>(std::move(sim));
}

std::unique_ptr<PySimulation> restart(const py::object& file, const py::object& set,
                                      const py::object& threads) {
  const std::string path = fspath(file);
  const std::vector<std::string> ov = overrides_from(set);
  const app::SimulationOptions o = options(threads);
  claim(canonical(path));
  std::unique_ptr<app::Simulation> sim;
  {
    py::gil_scoped_release release;
    sim = std::make_unique<app::Simulation>(app::Simulation::restart(path, ov, o));
  }
  return std::make_unique<PySimulation>(std::move(sim));
}

std::string save(PySimulation& self, const py::object& path, bool overwrite) {
  app::Simulation& sim = self.e->get();
  const std::string own = sim.scene().output.path;
  // A finished run keeps the checkpoint taken before its final snapshot (a restart that
  // extends it drops that snapshot), a failed one the last checkpoint before the blow-up; both
  // are flushed already.
  if (!sim.finished() && !sim.failed()) {
    Busy busy(*self.e);
    py::gil_scoped_release release;
    sim.checkpoint();
  }
  if (path.is_none())
    return own;
  const std::string to = fspath(path);
  if (fs::exists(to) && fs::equivalent(to, own))
    return own;
  if (fs::exists(to) && !overwrite)
    throw std::runtime_error(to + ": exists (pass overwrite=True to replace it)");
  claim(canonical(to));
  fs::copy_file(own, to, fs::copy_options::overwrite_existing);
  return to;
}

/// Layout of the stores: a change means the views moved or were re-sorted.
std::tuple<std::int64_t, std::size_t, const void*> layout(const World& w) {
  return {w.neighbor.rebuilds, w.contacts.size(), w.contacts.i.data()};
}

struct System {
  std::shared_ptr<Engine> e;
  std::string name, reads, writes, note;
};

} // namespace

// Defined in bind_results.cpp: the analysis reader's catalogue as a dict.
py::dict avalanches_of(const std::string& path, const std::string& part);

void bind_simulation(py::module_& m) {
  bind_views<ParticleViews>(
      m, "Particles",
      "Numpy views (no copy) of the particle columns, in the engine's current order (a "
      "neighbor rebuild re-sorts the particles in cell order; `tag` is the stable identity "
      "and snapshot order). Valid until the next run() or neighbor rebuild: afterwards these "
      "attributes raise, and arrays taken from them must not be used. x, y, vx, vy and omega "
      "are writable (the next step integrates from the written state, with the forces of the "
      "last evaluation); every other column is read-only.",
      particle_columns(), [](const World& w) { return w.particles.size(); });
  bind_views<ContactViews>(
      m, "Contacts",
      "Numpy views (no copy) of the contact columns: one slot per listed pair within range + "
      "skin, a contact where overlap > 0. Read-only; valid until the next run() or neighbor "
      "rebuild, like Particles.",
      contact_columns(), [](const World& w) { return w.contacts.size(); });

  py::class_<Observables>(m, "Observables",
                          "The stress system's last values (2D stress in m/t0^2): sxx, sxy, syx, "
                          "syy, sigma = sigma_n + sigma_t, pressure, contacts, sliding, "
                          "kinetic_energy (m d0^2/t0^2), at_step.")
      .def_readonly("sxx", &Observables::sxx)
      .def_readonly("sxy", &Observables::sxy)
      .def_readonly("syx", &Observables::syx)
      .def_readonly("syy", &Observables::syy)
      .def_readonly("sigma", &Observables::sigma)
      .def_readonly("sigma_n", &Observables::sigma_n)
      .def_readonly("sigma_t", &Observables::sigma_t)
      .def_readonly("pressure", &Observables::pressure)
      .def_readonly("contacts", &Observables::contacts)
      .def_readonly("sliding", &Observables::sliding)
      .def_readonly("kinetic_energy", &Observables::kinetic_energy)
      .def_readonly("at_step", &Observables::at_step)
      .def("__repr__", [](const Observables& o) {
        return "Observables(at_step=" + std::to_string(o.at_step) +
               ", sigma=" + std::string(py::repr(py::float_(o.sigma))) +
               ", pressure=" + std::string(py::repr(py::float_(o.pressure))) +
               ", contacts=" + std::to_string(o.contacts) + ")";
      });

  py::class_<Box>(m, "Box",
                  "The box: length L and Lees-Edwards offset (d0), strain, time (t0), step, "
                  "shear_rate (1/t0).")
      .def_readonly("length", &Box::length)
      .def_readonly("offset", &Box::offset)
      .def_readonly("strain", &Box::strain)
      .def_readonly("time", &Box::time)
      .def_readonly("step", &Box::step)
      .def_readonly("shear_rate", &Box::shear_rate)
      .def("__repr__", [](const Box& b) {
        return "Box(length=" + std::string(py::repr(py::float_(b.length))) +
               ", strain=" + std::string(py::repr(py::float_(b.strain))) +
               ", step=" + std::to_string(b.step) + ")";
      });

  py::class_<System>(m, "System",
                     "One system of the plan; calling it runs it once on the current state, "
                     "ignoring its cadence (output systems write to the run file).")
      .def_readonly("name", &System::name)
      .def_readonly("reads", &System::reads)
      .def_readonly("writes", &System::writes)
      .def_readonly("note", &System::note)
      .def("__call__",
           [](System& s) {
             app::Simulation& sim = s.e->get();
             const auto before = layout(sim.world());
             try {
               Busy busy(*s.e);
               py::gil_scoped_release release;
               sim.run_system(s.name);
             } catch (...) {
               ++s.e->epoch;
               throw;
             }
             if (layout(sim.world()) != before)
               ++s.e->epoch;
           })
      .def("__repr__", [](const System& s) {
        return "System(" + s.name + ", reads: " + s.reads + "; writes: " + s.writes + ")";
      });

  py::class_<PySimulation>(m, "Simulation", R"(A run of a scene: packing, shear, run file.

Simulation(scene, *, threads=None, output=None, overwrite=False) packs the scene and readies
the shear exactly as `avalanche run` does, writing the run file at `output` (default the
scene's output.path; an existing file is refused unless overwrite=True). run() shears; the run
file ends as `avalanche run` would have written it, bit for bit, however the run is cut into
pieces. The GIL is released while the engine works; Ctrl-C stops a run between two steps,
writes a checkpoint and raises KeyboardInterrupt (run() continues it). close() (or the end of
a `with` block, or the object going away) checkpoints an unfinished run and closes the file.)")
      .def(py::init(&make), py::arg("scene"), py::kw_only(), py::arg("threads") = py::none(),
           py::arg("output") = py::none(), py::arg("overwrite") = false)
      .def_static("restart", &restart, py::arg("path"), py::kw_only(), py::arg("set") = py::none(),
                  py::arg("threads") = py::none(),
                  "Continues a run file from its checkpoint, as `avalanche run --restart`; `set` "
                  "may change shear.strain_end, shear.steps and the output cadences of wall "
                  "time only.")
      .def("run", &run, py::kw_only(), py::arg("steps") = py::none(),
           py::arg("strain") = py::none(), py::arg("progress") = false,
           "Shears `steps` more steps, or up to the first step at which the strain reaches "
           "`strain`, or (neither) to the end of the run; never past the end, where the final "
           "snapshot is written and the file marked complete. progress=True prints a progress "
           "line to sys.stderr. Returns steps, seconds, particle_steps_per_second, rebuilds, "
           "first_step, step, strain, finished.")
      .def_property_readonly(
          "particles",
          [](PySimulation& s) {
            s.e->get();
            return ParticleViews{s.e, s.e->epoch};
          },
          "Numpy views of the particle columns (see Particles).")
      .def_property_readonly(
          "contacts",
          [](PySimulation& s) {
            s.e->get();
            return ContactViews{s.e, s.e->epoch};
          },
          "Numpy views of the contact columns (see Contacts).")
      .def_property_readonly(
          "observables", [](PySimulation& s) { return s.e->get().world().obs; },
          "The observables of the last stress evaluation (a copy).")
      .def_property_readonly(
          "box", [](PySimulation& s) { return s.e->get().world().box; }, "The box (a copy).")
      .def_property_readonly("step", [](PySimulation& s) { return s.e->get().world().box.step; })
      .def_property_readonly("strain",
                             [](PySimulation& s) { return s.e->get().world().box.strain; })
      .def_property_readonly("end_step", [](PySimulation& s) { return s.e->get().end_step(); })
      .def_property_readonly("finished", [](PySimulation& s) { return s.e->get().finished(); })
      .def_property_readonly("closed",
                             [](PySimulation& s) { return !s.e->sim || s.e->sim->closed(); })
      .def_property_readonly("threads", [](PySimulation& s) { return s.e->get().threads(); })
      .def_property_readonly(
          "scene", [](PySimulation& s) { return s.e->get().scene(); }, "The scene (a copy).")
      .def_property_readonly(
          "path", [](PySimulation& s) { return s.e->get().scene().output.path; }, "The run file.")
      .def_property_readonly(
          "packing",
          [](PySimulation& s) {
            app::Simulation& sim = s.e->get();
            py::dict out;
            out["steps"] = sim.packing().steps;
            out["seconds"] = sim.packing_seconds();
            out["max_overlap_ratio"] = sim.packing().max_overlap_ratio;
            out["final_overlap_ratio"] = sim.packing().final_overlap_ratio;
            return out;
          },
          "The packing: steps, seconds, max and final overlap / smaller diameter (zeros after "
          "a restart).")
      .def_property_readonly(
          "systems",
          [](PySimulation& s) {
            py::list out;
            for (const SystemEntry& e : s.e->get().plan().systems)
              out.append(e.name);
            return out;
          },
          "The names of the plan's systems, in step order.")
      .def(
          "system",
          [](PySimulation& s, const std::string& name) {
            for (const SystemEntry& e : s.e->get().plan().systems)
              if (e.name == name)
                return System{s.e, e.name, describe(e.reads), describe(e.writes), e.note};
            std::string names;
            for (const SystemEntry& e : s.e->get().plan().systems)
              names += (names.empty() ? "" : ", ") + e.name;
            throw py::value_error("no system '" + name + "' in this scene's plan (" + names + ")");
          },
          py::arg("name"), "One system of the plan, to call on the current state.")
      .def(
          "plan", [](PySimulation& s) { return app::plan_text(s.e->get().scene()); },
          "The plan as `avalanche plan` prints it.")
      .def(
          "avalanches",
          [](PySimulation& s, const std::string& part) {
            app::Simulation& sim = s.e->get();
            {
              Busy busy(*s.e);
              py::gil_scoped_release release;
              sim.flush();
            }
            return avalanches_of(sim.scene().output.path, part);
          },
          py::arg("part") = "total",
          "The avalanches completed so far of sigma ('total'), sigma_n ('normal') or sigma_t "
          "('tangential'), read back from the run file (as RunFile.avalanches).")
      .def(
          "flush",
          [](PySimulation& s) {
            app::Simulation& sim = s.e->get();
            Busy busy(*s.e);
            py::gil_scoped_release release;
            sim.flush();
          },
          "Writes completed events and buffered series rows to the run file.")
      .def("save", &save, py::arg("path") = py::none(), py::kw_only(), py::arg("overwrite") = false,
           "Writes a checkpoint of the current step into the run file, and with `path` copies "
           "the file there: Simulation.restart(path) continues from it, RunFile(path) reads "
           "it. Returns the path.")
      .def("close", &PySimulation::close,
           "Checkpoints an unfinished run and closes the run file; views stay readable.")
      .def("__enter__", [](PySimulation& s) -> PySimulation& { return s; })
      .def("__exit__",
           [](PySimulation& s, const py::args&) {
             s.close();
             return false;
           })
      .def("__repr__", [](PySimulation& s) {
        if (!s.e->sim || s.e->sim->closed())
          return std::string("Simulation(closed)");
        const app::Simulation& sim = *s.e->sim;
        return "Simulation(" + sim.scene().output.path +
               ", N=" + std::to_string(sim.world().particles.size()) + ", step " +
               std::to_string(sim.world().box.step) + "/" + std::to_string(sim.end_step()) + ")";
      });
}

} // namespace av::python
