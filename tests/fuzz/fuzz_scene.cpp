// libFuzzer harness of the scene parser (issue 12): the same property as the seeded mutation test
// under ctest (tests/support/scene_check.hpp), coverage-guided. Built with clang only:
//   cmake --preset fuzz && cmake --build --preset fuzz
//   build/fuzz/tests/fuzz_scene -max_total_time=60 -dict=tests/fuzz/scene.dict CORPUS scenes
// A failure prints what is wrong and aborts, so libFuzzer saves the input.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "support/scene_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string problem = av::test::scene_problem(text, {});
  if (!problem.empty()) {
    std::fprintf(stderr, "scene property violated: %s\n", problem.c_str());
    std::abort();
  }
  return 0;
}
