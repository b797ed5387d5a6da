#pragma once
/// \file export_xyz.hpp
/// Extended XYZ export of run snapshots (read by OVITO and ASE).

#include <ostream>
#include <string>
#include <vector>

#include "engine/run_reader.hpp"

namespace av::analysis {

/// Writes one extended-XYZ frame. The cell is the Lees-Edwards parallelogram
/// a = (L, 0, 0), b = (offset, L, 0), c = (0, 0, 1), which generates exactly the Lees-Edwards
/// images (x + i L + j offset, y + j L); pbc="T T F". Positions are shifted by +L/2 from the
/// run's [-L/2, L/2)^2 into [0, L)^2 because extxyz has no cell origin (ASE puts it at 0); z = 0.
/// `species_names` maps species 0 and 1 to the species column (chemical symbols by default so
/// that ASE accepts them).
void write_xyz_frame(std::ostream& os, const Snapshot& s,
                     const std::vector<std::string>& species_names = {"H", "He"});

/// Writes the selected snapshots of a run (all if `indices` is empty) to `out_path`; returns the
/// number of frames written. Throws std::runtime_error if the run has no snapshots.
std::size_t export_xyz(const std::string& run_path, const std::string& out_path,
                       const std::vector<std::size_t>& indices,
                       const std::vector<std::string>& species_names = {"H", "He"});

} // namespace av::analysis
