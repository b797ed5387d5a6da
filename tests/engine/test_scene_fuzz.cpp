// A seeded mutation fuzzer for the scene parser (issue 12). The shipped scenes and a few
// hand-written ones are mutated (bit flips, inserted and deleted bytes and lines, values and keys
// replaced by hostile tokens, truncation) a bounded number of times with a fixed seed, so every
// run tries the same inputs and a failure names the one that broke. Each mutant must either
// parse into a scene that validates, derives finite constants and a positive step count, or be
// refused with a SceneError whose one-line message names a key (of the key table, or one the
// input spelled) or a line of the file. Anything else (another exception, a crash, a sanitizer
// report under the asan preset) fails.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "app/resources.hpp"
#include "engine/scene.hpp"

using namespace av;

namespace {

std::vector<std::string> seed_scenes() {
  std::vector<std::string> seeds;
  for (const char* name : {"quick.toml", "frictionless.toml", "paper.toml"}) {
    std::ifstream in(std::filesystem::path(AVALANCHE_SOURCE_DIR) / "scenes" / name);
    REQUIRE_MESSAGE(in, "scenes/", name);
    std::stringstream ss;
    ss << in.rdbuf();
    seeds.push_back(ss.str());
  }
  seeds.push_back(to_toml(SceneConfig{})); // every key, as the run file stores it
  seeds.push_back("[particles]\nn = 64\n[contact]\nmu = 0\n[shear]\nstrain_step = 1e-4\n"
                  "steps = 10\n[output]\npath = \"a b/c.h5\"\n");
  seeds.push_back("[particles]\nn = 128 # disks\n[contact]\nk_n = 2.0\neta_n = 0.0\n"
                  "[shear]\nstrain_step = 0\nsteps = 5\ntransient_strain_step = 1e-3\n");
  return seeds;
}

const std::vector<std::string> tokens = {"0",
                                         "-1",
                                         "1e308",
                                         "1e-308",
                                         "nan",
                                         "inf",
                                         "-inf",
                                         "+inf",
                                         "-0.0",
                                         "9223372036854775807",
                                         "-9223372036854775808",
                                         "18446744073709551616",
                                         "4000000000",
                                         "0x10",
                                         "0o17",
                                         "0b101",
                                         "1_000",
                                         "3.",
                                         ".5",
                                         "+1",
                                         "1e5",
                                         "1e-300",
                                         "true",
                                         "false",
                                         "\"str\"",
                                         "''",
                                         "'''x'''",
                                         "\"\\u00e9\"",
                                         "\"\\x\"",
                                         "[1, 2]",
                                         "[]",
                                         "{a = 1}",
                                         "{}",
                                         "1979-05-27",
                                         "07:32:00",
                                         "\"\"",
                                         "[[x]]",
                                         "[x.y]",
                                         "a.b.c = 1",
                                         "=",
                                         "\"\\\"",
                                         "#",
                                         "\t",
                                         std::string(300, '['),
                                         std::string(70000, 'x'),
                                         "\xff\xfe",
                                         std::string(1, '\0')};

const std::vector<std::string> all_keys = [] {
  std::vector<std::string> k;
  for (const auto& [key, value] : scene_values(SceneConfig{}))
    k.push_back(std::string(key.section) + "." + key.key);
  return k;
}();

std::set<std::string> sections() {
  std::set<std::string> s;
  for (const auto& [key, value] : scene_values(SceneConfig{}))
    s.insert(key.section);
  return s;
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::string line;
  std::istringstream in(text);
  while (std::getline(in, line))
    lines.push_back(line);
  return lines;
}

std::string join_lines(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines)
    s += l + "\n";
  return s;
}

class Mutator {
public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  std::string mutate(std::string text, const std::vector<std::string>& seeds) {
    const int rounds = 1 + pick(4);
    for (int r = 0; r < rounds; ++r)
      text = once(std::move(text), seeds);
    return text;
  }

private:
  std::mt19937_64 rng_;
  std::size_t pick(std::size_t n) {
    return n == 0 ? 0 : std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_);
  }

  std::string once(std::string t, const std::vector<std::string>& seeds) {
    auto lines = split_lines(t);
    switch (pick(11)) {
    case 0: // flip a bit
      if (!t.empty())
        t[pick(t.size())] ^= static_cast<char>(1u << pick(8));
      return t;
    case 1: { // insert a structural character
      static const std::string chars = "[]=\"'#.\n{},\\\0\x7f+-_ \t";
      t.insert(t.begin() + static_cast<std::ptrdiff_t>(pick(t.size() + 1)),
               chars[pick(chars.size())]);
      return t;
    }
    case 2: { // delete a span
      if (t.empty())
        return t;
      const std::size_t at = pick(t.size());
      return t.erase(at, 1 + pick(16));
    }
    case 3: // duplicate a line
      if (!lines.empty()) {
        const std::size_t k = pick(lines.size());
        lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(k), lines[k]);
      }
      return join_lines(lines);
    case 4: // delete a line
      if (!lines.empty())
        lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(pick(lines.size())));
      return join_lines(lines);
    case 5: // replace a value by a hostile token
    case 6: {
      if (lines.empty())
        return t;
      std::string& l = lines[pick(lines.size())];
      const auto eq = l.find('=');
      l = (eq == std::string::npos ? l + " = " : l.substr(0, eq + 1) + " ") +
          tokens[pick(tokens.size())];
      return join_lines(lines);
    }
    case 7: { // rename a key: another known key, or garbage
      if (lines.empty())
        return t;
      std::string& l = lines[pick(lines.size())];
      const auto eq = l.find('=');
      if (eq == std::string::npos)
        return join_lines(lines);
      const std::string& other = all_keys[pick(all_keys.size())];
      const std::string name = pick(2) ? other.substr(other.find('.') + 1) : other;
      l = name + " " + l.substr(eq);
      return join_lines(lines);
    }
    case 8: // swap two lines
      if (lines.size() > 1)
        std::swap(lines[pick(lines.size())], lines[pick(lines.size())]);
      return join_lines(lines);
    case 9: { // splice a line of another seed
      const auto other = split_lines(seeds[pick(seeds.size())]);
      if (!other.empty())
        lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(pick(lines.size() + 1)),
                     other[pick(other.size())]);
      return join_lines(lines);
    }
    default: // truncate
      return t.substr(0, pick(t.size() + 1));
    }
  }
};

