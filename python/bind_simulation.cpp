// Simulation: app/simulation.hpp's run loop from Python, numpy views of the stores, the plan's
// systems one by one. The GIL is released whenever the engine works; Ctrl-C is polled between
// steps and stops the run at a step boundary with a checkpoint written.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <functional>
#include <optional>
#include <set>

#include "app/run_command.hpp"
#include "app/simulation.hpp"
#include "engine/run_reader.hpp"
#include "python/bindings.hpp"
#include "systems/contact_force.hpp"

namespace av::python {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// The memory of one column that numpy arrays point into. While attached, that is the engine's
/// own column (the lease keeps the engine alive); detach() moves the column's buffer into the
/// lease and leaves the engine a copy, before anything can reallocate or re-sort the column, so
/// an array handed to Python never points at memory the engine has freed: a stale array keeps
/// the values of the moment it went stale, in memory its lease owns, and is made read-only.
struct Lease {
  virtual ~Lease() = default;
  virtual void detach() = 0;
  std::vector<py::weakref> arrays; ///< handed out on this lease (made read-only at detach)
};

struct Engine;

template <class T> struct ColumnLease final : Lease {
  std::shared_ptr<Engine> engine; ///< while attached
  Column<T>* column = nullptr;    ///< the engine's column, while attached
  Column<T> owned;                ///< the buffer the arrays point into, once detached
  void detach() override {
    owned.swap(*column); // the arrays' buffer, at its address, is now the lease's
    *column = owned;     // the engine goes on with a copy
    column = nullptr;
    engine.reset();
  }
};

/// A simulation and what its views need to know. Views and attached leases hold it by
/// shared_ptr, so the columns they point into outlive the Python Simulation object.
struct Engine {
  std::unique_ptr<app::Simulation> sim;
  std::uint64_t epoch = 0;  ///< bumped whenever views may have gone stale (run, rebuild)
  std::string key;          ///< canonical path of the run file, while it is open
  bool busy = false;        ///< the engine works (GIL released) on behalf of some thread
  bool in_callback = false; ///< a run() callback is running (views readable, no driving)
  std::vector<std::pair<const void*, std::weak_ptr<Lease>>> leases; ///< by column

  void check_idle() const {
    if (busy)
      throw std::runtime_error("the simulation is busy (a run, system or save in another "
                               "thread)");
  }
  /// The simulation, to read.
  app::Simulation& get() {
    check_idle();
    if (!sim || sim->closed())
      throw std::runtime_error("the simulation is closed");
    return *sim;
  }
  /// The simulation, to drive (`what` names the call): not from inside a run() callback.
  app::Simulation& drive(const char* what) {
    if (in_callback)
      throw std::runtime_error(std::string(what) + " cannot be called from a run() callback "
                                                   "(read the views and observables there; "
                                                   "drive the simulation after run() returns)");
    return get();
  }

  /// The lease of `col`'s current buffer: shared by every array on it until it detaches.
  template <class T>
  std::shared_ptr<ColumnLease<T>> lease_for(const std::shared_ptr<Engine>& self, Column<T>& col) {
    for (auto& [key, weak] : leases)
      if (key == &col)
        if (auto l = weak.lock())
          return std::static_pointer_cast<ColumnLease<T>>(l);
    auto l = std::make_shared<ColumnLease<T>>();
    l->engine = self;
    l->column = &col;
    std::erase_if(leases, [](const auto& e) { return e.second.expired(); });
    leases.emplace_back(&col, l);
    return l;
  }

