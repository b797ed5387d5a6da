// The scheduler derives dependencies from declared reads and writes.
#include <vector>

#include <doctest/doctest.h>

#include "engine/schedule.hpp"

using namespace av;

TEST_CASE("dependencies follow the read/write declarations") {
  std::vector<int> log;
  auto entry = [&](const char* name, std::uint32_t r, std::uint32_t w, int id) {
    return SystemEntry{name, r, w, [&log, id](World&) { log.push_back(id); }, {}, ""};
  };
  using D = Data;
  std::vector<SystemEntry> v;
  v.push_back(entry("drift", static_cast<std::uint32_t>(D::velocities),
                    static_cast<std::uint32_t>(D::positions), 0));
  v.push_back(entry("forces", static_cast<std::uint32_t>(D::positions),
                    static_cast<std::uint32_t>(D::forces), 1));
  v.push_back(entry("kick", static_cast<std::uint32_t>(D::forces),
                    static_cast<std::uint32_t>(D::velocities), 2));
  v.push_back(entry("stress", static_cast<std::uint32_t>(D::forces),
                    static_cast<std::uint32_t>(D::observables), 3));
  Schedule s(std::move(v));
  const auto& deps = s.dependencies();
  CHECK(deps[0].empty());
  CHECK(deps[1] == std::vector<std::size_t>{0});    // reads what drift writes
  CHECK(deps[2] == std::vector<std::size_t>{0, 1}); // writes what drift reads
  CHECK(deps[3] == std::vector<std::size_t>{1});    // independent of kick
  World w;
  s.run_step_sequential(w);
  CHECK(log == std::vector<int>{0, 1, 2, 3});
  log.clear();
  s.run_step(w);
  REQUIRE(log.size() == 4);
  CHECK(log[0] == 0);
  CHECK(log[1] == 1);
}

TEST_CASE("a system runs only when its condition holds") {
  int runs = 0;
  std::vector<SystemEntry> v;
  // Its condition reads the clock, so it declares box as read and runs before the clock.
  v.push_back({"every_third", static_cast<std::uint32_t>(Data::box),
               static_cast<std::uint32_t>(Data::observables), [&runs](World&) { ++runs; },
               [](const World& w) { return w.box.step % 3 == 0; }, ""});
  v.push_back(
      {"clock", 0, static_cast<std::uint32_t>(Data::box), [](World& w) { ++w.box.step; }, {}, ""});
  Schedule s(std::move(v));
  World w;
  for (int k = 0; k < 9; ++k)
    s.run_step(w);
  CHECK(runs == 3);
}

TEST_CASE("describe names the bits of a mask in bit order") {
  // The names table is checked against the bits at compile time (engine/schedule.cpp); this pins
  // how a mask reads: the first and the last bit, one between, none.
  CHECK(describe(Data::events | Data::positions) == "positions, events");
  CHECK(describe(static_cast<std::uint32_t>(Data::static_props)) == "static_props");
  CHECK(describe(0) == "-");
}