bool contains(const std::string& hay, const std::string& needle) {
  return !needle.empty() && hay.find(needle) != std::string::npos;
}

/// Why a rejection does not name a key or a line, or "" if it does.
std::string unnamed(const SceneError& e, const std::string& input, const std::string& source) {
  const std::string msg = e.what(), key = e.key();
  if (msg.empty() || msg.find('\n') != std::string::npos)
    return "not one line";
  if (std::find(all_keys.begin(), all_keys.end(), key) != all_keys.end())
    return "";
  static const std::set<std::string> known = sections();
  if (known.count(key))
    return "";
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

/// Checks one mutant; returns a failure description or "".
std::string try_scene(const std::string& text, const std::vector<std::string>& overrides) {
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
    const app::ResourceEstimate r = app::estimate_resources(s, d);
    if (!(r.memory_bytes > 0) || !(r.disk_bytes() > 0) ||
        std::isnan(r.memory_bytes + r.disk_bytes()))
      return "accepted with a meaningless resource estimate";
    app::MachineResources roomy;
    roomy.memory_bytes = roomy.disk_free_bytes = INFINITY;
    try {
      app::check_resources(s, d, roomy);
    } catch (const SceneError& e) {
      if (const std::string why = unnamed(e, input, source); !why.empty())
        return "resource refusal " + why + ": " + e.what();
    }
    return "";
  } catch (const SceneError& e) {
    const std::string why = unnamed(e, input, source);
    return why.empty() ? "" : "rejection " + why + ": " + e.what();
  } catch (const std::exception& e) {
    return std::string("threw something else than SceneError: ") + e.what();
  }
}

std::string printable(const std::string& s) {
  std::string out;
  for (unsigned char c : s.substr(0, 400))
    out += c == '\n'             ? std::string("\\n")
           : (c < 32 || c > 126) ? "\\x" + std::to_string(c)
                                 : std::string(1, static_cast<char>(c));
  return out;
}

} // namespace

TEST_SUITE("fuzz") {
  TEST_CASE("scene parser fuzz: mutated scene files are parsed or refused naming a key or a line") {
    const auto seeds = seed_scenes();
    Mutator m(20240612);
    constexpr int mutants = 6000;
    int accepted = 0, refused = 0;
    for (int k = 0; k < mutants; ++k) {
      const std::string text = m.mutate(seeds[static_cast<std::size_t>(k) % seeds.size()], seeds);
      const std::string failure = try_scene(text, {});
      if (!failure.empty())
        FAIL_CHECK("mutant ", k, ": ", failure, "\n  input: ", printable(text));
      // Count what happened (a fuzzer that only ever produced refusals would test little).
      try {
        parse_scene(text, {}, "fuzz.toml");
        ++accepted;
      } catch (const std::exception&) {
        ++refused;
      }
    }
    MESSAGE(mutants, " mutants: ", accepted, " accepted, ", refused, " refused");
    CHECK(accepted > mutants / 20);
    CHECK(refused > mutants / 4);
  }

  TEST_CASE("scene parser fuzz: mutated --set overrides are applied or refused naming the key") {
    const std::string base = seed_scenes()[0];
    Mutator m(7);
    for (int k = 0; k < 2000; ++k) {
      const std::string& key = all_keys[static_cast<std::size_t>(k) % all_keys.size()];
      std::string ov = key + "=" + tokens[static_cast<std::size_t>(k) % tokens.size()];
      if (k % 3 == 0)
        ov = m.mutate(ov, {ov});
      const std::string failure = try_scene(base, {ov});
      if (!failure.empty())
        FAIL_CHECK("override ", k, ": ", failure, "\n  --set ", printable(ov));
    }
  }
}
