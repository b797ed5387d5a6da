#include "app/run_failure.hpp"

#include <cstdio>
#include <string>

#include "engine/checkpoint.hpp"
#include "engine/run_reader.hpp"

namespace av::app {
namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// What the closed run file at `path` holds, read back as a restart would read it.
std::string what_is_kept(const std::string& path, Frontend front) {
  try {
    h5::Handle f = h5::open_file(path);
    read_header(f.get());
    std::string series;
    if (h5::exists(f.get(), "/series/strain")) {
      const auto strain = h5::read_dataset<double>(f.get(), "/series/strain");
      if (!strain.empty())
        series = " /series up to strain " + number(strain.back()) + " and";
    }
    const std::string group = usable_checkpoint(f.get());
    if (group.empty())
      return path + " keeps" + series + " no checkpoint yet: the run must start again (" +
             start_again_hint(front) + ")";
    verify_checkpoint(f.get(), group);
    h5::Handle g = h5::open_group(f.get(), group);
    return path + " keeps" + series + " a verified checkpoint at step " +
           std::to_string(h5::read_attr_int(g.get(), "box.step")) + " (strain " +
           number(h5::read_attr_double(g.get(), "box.strain")) + ", /" + group +
           "): make room, then continue with: " + restart_hint(front, path);
  } catch (const std::exception& x) {
    return path + " does not read back (" + x.what() + ")";
  }
}

} // namespace

std::string restart_hint(Frontend f, const std::string& path) {
  if (f == Frontend::python) {
    std::string quoted = "'";
    for (const char c : path)
      quoted += c == '\'' || c == '\\' ? std::string("\\") + c : std::string(1, c);
    return "avalanche.Simulation.restart(" + quoted + "')";
  }
  return "avalanche run --restart " + path;
}

std::string start_again_hint(Frontend f) {
  return f == Frontend::python ? "avalanche.Simulation(..., overwrite=True)"
                               : "avalanche run ... --overwrite";
}

DiscardOnFailedStart::~DiscardOnFailedStart() {
  if (std::uncaught_exceptions() > exceptions_ && !file_.has_data())
    file_.discard();
}

void stop_on_io_error(RunFile& out, const h5::IoError& e, std::int64_t step, Frontend f) {
  const std::string path = out.path();
  const std::string stopped =
      std::string(e.what()) + "; the run stopped at step " + std::to_string(step);
  if (!out.has_data()) {
    out.discard();
    throw h5::IoError(stopped + " before any data was written, and " + path + " was removed",
                      e.error_number());
  }
  if (out.damaged()) {
    // A write failed after its space was reserved: HDF5 may have written part of the burst,
    // and the file may not reopen. Nothing more is attempted on it.
    const std::int64_t at = out.last_checkpoint_step();
    throw h5::IoError(stopped + "; a write to " + path + " failed half-way, so it may be damaged" +
                          (at >= 0 ? "; if it reopens, its last checkpoint is at step " +
                                         std::to_string(at) +
                                         " (continue with: " + restart_hint(f, path) + ")"
                                   : std::string()),
                      e.error_number());
  }
  out.try_mark_failed("I/O error at step " + std::to_string(step) + ": " + e.what());
  try {
    out.close();
  } catch (const std::exception&) {
    // Reported below by reading the file back.
  }
  throw h5::IoError(stopped + "; " + what_is_kept(path, f), e.error_number());
}

} // namespace av::app
