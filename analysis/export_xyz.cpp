#include "analysis/export_xyz.hpp"

#include <fstream>
#include <iomanip>
#include <stdexcept>

namespace av::analysis {

void write_xyz_frame(std::ostream& os, const Snapshot& s, const std::vector<std::string>& names) {
  const double l = s.box_length;
  os << s.x.size() << "\n";
  os << std::setprecision(17);
  os << "Lattice=\"" << l << " 0 0 " << s.box_offset << " " << l << " 0 0 0 1\""
     << " Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:omega:R:1"
     << " Time=" << s.time << " strain=" << s.strain << " step=" << s.step << " pbc=\"T T F\"\n";
  os << std::setprecision(10);
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const auto sp = static_cast<std::size_t>(s.species[i]);
    const std::string& name = sp < names.size() ? names[sp] : names.back();
    os << name << ' ' << s.x[i] + 0.5 * l << ' ' << s.y[i] + 0.5 * l << " 0 " << s.vx[i] << ' '
       << s.vy[i] << " 0 " << s.radius[i] << ' ' << s.omega[i] << '\n';
  }
}

std::size_t export_xyz(const std::string& run_path, const std::string& out_path,
                       const std::vector<std::size_t>& indices,
                       const std::vector<std::string>& names) {
  if (names.empty())
    throw std::runtime_error("export: no species names");
  const Run run = read_run(run_path);
  if (run.snapshots.empty())
    throw std::runtime_error("'" + run_path + "' has no /snapshots");
  std::vector<std::size_t> pick = indices;
  if (pick.empty())
    for (std::size_t i = 0; i < run.snapshots.size(); ++i)
      pick.push_back(i);
  std::ofstream out(out_path);
  if (!out)
    throw std::runtime_error("cannot write '" + out_path + "'");
  h5::Handle f = h5::open_file(run_path);
  for (std::size_t i : pick) {
    if (i >= run.snapshots.size())
      throw std::runtime_error("snapshot " + std::to_string(i) + " out of range (the run has " +
                               std::to_string(run.snapshots.size()) + ")");
    Snapshot s = read_snapshot(f.get(), run.snapshots[i]);
    if (s.box_length <= 0)
      s.box_length = run.box_length;
    write_xyz_frame(out, s, names);
  }
  if (!out)
    throw std::runtime_error("error writing '" + out_path + "'");
  return pick.size();
}

} // namespace av::analysis
