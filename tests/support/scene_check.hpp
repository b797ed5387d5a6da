#pragma once
// The property the scene-parser fuzzers check (tests/engine/test_scene_fuzz.cpp, seeded under
// ctest; tests/fuzz/fuzz_scene.cpp, libFuzzer): a scene text (and --set overrides) is either
// parsed into a scene that validates, derives finite constants and a positive step count, or
// refused by a SceneError whose one-line message names a key of the table, a key or section the
// input spelled, or a line of the file. Needs engine/scene only.
#include <algorithm>
#include <cmath>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "engine/scene.hpp"

namespace av::test {

/// Every `section.key` of the scene table.
inline const std::vector<std::string>& scene_key_names() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const auto& [key, value] : scene_values(SceneConfig{}))
      k.push_back(std::string(key.section) + "." + key.key);
    return k;
  }();
  return keys;
}

inline bool contains(const std::string& hay, const std::string& needle) {
  return !needle.empty() && hay.find(needle) != std::string::npos;
}

/// Why a rejection does not name a key or a line, or "" if it does.
inline std::string unnamed(const SceneError& e, const std::string& input,
                           const std::string& source) {
  const std::string msg = e.what(), key = e.key();
  if (msg.empty() || msg.find('\n') != std::string::npos)
    return "not one line";
  const auto& keys = scene_key_names();
  if (std::find(keys.begin(), keys.end(), key) != keys.end())
    return "";
  for (const std::string& k : keys)
    if (k.substr(0, k.find('.')) == key)
      return ""; // a section
  if (key == source)
    return contains(msg, "(line ") ? "" : "names the file but no line";
  if (key == "--set ''") // an empty override
    return "";
  // An unknown key or section the input spelled (it, or its last component, is in the input).
  const std::string last = key.substr(key.rfind('.') == std::string::npos ? 0 : key.rfind('.') + 1);
  return contains(input, key) || contains(input, last)
             ? ""
             : "names '" + key + "', which is neither a key nor in the input";
}

/// "" if `text` with `overrides` is parsed into a sane scene (stored in `accepted`) or refused
/// naming a key or a line; otherwise what is wrong.
inline std::string scene_problem(const std::string& text, const std::vector<std::string>& overrides,
                                 std::optional<SceneConfig>* accepted = nullptr) {
  const std::string source = "fuzz.toml";
  std::string input = text;
  for (const auto& o : overrides)
    input += "\n" + o;
  try {
    const SceneConfig s = parse_scene(text, overrides, source);
    const Derived d = derive(s);
    for (double v : {d.k_n, d.eta_n, d.k_t, d.eta_t, d.d_small, d.d_large, d.box_length})
      if (!std::isfinite(v))
        return "accepted with a non-finite derived constant";
    if (total_steps(s) <= 0)
      return "accepted with total_steps " + std::to_string(total_steps(s));
    if (accepted)
      *accepted = s;
    return "";
  } catch (const SceneError& e) {
    const std::string why = unnamed(e, input, source);
    return why.empty() ? "" : "rejection " + why + ": " + e.what();
  } catch (const std::exception& e) {
    return std::string("threw something else than SceneError: ") + e.what();
  }
}

} // namespace av::test
