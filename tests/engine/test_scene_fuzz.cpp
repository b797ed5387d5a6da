// A seeded mutation fuzzer for the scene parser (issue 12). The shipped scenes and a few
// hand-written ones are mutated (bit flips, inserted and deleted bytes and lines, values and keys
// replaced by hostile tokens, truncation) a bounded number of times with a fixed seed, so every
// run tries the same inputs and a failure names the one that broke. Each mutant must either
// parse into a scene that validates, derives finite constants and a positive step count, or be
// refused with a SceneError whose one-line message names a key (of the key table, or one the
// input spelled) or a line of the file (tests/support/scene_check.hpp; tests/fuzz/fuzz_scene.cpp
// checks the same with libFuzzer). Anything else (another exception, a crash, a sanitizer report
// under the asan preset) fails.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "app/resources.hpp"
#include "engine/scene.hpp"
#include "support/scene_check.hpp"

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
      const std::string& other = test::scene_key_names()[pick(test::scene_key_names().size())];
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

/// The scene property (tests/support/scene_check.hpp), and for an accepted scene a meaningful
/// resource estimate and refusals that name their key too.
std::string try_scene(const std::string& text, const std::vector<std::string>& overrides) {
  std::optional<SceneConfig> accepted;
  if (std::string problem = test::scene_problem(text, overrides, &accepted); !problem.empty())
    return problem;
  if (!accepted)
    return ""; // refused, as it should be
  const SceneConfig& s = *accepted;
  const Derived d = derive(s);
  const app::ResourceEstimate r = app::estimate_resources(s, d);
  if (!(r.memory_bytes > 0) || !(r.disk_bytes() > 0) || std::isnan(r.memory_bytes + r.disk_bytes()))
    return "accepted with a meaningless resource estimate";
  app::MachineResources roomy;
  roomy.memory_bytes = roomy.disk_free_bytes = INFINITY;
  try {
    app::check_resources(s, d, roomy);
  } catch (const SceneError& e) {
    if (e.key() != "particles.n" || std::string(e.what()).find('\n') != std::string::npos)
      return std::string("resource refusal does not name particles.n on one line: ") + e.what();
  }
  return "";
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
      const std::string& key =
          test::scene_key_names()[static_cast<std::size_t>(k) % test::scene_key_names().size()];
      std::string ov = key + "=" + tokens[static_cast<std::size_t>(k) % tokens.size()];
      if (k % 3 == 0)
        ov = m.mutate(ov, {ov});
      const std::string failure = try_scene(base, {ov});
      if (!failure.empty())
        FAIL_CHECK("override ", k, ": ", failure, "\n  --set ", printable(ov));
    }
  }
}
