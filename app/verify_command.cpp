#include "app/verify_command.hpp"

#include <algorithm>
#include <filesystem>
#include <ostream>

#include "engine/checkpoint.hpp"
#include "engine/h5.hpp"
#include "engine/run_reader.hpp"
#include "engine/scene.hpp"

namespace av::app {
namespace {

using nlohmann::json;

std::string message_of(const std::exception& e) {
  return e.what();
}

// ---- datasets ----------------------------------------------------------------------------

void check_datasets(hid_t file, FileReport& r) {
  for (const std::string& path : h5::dataset_paths(file)) {
    DatasetCheck d;
    d.path = path;
    try {
      const h5::DatasetInfo info = h5::dataset_info(file, path);
      d.length = info.length;
      d.compressed = info.compressed;
      // Checkpoint datasets written before the Fletcher32 filter carry their own CRC-32,
      // which the checkpoint check below verifies.
      h5::Handle ds = h5::open_dataset(file, path);
      d.checksum = info.checksum || h5::has_attr(ds.get(), "crc32");
      h5::read_through(file, path);
    } catch (const std::exception& e) {
      d.error = message_of(e);
    }
    r.datasets.push_back(std::move(d));
  }
}

const DatasetCheck* find(const FileReport& r, const std::string& path) {
  for (const DatasetCheck& d : r.datasets)
    if (d.path == path)
      return &d;
  return nullptr;
}

bool readable(const FileReport& r, const std::string& path) {
  const DatasetCheck* d = find(r, path);
  return d && d->error.empty();
}

// ---- continuity --------------------------------------------------------------------------

// /series: sampled at every step divisible by output.series_every from step 0 on (a restart
// cuts the series back to its checkpoint and samples again from there), all columns alike.
void check_series(hid_t file, const RunHeader& h, FileReport& r) {
  if (!h5::exists(file, "/series/step") || !readable(r, "/series/step"))
    return;
  const std::size_t rows = h5::dataset_length(file, "/series/step");
  for (const DatasetCheck& d : r.datasets)
    if (d.path.starts_with("/series/") && d.length != rows)
      r.continuity.push_back(d.path + " holds " + std::to_string(d.length) +
                             " rows, /series/step " + std::to_string(rows));
  const auto every_it = h.attrs.find("output.series_every");
  const std::int64_t every =
      every_it != h.attrs.end() && std::holds_alternative<std::int64_t>(every_it->second)
          ? std::get<std::int64_t>(every_it->second)
          : 0;
  if (every <= 0)
    return;
  const std::vector<std::int64_t> step = h5::read_dataset<std::int64_t>(file, "/series/step");
  for (std::size_t k = 0; k < step.size(); ++k) {
    const std::int64_t want = static_cast<std::int64_t>(k) * every;
    if (step[k] == want)
      continue;
    const std::string after = k == 0 ? "the start" : "step " + std::to_string(step[k - 1]);
    if (step[k] > want)
      r.continuity.push_back("/series: a gap, step " + std::to_string(step[k]) + " follows " +
                             after + " (row " + std::to_string(k) + ", every " +
                             std::to_string(every) + " steps)");
    else
      r.continuity.push_back("/series: a repeat, step " + std::to_string(step[k]) + " follows " +
                             after + " (row " + std::to_string(k) + ")");
    return; // one is enough: everything after it is shifted
  }
}

// A catalogue: its columns as long as its `count`, events in order and apart (an event starts
// at least one step after the previous one ended; a repeat across a restart would not).
void check_catalog(hid_t file, const std::string& group, FileReport& r) {
  if (!h5::exists(file, group))
    return;
  h5::Handle g = h5::open_group(file, group);
  const std::int64_t count = h5::attr_int(g.get(), "count").value_or(-1);
  const double strain_step = h5::attr_double(g.get(), "strain_step").value_or(0.0);
  for (const char* column : {"start_strain", "size", "duration", "max_drop_rate", "interval"}) {
    const std::string path = group + "/" + column;
    const DatasetCheck* d = find(r, path);
    if (!d)
      r.continuity.push_back(path + " is missing");
    else if (count >= 0 && static_cast<std::int64_t>(d->length) != count)
      r.continuity.push_back(path + " holds " + std::to_string(d->length) +
                             " events, the catalogue's count is " + std::to_string(count));
  }
  if (!readable(r, group + "/start_strain") || !readable(r, group + "/duration"))
    return;
  const auto start = h5::read_dataset<double>(file, group + "/start_strain");
  const auto duration = h5::read_dataset<double>(file, group + "/duration");
  const std::size_t n = std::min(start.size(), duration.size());
  for (std::size_t k = 1; k < n; ++k) {
    if (start[k] >= start[k - 1] + duration[k - 1] + 0.5 * strain_step)
      continue;
    r.continuity.push_back(group + ": event " + std::to_string(k) + " starts at strain " +
                           std::to_string(start[k]) + ", before event " + std::to_string(k - 1) +
                           " ended (" + std::to_string(start[k - 1] + duration[k - 1]) +
                           "): a repeat");
    return;
  }
}

// ---- checkpoint --------------------------------------------------------------------------

bool same(const SceneValue& scene, const AttrValue& stored) {
  return std::visit(
      [&](const auto& v) {
        using V = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<V, bool>)
          return std::holds_alternative<std::int64_t>(stored) &&
                 std::get<std::int64_t>(stored) == (v ? 1 : 0);
        else
          return std::holds_alternative<V>(stored) && std::get<V>(stored) == v;
      },
      scene);
}

// What `avalanche run --restart` checks before it changes anything, without changing anything.
void check_checkpoint(hid_t file, const RunHeader& h, FileReport& r) {
  CheckpointCheck& c = r.checkpoint;
  c.group = usable_checkpoint(file);
  if (c.group.empty()) {
    c.problem = "no complete checkpoint";
    return;
  }
  c.present = true;
  h5::Handle g = h5::open_group(file, c.group);
  c.step = h5::attr_int(g.get(), "box.step").value_or(-1);
  c.strain = h5::attr_double(g.get(), "box.strain").value_or(0.0);
  c.format_version = h5::attr_int(g.get(), "format_version").value_or(0);
  try {
    verify_checkpoint(file, c.group); // format version, CRC-32 of every dataset and attribute set
  } catch (const h5::IoError& e) {
    c.damaged = true;
    c.problem = message_of(e);
    return;
  } catch (const std::exception& e) {
    c.problem = message_of(e);
    return;
  }
  try {
    const SceneConfig scene = parse_scene(h.scene_toml, {}, r.path + " (scene_toml)");
    const auto defaults = scene_values(SceneConfig{});
    const auto values = scene_values(scene);
    for (std::size_t k = 0; k < values.size(); ++k) {
      const auto& [key, value] = values[k];
      const std::string name = std::string(key.section) + "." + key.key;
      const auto it = h.attrs.find(name);
      // A key added after the file was written is absent from its header; its scene_toml (read
      // with today's table) then holds the default, which is what the run ran with.
      if (it == h.attrs.end() && value == defaults[k].second)
        continue;
      if (it == h.attrs.end() || !same(value, it->second)) {
        c.problem = "scene key " + name + " of the header differs from its scene_toml";
        return;
      }
    }
  } catch (const std::exception& e) {
    c.problem = message_of(e);
    return;
  }
  // The data the checkpoint says the file held when it was taken: a restart keeps it.
  auto need = [&](const std::string& what, const std::string& path, const char* attr) {
    const std::int64_t want = h5::attr_int(g.get(), attr).value_or(0);
    if (want == 0 || !c.problem.empty())
      return;
    const std::int64_t have =
        h5::exists(file, path) ? static_cast<std::int64_t>(h5::dataset_length(file, path)) : 0;
    if (have < want)
      c.problem = what + " holds " + std::to_string(have) + " of the " + std::to_string(want) +
                  " rows the checkpoint at step " + std::to_string(c.step) + " continues from";
  };
  need("/series", "/series/step", "file.series_rows");
  for (const char* o : observable_groups)
    need(std::string("/avalanches/") + o, std::string("/avalanches/") + o + "/size",
         (std::string("file.avalanches_") + o).c_str());
  const std::int64_t snapshots = h5::attr_int(g.get(), "file.snapshots").value_or(0);
  for (std::int64_t k = 0; k < snapshots && c.problem.empty(); ++k)
    if (!h5::exists(file, "/snapshots/" + std::to_string(k)))
      c.problem = "snapshot " + std::to_string(k) + " the checkpoint counts is missing";
  c.restartable = c.problem.empty();
}

std::string plural(std::size_t n, const char* what) {
  return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

} // namespace

std::size_t FileReport::damaged() const {
  return static_cast<std::size_t>(std::count_if(datasets.begin(), datasets.end(),
                                                [](const auto& d) { return !d.error.empty(); }));
}

std::size_t FileReport::unchecked() const {
  return static_cast<std::size_t>(
      std::count_if(datasets.begin(), datasets.end(),
                    [](const auto& d) { return d.error.empty() && !d.checksum && d.length > 0; }));
}

bool FileReport::sound() const {
  return opened && damaged() == 0 && !checkpoint.damaged && continuity.empty() &&
         (complete || checkpoint.restartable);
}

FileReport verify_file(const std::string& path) {
  FileReport r;
  r.path = path;
  try {
    if (!std::filesystem::exists(path))
      throw std::runtime_error(path + ": no such file");
    h5::Handle f = h5::open_file(path);
    const RunHeader h = read_header(f.get());
    r.opened = true;
    r.format_version = h5::attr_int(f.get(), "format_version").value_or(0);
    r.engine_version = h5::attr_string(f.get(), "engine_version").value_or("");
    r.complete = h.complete;
    r.failure = h.failure;
    r.restarts = h.restarts;
    check_datasets(f.get(), r);
    check_series(f.get(), h, r);
    for (const char* o : observable_groups)
      check_catalog(f.get(), std::string("/avalanches/") + o, r);
    check_checkpoint(f.get(), h, r);
    if (const std::size_t n = r.unchecked())
      r.lacks.push_back("Fletcher32 checksums on " + plural(n, "dataset") + " of " +
                        std::to_string(r.datasets.size()) + " (written before run-file format 2)");
  } catch (const std::exception& e) {
    if (!r.opened)
      r.open_error = message_of(e);
    else
      r.continuity.push_back(message_of(e));
  }
  return r;
}

std::string verdict_line(const FileReport& r) {
  if (!r.opened)
    return r.path + ": UNREADABLE: " + r.open_error;
  std::string state = r.complete ? "complete" : "incomplete";
  if (!r.failure.empty())
    state += " (failed: " + r.failure + ")";
  std::string ck =
      r.checkpoint.present
          ? "checkpoint at step " + std::to_string(r.checkpoint.step) +
                (r.checkpoint.restartable ? " restarts"
                                          : " does not restart: " + r.checkpoint.problem)
          : "no checkpoint";
  std::string data = plural(r.datasets.size(), "dataset") + " read";
  if (const std::size_t n = r.unchecked())
    data += ", " + std::to_string(n) + " without checksums";
  std::string line;
  if (r.sound()) {
    line = r.path + ": sound: " + state + ", " + ck + ", " + data;
  } else {
    std::vector<std::string> why;
    for (const DatasetCheck& d : r.datasets)
      if (!d.error.empty())
        why.push_back(d.error);
    why.insert(why.end(), r.continuity.begin(), r.continuity.end());
    if (!r.complete && !r.checkpoint.restartable)
      why.push_back("incomplete and " + ck);
    const bool damaged = r.damaged() > 0 || r.checkpoint.damaged;
    line = r.path + (damaged ? ": DAMAGED: " : ": NOT SOUND: ");
    for (std::size_t k = 0; k < why.size(); ++k)
      line += (k ? "; " : "") + why[k];
    line += " [" + state + ", " + ck + ", " + data + "]";
  }
  for (const std::string& l : r.lacks)
    line += "; lacks " + l;
  return line;
}

json to_json(const FileReport& r) {
  json j{{"path", r.path}, {"sound", r.sound()}, {"opened", r.opened}};
  if (!r.opened) {
    j["error"] = r.open_error;
    return j;
  }
  j["format_version"] = r.format_version;
  j["engine_version"] = r.engine_version;
  j["complete"] = r.complete;
  j["failure"] = r.failure;
  j["restarts"] = r.restarts;
  const CheckpointCheck& c = r.checkpoint;
  j["checkpoint"] = {{"present", c.present},
                     {"group", c.group},
                     {"step", c.step},
                     {"strain", c.strain},
                     {"format_version", c.format_version},
                     {"restartable", c.restartable},
                     {"problem", c.problem}};
  json ds = json::array();
  for (const DatasetCheck& d : r.datasets)
    ds.push_back({{"path", d.path},
                  {"length", d.length},
                  {"checksum", d.checksum},
                  {"compressed", d.compressed},
                  {"ok", d.error.empty()},
                  {"error", d.error}});
  j["datasets"] = ds;
  j["damaged"] = r.damaged();
  j["unchecked"] = r.unchecked();
  j["continuity"] = r.continuity;
  j["continuous"] = r.continuity.empty();
  j["lacks"] = r.lacks;
  return j;
}

int run_verify(const std::vector<std::string>& files, bool as_json, std::ostream& out) {
  bool all_sound = true, any_damaged = false;
  json doc{{"files", json::array()}};
  for (const std::string& path : files) {
    const FileReport r = verify_file(path);
    all_sound = all_sound && r.sound();
    any_damaged = any_damaged || r.damaged() > 0 || r.checkpoint.damaged;
    if (as_json)
      doc["files"].push_back(to_json(r));
    else
      out << verdict_line(r) << "\n";
  }
  if (as_json) {
    doc["sound"] = all_sound;
    out << doc.dump(2) << "\n";
  }
  return all_sound ? 0 : any_damaged ? 4 : 1;
}

} // namespace av::app
