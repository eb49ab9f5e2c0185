// libFuzzer target: MAT-file reader (libmatio reads from files, so the input goes through a
// private temporary file). Any input must read or throw flaps::Error.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "flaps/core/error.h"

#include "flaps/formats/matfile.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/flaps_fuzz_matfile_" + std::to_string(getpid()) + ".mat";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  flaps::formats::ReadLimits lim;
  lim.maxDimension = 1 << 16;
  lim.maxDenseEntries = 1 << 16;
  try {
    flaps::formats::readMatFile(path, lim);
  } catch (const flaps::Error&) {
  }
  return 0;
}
