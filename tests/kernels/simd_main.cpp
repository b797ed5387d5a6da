// The SIMD test's main: `test_simd --isa=NAME [doctest options]` exits with 77 (ctest's
// SKIP_RETURN_CODE) when this CPU cannot run the instruction set NAME, so that a check that
// cannot run is reported as skipped instead of passing with nothing checked; otherwise it runs
// doctest with the other options. Without --isa it is a plain doctest main.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include "kernels/dispatch.hpp"

int main(int argc, char** argv) {
  std::vector<char*> rest;
  for (int k = 0; k < argc; ++k) {
    const std::string a = argv[k];
    if (a.rfind("--isa=", 0) != 0) {
      rest.push_back(argv[k]);
      continue;
    }
    const std::string isa = a.substr(6);
    const auto have = av::kern::runnable_isas();
    if (std::find(have.begin(), have.end(), isa) == have.end()) {
      std::cout << "skipped: this CPU cannot run " << isa << "\n";
      return 77;
    }
  }
  doctest::Context ctx(static_cast<int>(rest.size()), rest.data());
  return ctx.run();
}
