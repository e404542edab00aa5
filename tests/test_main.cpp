// SPDX-License-Identifier: MIT
// Test main: floating-point traps on, so that a NaN or a division by zero in library code fails the test
// where it happens instead of flowing silently into results.
#define CATCH_CONFIG_RUNNER
#include <H5Cpp.h>
#include <cfenv>
#include <cstdlib>

#include <catch2/catch.hpp>

int main(int argc, char* argv[]) {
  // HDF5 probes floating-point types when it starts; let it do that before the traps are armed.
  H5open();
  H5::Exception::dontPrint();
  if (!std::getenv("GRAINFLOW_NO_FPE")) feenableexcept(FE_INVALID | FE_DIVBYZERO);
  return Catch::Session().run(argc, argv);
}