  /// Before anything may reallocate or re-sort the columns (with the GIL): every array handed
  /// out so far keeps its memory and goes read-only; views taken so far go stale.
  void detach_all() {
    for (auto& [key, weak] : leases)
      if (auto l = weak.lock()) {
        l->detach();
        for (const py::weakref& ref : l->arrays) {
          py::object a = ref();
          if (!a.is_none())
            a.attr("setflags")(py::arg("write") = false);
        }
        l->arrays.clear();
      }
    leases.clear();
    ++epoch;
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

/// A numpy array on `col` (no copy) that keeps the column's buffer alive (its lease).
template <class T> py::array view(const std::shared_ptr<Engine>& e, Column<T>& col, bool writable) {
  const std::shared_ptr<ColumnLease<T>> lease = e->lease_for(e, col);
  auto* keep = new std::shared_ptr<Lease>(lease);
  py::capsule base(keep, [](void* p) { delete static_cast<std::shared_ptr<Lease>*>(p); });
  py::array a(py::dtype::of<T>(), {col.size()}, {sizeof(T)}, col.data(), base);
  if (!writable)
    a.attr("setflags")(py::arg("write") = false);
  if (lease->arrays.size() >= 64) // arrays taken and dropped in a loop: forget the dead ones
    std::erase_if(lease->arrays, [](const py::weakref& r) { return r().is_none(); });
  lease->arrays.emplace_back(a);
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

/// A geometry column (nx, ny, dist): the plan's fused pass does not store these, so the view
/// makes them first from the positions (sys::store_geometry, the pass's bits).
ColumnDef geometry_column(const char* name, Column<double> ContactStore::*col, const char* doc) {
  ColumnDef d = column(name, &World::contacts, col, false, doc);
  d.view = [v = d.view](const std::shared_ptr<Engine>& e, World& w) {
    sys::store_geometry(w);
    return v(e, w);
  };
  d.address = [a = d.address](World& w) {
    sys::store_geometry(w);
    return a(w);
  };
  return d;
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
      column("image_x", &World::contacts, &C::image_x, false,
             "periodic x image of j, in box lengths: r_ij = r_i - r_j + (image_x L + image_y "
             "offset, image_y L)"),
      column("image_y", &World::contacts, &C::image_y, false, "y image of j (-1, 0, 1)"),
      geometry_column("nx", &C::nx, "unit normal from j to i, x"),
      geometry_column("ny", &C::ny, "unit normal from j to i, y"),
      column("overlap", &World::contacts, &C::overlap, false,
             "(d_i + d_j)/2 - |r_ij| (d0); > 0 touching"),
      geometry_column("dist", &C::dist, "|r_ij| (d0)"),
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
  std::int64_t step; ///< when they were taken
  bool valid() const { return e->epoch == epoch; }
  World& world() const {
    e->check_idle();
    if (!valid())
      throw std::runtime_error(
          "stale views: the simulation ran (or rebuilt its neighbor list, re-sorting the "
          "particles) since they were taken at step " +
          std::to_string(step) + "; take sim.particles / sim.contacts again");
    return e->sim->world();
  }
};
using ParticleViews = Views<0>;
using ContactViews = Views<1>;

/// sim.particles / sim.contacts: views of the current epoch.
template <class V> V take_views(PySimulation& s) {
  const std::int64_t step = s.e->get().world().box.step;
  return V{s.e, s.e->epoch, step};
}

const ColumnDef& find_column(const std::vector<ColumnDef>& defs, const std::string& name) {
  for (const ColumnDef& d : defs)
    if (name == d.name)
      return d;
  throw py::value_error("no column '" + name + "'");
}

const char* array_type(const std::string& name) {
  if (name == "species" || name == "sliding")
    return "npt.NDArray[np.uint8]";
  if (name == "image_x" || name == "image_y")
    return "npt.NDArray[np.int8]";
  if (name == "tag" || name == "i" || name == "j")
    return "npt.NDArray[np.uint32]";
  return "npt.NDArray[np.float64]";
}

template <class V>
py::class_<V> bind_views(py::module_& m, const char* name, const char* doc,
                         const std::vector<ColumnDef>& defs, std::size_t (*size)(const World&)) {
  py::class_<V> c(m, name, doc);
  for (const ColumnDef& d : defs)
    property(
        c, std::string(d.name) + ": " + array_type(d.name),
        [&d](const V& v) { return d.view(v.e, v.world()); },
        std::string(d.doc) + (d.writable ? "; writable" : "; read-only") + ".");
  def(
      c, "__len__(self) -> int", [size](const V& v) { return size(v.world()); },
      "The number of rows (particles or contact slots).");
  property(
      c, "valid: bool", [](const V& v) { return v.valid(); },
      "False once a run, refresh(), place() or a neighbor rebuild made these views stale.");
  property(
      c, "columns: list[str]",
      [&defs](const V&) {
        py::list out;
        for (const ColumnDef& d : defs)
          out.append(d.name);
        return out;
      },
      "The column names, in the engine's order.");
  def(
      c, "address(self, column: str) -> int",
      [&defs](const V& v, const std::string& column) {
        return find_column(defs, column).address(v.world());
      },
      "The engine's address of a column's data (views do not copy).", py::arg("column"));
  return c;
}

// ---- running ------------------------------------------------------------------------------

/// Between steps, with the GIL taken at most every 20 ms: Ctrl-C (any pending Python signal
/// handler that raises) stops the run; the progress line goes to sys.stderr every half second.
/// Python runs signal handlers in the main thread only, so a run in another thread takes the
/// GIL only for its progress line. A callback, when given, runs every `every` steps.
struct Poll {
  bool progress = false;
  bool signals = true;
  std::int64_t first = 0, total = 0;
  Clock::time_point t0 = Clock::now(), last_check = t0, last_print = t0;
  std::optional<py::error_already_set> error;
  Engine* engine = nullptr;
  py::object callback = py::none(); ///< None: no callback
  py::object self;                  ///< the Python Simulation, the callback's argument
  std::int64_t every = 1;

  void print(const World& w, std::int64_t done, double elapsed, const char* end) const {
    const std::string line = app::progress_line(w, done, total, elapsed);
    py::object err = py::module_::import("sys").attr("stderr");
    err.attr("write")("\r" + line + end);
    err.attr("flush")();
  }

  /// The callback, with the GIL: views taken inside it are valid until it returns.
  int call_back(const World& w) {
    py::gil_scoped_acquire gil;
    engine->busy = false;
    engine->in_callback = true;
    bool failed = false;
    try {
      callback(self);
    } catch (py::error_already_set& e) {
      error.emplace(std::move(e));
      failed = true;
    }
    engine->in_callback = false;
    engine->detach_all(); // what it took must not follow the engine into the next steps
    engine->busy = true;
    // What it wrote is checked as a run's start is (no checkpoint of a non-finite state).
    app::check_finite_state(w);
    return failed ? SIGINT : 0;
  }

  int operator()(const World& w) {
    if (!callback.is_none() && w.box.step % every == 0)
      if (const int stop = call_back(w))
        return stop;
    if (!signals && !progress)
      return 0;
    const auto now = Clock::now();
    if (now - last_check < std::chrono::milliseconds(20))
      return 0;
    last_check = now;
    py::gil_scoped_acquire gil;
    try {
      if (signals && PyErr_CheckSignals() != 0)
        throw py::error_already_set();
      if (progress && now - last_print > std::chrono::milliseconds(500)) {
        print(w, w.box.step - first, std::chrono::duration<double>(now - t0).count(), "   ");
        last_print = now;
      }
    } catch (py::error_already_set& e) {
      error.emplace(std::move(e));
      return SIGINT;
    }
    return 0;
  }
};

py::dict run(PySimulation& self, const py::object& steps, const py::object& strain, bool progress,
             const py::object& callback, const py::object& every) {
  app::Simulation& sim = self.e->drive("run()");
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
    if (target.strain < w.box.strain)
      throw py::value_error("run(strain=" + std::string(py::repr(py::float_(target.strain))) +
                            "): the simulation is at strain " +
                            std::string(py::repr(py::float_(w.box.strain))) + " already (step " +
                            std::to_string(w.box.step) +
                            "); strain= is the strain to reach, steps= how far to go");
  }
  Poll poll;
  if (!callback.is_none()) {
    if (!PyCallable_Check(callback.ptr()))
      throw py::type_error("run(): callback must be callable, got " +
                           std::string(py::str(callback.get_type().attr("__name__"))));
    poll.every = as_integer(every, "run(): every");
    if (poll.every < 1)
      throw py::value_error("run(): every must be >= 1, got " + std::to_string(poll.every));
    poll.callback = callback;
    poll.self = py::cast(&self, py::return_value_policy::reference);
  }
  app::check_finite_state(w); // before the views go stale: what was written can be fixed
  self.e->detach_all();
  poll.engine = self.e.get();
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
  if (progress) // the returned speed, on the line too
    poll.print(w, sum.steps, sum.seconds, "\n");
  if (poll.error)
    throw *poll.error; // KeyboardInterrupt or the callback's exception, after the checkpoint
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

/// An output path must not exist (unless overwrite) and must be in an existing directory.
void check_output(const std::string& path, bool overwrite) {
  if (fs::exists(path) && !overwrite)
    raise_os_error(PyExc_FileExistsError, EEXIST,
                   "the output file exists (pass overwrite=True to replace it)", path);
  const fs::path parent = fs::absolute(path).parent_path();
  if (!fs::is_directory(parent))
    raise_os_error(PyExc_FileNotFoundError, ENOENT,
                   "the output directory " + parent.string() + " does not exist", path);
}

app::SimulationOptions options(const py::object& threads) {
  app::SimulationOptions o;
  const long long t = threads.is_none() ? 0 : as_integer(threads, "threads");
  o.threads = static_cast<int>(t);
  if (!threads.is_none() && (t < 1 || t > 1024))
    throw py::value_error("threads must be in [1, 1024] (None = all cores)");
  o.quiet = true;
  o.frontend = app::Frontend::python;
  return o;
}

std::unique_ptr<PySimulation> make(const SceneConfig& scene, const py::object& threads,
                                   const py::object& output, bool overwrite) {
  app::SimulationOptions o = options(threads);
  o.output = output.is_none() ? std::string() : fspath(output);
  o.overwrite = overwrite;
  const std::string path = o.output.empty() ? scene.output.path : o.output;
  claim(canonical(path));
  check_output(path, overwrite);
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
  require_file(path, "run file");
  std::unique_ptr<app::Simulation> sim;
  {
    py::gil_scoped_release release;
    sim = std::make_unique<app::Simulation>(app::Simulation::restart(path, ov, o));
  }
  return std::make_unique<PySimulation>(std::move(sim));
}

std::string save(PySimulation& self, const py::object& path, bool overwrite) {
  app::Simulation& sim = self.e->drive("save()");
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
  claim(canonical(to));
  check_output(to, overwrite);
  fs::copy_file(own, to, fs::copy_options::overwrite_existing);
  return to;
}

/// Layout of the stores: a change means the views moved or were re-sorted.
std::tuple<std::int64_t, std::size_t, const void*> layout(const World& w) {
  return {w.neighbor.rebuilds, w.contacts.size(), w.contacts.i.data()};
}

/// One column of place(): the values for the given tags, as float64.
std::vector<double> place_values(const py::object& v, std::size_t n, const char* name) {
  const py::module_ np = py::module_::import("numpy");
  const py::object values = np.attr("asarray")(v, "float64");
  const std::size_t given = static_cast<std::size_t>(values.attr("size").cast<long long>());
  if (values.attr("ndim").cast<int>() > 1 || (given != 1 && given != n))
    throw py::value_error("place(): " + std::string(name) + " has " + std::to_string(given) +
                          " values for " + std::to_string(n) +
                          " particles (one per tag, or one for all)");
  const py::array_t<double> a = np.attr("broadcast_to")(values.attr("reshape")(-1), n);
  std::vector<double> out(n);
  for (std::size_t k = 0; k < n; ++k)
    out[k] = a.at(k);
  return out;
}

void place(PySimulation& self, const py::object& tags, const py::object& x, const py::object& y,
           const py::object& vx, const py::object& vy, const py::object& omega) {
  app::Simulation& sim = self.e->drive("place()");
  World& w = sim.world();
  ParticleStore& p = w.particles;
  const std::size_t n = p.size();
  // Where each tag is in the engine's current order.
  std::vector<std::size_t> index(n, n);
  for (std::size_t k = 0; k < n; ++k)
    index[p.tag[k]] = k;
  std::vector<std::size_t> rows;
  if (tags.is_none()) {
    rows = index; // every particle, in tag order
  } else {
    for (const py::handle t : py::module_::import("numpy").attr("atleast_1d")(tags)) {
      const long long tag = as_integer(t, "place(): a tag");
      if (tag < 0 || static_cast<std::size_t>(tag) >= n)
        throw py::value_error("place(): no particle of tag " + std::to_string(tag) +
                              " (tags are 0 .. " + std::to_string(n - 1) + ")");
      rows.push_back(index[static_cast<std::size_t>(tag)]);
    }
    std::vector<std::size_t> sorted = rows;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
      throw py::value_error("place(): a tag is given twice");
  }
  struct Given {
    const char* name;
    const py::object& values;
    Column<double>& column;
  };
  const Given given[] = {
      {"x", x, p.x}, {"y", y, p.y}, {"vx", vx, p.vx}, {"vy", vy, p.vy}, {"omega", omega, p.omega}};
  std::vector<std::pair<Column<double>*, std::vector<double>>> writes;
  for (const Given& g : given) {
    if (g.values.is_none())
      continue;
    std::vector<double> v = place_values(g.values, rows.size(), g.name);
    for (std::size_t k = 0; k < v.size(); ++k)
      if (!std::isfinite(v[k]))
        throw py::value_error(
            "place(): " + std::string(g.name) + " = " + std::string(py::repr(py::float_(v[k]))) +
            " for the particle of tag " + std::to_string(p.tag[rows[k]]) + " is not finite");
    writes.emplace_back(&g.column, std::move(v));
  }
  self.e->detach_all(); // arrays taken before keep the state before the placement
  for (auto& [column, v] : writes)
    for (std::size_t k = 0; k < v.size(); ++k)
      (*column)[rows[k]] = v[k];
  Busy busy(*self.e);
  py::gil_scoped_release release;
  sim.refresh();
}

void refresh(PySimulation& self) {
  app::Simulation& sim = self.e->drive("refresh()");
  self.e->detach_all();
  Busy busy(*self.e);
  py::gil_scoped_release release;
  sim.refresh();
}

struct System {
  std::shared_ptr<Engine> e;
  std::string name, reads, writes, note;
  bool rebuilds = false; ///< writes the pair list (may re-sort the particles)
};

std::string float_repr(double v) {
  return py::repr(py::float_(v));
}

} // namespace

// Defined in bind_results.cpp: the analysis reader's catalogue as a dict.
py::dict avalanches_of(const std::string& path, const std::string& part);

void bind_simulation(py::module_& m) {
  auto particles = bind_views<ParticleViews>(
      m, "Particles",
      "Numpy views (no copy) of the particle columns, in the engine's current order (a "
      "neighbor rebuild re-sorts the particles in cell order; `tag` is the stable identity "
      "and snapshot order). Valid until the next run(), refresh(), place() or neighbor "
      "rebuild: afterwards these attributes raise. An array taken from them follows the "
      "engine's column until then, and from then on keeps the values of that moment in memory "
      "of its own, read-only (never memory the engine freed). x, y, vx, vy and omega are "
      "writable (the next step integrates from the written state, with the forces of the last "
      "evaluation: sim.refresh() recomputes them, sim.place() writes by tag); every other "
      "column is read-only.",
      particle_columns(), [](const World& w) { return w.particles.size(); });
  particles.def("__repr__", [](const ParticleViews& v) {
    if (!v.valid())
      return "Particles(stale: taken at step " + std::to_string(v.step) +
             "; take sim.particles again)";
    const World& w = v.world();
    return "Particles(N=" + std::to_string(w.particles.size()) + ", step " +
           std::to_string(w.box.step) + ", columns " + std::to_string(particle_columns().size()) +
           ")";
  });
  auto contacts = bind_views<ContactViews>(
      m, "Contacts",
      "Numpy views (no copy) of the contact columns: one slot per listed pair within range + "
      "skin, a contact where overlap > 0. Read-only; valid until the next run(), refresh(), "
      "place() or neighbor rebuild, and arrays taken from them as for Particles.",
      contact_columns(), [](const World& w) { return w.contacts.size(); });
  contacts.def("__repr__", [](const ContactViews& v) {
    if (!v.valid())
      return "Contacts(stale: taken at step " + std::to_string(v.step) +
             "; take sim.contacts again)";
    const World& w = v.world();
    std::size_t touching = 0;
    for (const double o : w.contacts.overlap)
      touching += o > 0;
    return "Contacts(" + std::to_string(w.contacts.size()) + " slots, " + std::to_string(touching) +
           " touching, step " + std::to_string(w.box.step) + ")";
  });

  py::class_<Observables> obs(m, "Observables",
                              "The stress system's last values (2D stress in m/t0^2), a copy.");
  field(obs, "sxx: float", &Observables::sxx, "stress tensor xx (m/t0^2)");
  field(obs, "sxy: float", &Observables::sxy, "stress tensor xy (m/t0^2)");
  field(obs, "syx: float", &Observables::syx, "stress tensor yx (m/t0^2)");
  field(obs, "syy: float", &Observables::syy, "stress tensor yy (m/t0^2)");
  field(obs, "sigma: float", &Observables::sigma, "shear stress sigma = sigma_n + sigma_t");
  field(obs, "sigma_n: float", &Observables::sigma_n, "normal-force part of sigma");
  field(obs, "sigma_t: float", &Observables::sigma_t, "tangential-force part of sigma");
  field(obs, "pressure: float", &Observables::pressure, "pressure -(sxx + syy)/2 (m/t0^2)");
  field(obs, "contacts: int", &Observables::contacts, "touching pairs");
  field(obs, "sliding: int", &Observables::sliding, "touching pairs at the Coulomb cap");
  field(obs, "kinetic_energy: float", &Observables::kinetic_energy,
        "translational + rotational, peculiar (m d0^2/t0^2)");
  field(obs, "at_step: int", &Observables::at_step, "the step of this evaluation");
  obs.def("__repr__", [](const Observables& o) {
    return "Observables(at_step=" + std::to_string(o.at_step) + ", sigma=" + float_repr(o.sigma) +
           ", pressure=" + float_repr(o.pressure) + ", contacts=" + std::to_string(o.contacts) +
           ")";
  });

  py::class_<Box> box(m, "Box", "The box and its Lees-Edwards clock, a copy.");
  field(box, "length: float", &Box::length, "side L (d0)");
  field(box, "offset: float", &Box::offset, "Lees-Edwards offset (d0)");
  field(box, "strain: float", &Box::strain, "accumulated shear strain");
  field(box, "time: float", &Box::time, "time (t0)");
  field(box, "step: int", &Box::step, "steps taken");
  field(box, "shear_rate: float", &Box::shear_rate, "current shear rate (1/t0)");
  box.def("__repr__", [](const Box& b) {
    return "Box(length=" + float_repr(b.length) + ", strain=" + float_repr(b.strain) +
           ", step=" + std::to_string(b.step) + ")";
  });

  py::class_<System> system(m, "System",
                            "One system of the plan; calling it runs it once on the current "
                            "state, ignoring its cadence (output systems write to the run file).");
  property(
      system, "name: str", [](const System& s) { return s.name; }, "the plan's name for it");
  property(
      system, "reads: str", [](const System& s) { return s.reads; }, "what it reads");
  property(
      system, "writes: str", [](const System& s) { return s.writes; }, "what it writes");
  property(
      system, "note: str", [](const System& s) { return s.note; }, "its cadence or condition");
  def(
      system, "__call__(self) -> None",
      [](System& s) {
        app::Simulation& sim = s.e->drive("a system");
        if (s.rebuilds)
          s.e->detach_all(); // a rebuild may move every column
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
      },
      "Runs the system once on the current state. A system that reads the contacts refuses "
      "to run on a stale pair list (particles moved by hand): refresh() first.");
  system.def("__repr__", [](const System& s) {
    return "System(" + s.name + ", reads: " + s.reads + "; writes: " + s.writes + ")";
  });

  py::class_<PySimulation> c(m, "Simulation", R"(A run of a scene: packing, shear, run file.

Simulation(scene, *, threads=None, output=None, overwrite=False) packs the scene and readies
the shear exactly as `avalanche run` does, writing the run file at `output` (default the
scene's output.path; an existing file is refused unless overwrite=True). run() shears; the run
file ends as `avalanche run` would have written it, bit for bit, however the run is cut into
pieces. The GIL is released while the engine works; Ctrl-C stops a run between two steps,
writes a checkpoint and raises KeyboardInterrupt (run() continues it). close() (or the end of
a `with` block, or the object going away) checkpoints an unfinished run and closes the file.)");
  def_init(c,
           "__init__(self, scene: Scene, *, threads: int | None = None, output: str | "
           "os.PathLike[str] | None = None, overwrite: bool = False) -> None",
           py::init(&make),
           "Packs `scene` and readies the shear, writing the run file at `output` (default "
           "scene['output.path']); FileExistsError for an existing file unless overwrite=True, "
           "FileNotFoundError for a missing directory.",
           py::arg("scene"), py::kw_only(), py::arg("threads") = py::none(),
           py::arg("output") = py::none(), py::arg("overwrite") = false);
  def_static(c,
             "restart(path: str | os.PathLike[str], *, set: dict[str, Any] | None = None, "
             "threads: int | None = None) -> Simulation",
             &restart,
             "Continues a run file from its checkpoint, as `avalanche run --restart`; `set` may "
             "change shear.strain_end, shear.steps and the output cadences of wall time only.",
             py::arg("path"), py::kw_only(), py::arg("set") = py::none(),
             py::arg("threads") = py::none());
  def(c,
      "run(self, *, steps: int | None = None, strain: float | None = None, progress: bool = "
      "False, callback: Callable[[Simulation], object] | None = None, every: int = 1) -> "
      "dict[str, Any]",
      &run,
      "Shears `steps` more steps, or up to the first step at which the strain reaches `strain` "
      "(not below the current strain), or (neither) to the end of the run; never past the end, "
      "where the final snapshot is written and the file marked complete. progress=True prints "
      "the progress line to sys.stderr (its last line gives the returned speed). callback(sim) "
      "runs after every step that is a multiple of `every`, with the GIL: it may read the views "
      "and observables and write positions and velocities (checked for finite values as a "
      "run's start is), not drive the simulation; an exception it raises stops the run with a "
      "checkpoint and propagates. Returns steps, seconds, particle_steps_per_second, rebuilds, "
      "first_step, step, strain, finished.",
      py::kw_only(), py::arg("steps") = py::none(), py::arg("strain") = py::none(),
      py::arg("progress") = false, py::arg("callback") = py::none(), py::arg("every") = 1);
  property(c, "particles: Particles", &take_views<ParticleViews>,
           "Numpy views of the particle columns (see Particles).");
  property(c, "contacts: Contacts", &take_views<ContactViews>,
           "Numpy views of the contact columns (see Contacts).");
  property(
      c, "observables: Observables", [](PySimulation& s) { return s.e->get().world().obs; },
      "The observables of the last stress evaluation (a copy).");
  property(
      c, "box: Box", [](PySimulation& s) { return s.e->get().world().box; }, "The box (a copy).");
  property(
      c, "step: int", [](PySimulation& s) { return s.e->get().world().box.step; },
      "Steps sheared so far.");
  property(
      c, "strain: float", [](PySimulation& s) { return s.e->get().world().box.strain; },
      "The strain reached.");
  property(
      c, "end_step: int", [](PySimulation& s) { return s.e->get().end_step(); },
      "The step the run ends at (scene.total_steps).");
  property(
      c, "finished: bool", [](PySimulation& s) { return s.e->get().finished(); },
      "True once the end was reached and the run file completed.");
  property(
      c, "closed: bool", [](PySimulation& s) { return !s.e->sim || s.e->sim->closed(); },
      "True after close().");
  property(
      c, "threads: int", [](PySimulation& s) { return s.e->get().threads(); },
      "The engine's thread count for this simulation.");
  property(
      c, "scene: Scene", [](PySimulation& s) { return s.e->get().scene(); }, "The scene (a copy).");
  property(
      c, "path: str", [](PySimulation& s) { return s.e->get().scene().output.path; },
      "The run file.");
  property(
      c, "packing: dict[str, Any]",
      [](PySimulation& s) {
        app::Simulation& sim = s.e->get();
        py::dict out;
        out["steps"] = sim.packing().steps;
        out["seconds"] = sim.packing_seconds();
        out["max_overlap_ratio"] = sim.packing().max_overlap_ratio;
        out["final_overlap_ratio"] = sim.packing().final_overlap_ratio;
        return out;
      },
      "The packing: steps, seconds, max and final overlap / smaller diameter (zeros after a "
      "restart).");
  property(
      c, "systems: list[str]",
      [](PySimulation& s) {
        py::list out;
        for (const SystemEntry& e : s.e->get().plan().systems)
          out.append(e.name);
        return out;
      },
      "The names of the plan's systems, in step order.");
  def(
      c, "system(self, name: str) -> System",
      [](PySimulation& s, const std::string& name) {
        for (const SystemEntry& e : s.e->get().plan().systems)
          if (e.name == name)
            return System{s.e,
                          e.name,
                          describe(e.reads),
                          describe(e.writes),
                          e.note,
                          (e.writes & static_cast<std::uint32_t>(Data::pairs)) != 0};
        std::string names;
        for (const SystemEntry& e : s.e->get().plan().systems)
          names += (names.empty() ? "" : ", ") + e.name;
        throw py::value_error("no system '" + name + "' in this scene's plan (" + names + ")");
      },
      "One system of the plan, to call on the current state.", py::arg("name"));
  def(c,
      "place(self, tags: npt.ArrayLike | None = None, *, x: npt.ArrayLike | None = None, y: "
      "npt.ArrayLike | None = None, vx: npt.ArrayLike | None = None, vy: npt.ArrayLike | None = "
      "None, omega: npt.ArrayLike | None = None) -> None",
      &place,
      "Writes positions, velocities and spins by particle tag (`tags`, default every particle "
      "in tag order; each value an array of one entry per tag, or a scalar for all), then "
      "refresh(): the neighbor list, the forces and the observables of the placed state, and "
      "fresh views. Non-finite values are refused (ValueError naming the column and the tag).",
      py::arg("tags") = py::none(), py::kw_only(), py::arg("x") = py::none(),
      py::arg("y") = py::none(), py::arg("vx") = py::none(), py::arg("vy") = py::none(),
      py::arg("omega") = py::none());
  def(c, "refresh(self) -> None", &refresh,
      "After writing positions through the views: rebuilds the neighbor list (re-sorting the "
      "particles), evaluates the contact forces (without advancing the tangential histories) "
      "and the stress (sim.observables); views taken before are stale, take them again.");
  def(
      c, "plan(self) -> str", [](PySimulation& s) { return app::plan_text(s.e->get().scene()); },
      "The plan as `avalanche plan` prints it.");
  def(
      c, "avalanches(self, part: str = 'total') -> dict[str, Any]",
      [](PySimulation& s, const std::string& part) {
        app::Simulation& sim = s.e->drive("avalanches()");
        {
          Busy busy(*s.e);
          py::gil_scoped_release release;
          sim.flush();
        }
        return avalanches_of(sim.scene().output.path, part);
      },
      "The avalanches completed so far of sigma ('total'), sigma_n ('normal') or sigma_t "
      "('tangential'), read back from the run file (as RunFile.avalanches).",
      py::arg("part") = "total");
  def(
      c, "flush(self) -> None",
      [](PySimulation& s) {
        app::Simulation& sim = s.e->drive("flush()");
        Busy busy(*s.e);
        py::gil_scoped_release release;
        sim.flush();
      },
      "Writes completed events and buffered series rows to the run file.");
  def(c,
      "save(self, path: str | os.PathLike[str] | None = None, *, overwrite: bool = False) -> "
      "str",
      &save,
      "Writes a checkpoint of the current step into the run file, and with `path` copies the "
      "file there: Simulation.restart(path) continues from it, RunFile(path) reads it. Returns "
      "the path. A storage failure stops the run for good, as in run(): OSError says where "
      "the last good checkpoint is and how to continue.",
      py::arg("path") = py::none(), py::kw_only(), py::arg("overwrite") = false);
  def(
      c, "close(self) -> None",
      [](PySimulation& s) {
        if (s.e->in_callback)
          s.e->drive("close()"); // raises: not from a callback
        s.close();
      },
      "Checkpoints an unfinished run and closes the run file; the world stays readable "
      "through the arrays taken before.");
  def(
      c, "__enter__(self) -> Simulation", [](PySimulation& s) -> PySimulation& { return s; },
      "The simulation itself.");
  def(
      c, "__exit__(self, *args: object) -> bool",
      [](PySimulation& s, const py::args&) {
        s.close();
        return false;
      },
      "close(); exceptions propagate.");
  c.def("__repr__", [](PySimulation& s) {
    if (!s.e->sim || s.e->sim->closed())
      return std::string("Simulation(closed)");
    const app::Simulation& sim = *s.e->sim;
    return "Simulation(" + sim.scene().output.path +
           ", N=" + std::to_string(sim.world().particles.size()) + ", step " +
           std::to_string(sim.world().box.step) + "/" + std::to_string(sim.end_step()) + ")";
  });
}

} // namespace av::python
