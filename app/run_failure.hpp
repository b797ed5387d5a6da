#pragma once
/// \file
/// What a run leaves when it fails: nothing, if it fails before its first data burst; otherwise
/// the run file as of its last flush, `complete = 0`, and a message that says what it holds and
/// how to continue.
#include <cstdint>
#include <exception>
#include <string>

#include "engine/h5.hpp"
#include "engine/run_file.hpp"

namespace av::app {

/// Who drives the run, so that a message saying how to go on is spelled in its words:
/// `avalanche run --restart RUN.h5` for the command line, `Simulation.restart('RUN.h5')` for
/// the Python module.
enum class Frontend { cli, python };

/// How to continue run file `path` from its checkpoint, in the words of `f`.
std::string restart_hint(Frontend f, const std::string& path);
/// How to start a run again over an existing file, in the words of `f`.
std::string start_again_hint(Frontend f);

/// Removes the run file when the scope it guards is left by an exception before the file
/// holds any data (a failed start: packing, planning, a full disk at the first burst).
class DiscardOnFailedStart {
public:
  explicit DiscardOnFailedStart(RunFile& file)
      : file_(file), exceptions_(std::uncaught_exceptions()) {}
  ~DiscardOnFailedStart();
  DiscardOnFailedStart(const DiscardOnFailedStart&) = delete;
  DiscardOnFailedStart& operator=(const DiscardOnFailedStart&) = delete;

private:
  RunFile& file_;
  int exceptions_;
};

/// A storage failure stopped the run at `step`: records `failure` in the file if the disk still
/// takes it, closes the file, checks what it holds (the checkpoint is read back and its
/// checksums verified) and throws h5::IoError with one line that says so: where the last good
/// checkpoint is and how to continue (in the words of `f`), or that nothing was written (the
/// file is then removed).
[[noreturn]] void stop_on_io_error(RunFile& out, const h5::IoError& e, std::int64_t step,
                                   Frontend f = Frontend::cli);

} // namespace av::app
