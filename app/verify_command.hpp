#pragma once
/// \file
/// `avalanche verify RUN.h5...`: what a campaign needs to know about each run file before it
/// analyses or continues it. For every file: whether the run is complete; its last good
/// checkpoint and whether a restart would take it (the checkpoint's CRC-32s and format version,
/// the scene keys of the header against its scene_toml, the data the checkpoint says the file
/// holds); every dataset read through, chunk by chunk, with its Fletcher32 checksum verified by
/// HDF5 (datasets written before the checksums are listed as unchecked); /series and the
/// avalanche catalogues continuous in steps (no gap, no repeat across restarts). One verdict
/// line per file, or one JSON document with everything.
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace av::app {

struct DatasetCheck {
  std::string path;
  std::size_t length = 0;
  bool checksum = false;   ///< carries a Fletcher32 checksum
  bool compressed = false; ///< shuffle + deflate
  std::string error;       ///< why it cannot be read ("" when it reads)
};

struct CheckpointCheck {
  bool present = false;
  std::string group; ///< "checkpoint", or "checkpoint_new" after a kill mid-swap
  std::int64_t step = -1;
  double strain = 0;
  std::int64_t format_version = 0;
  bool restartable = false;
  bool damaged = false; ///< refused because a CRC-32 does not match
  std::string problem;  ///< why a restart would refuse it ("" when it would not)
};

struct FileReport {
  std::string path;
  bool opened = false;             ///< an HDF5 run file (its format attribute says so)
  std::string open_error;          ///< why not
  std::int64_t format_version = 0; ///< the run file's (root attribute)
  std::string engine_version;
  bool complete = false;
  std::string failure;
  std::int64_t restarts = 0;
  CheckpointCheck checkpoint;
  std::vector<DatasetCheck> datasets;
  std::vector<std::string> continuity; ///< gaps, repeats, unequal columns; empty when continuous
  std::vector<std::string> lacks;      ///< what an older file does not carry (checksums)

  std::size_t damaged() const;
  std::size_t unchecked() const;
  /// Every dataset reads (the checkpoint's pass their CRC-32s), the series and catalogues are
  /// continuous, and the file is either complete or restartable from its checkpoint.
  bool sound() const;
};

/// Checks one file; never throws (what goes wrong is in the report).
FileReport verify_file(const std::string& path);

/// "RUN.h5: sound: complete, checkpoint at step 3000 restarts, 96 datasets checked" or
/// "RUN.h5: DAMAGED: /series/sigma (damaged data ...)".
std::string verdict_line(const FileReport& r);
nlohmann::json to_json(const FileReport& r);

/// `avalanche verify`: writes a verdict line per file (or, with `json`, one JSON document) to
/// `out`; returns the exit status: 0 if every file is sound, 4 if data in one is damaged (a
/// checksum does not match, a chunk does not read), 1 otherwise (not a run file, a gap or a
/// repeat, incomplete without a checkpoint that restarts).
int run_verify(const std::vector<std::string>& files, bool json, std::ostream& out);

} // namespace av::app
