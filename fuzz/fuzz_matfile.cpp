// libFuzzer target: MAT-file reader (libmatio reads from files, so the input goes through a
// private temporary file, removed after every input and at exit). Any input must read or
// throw flaps::Error.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "flaps/core/error.h"

#include "flaps/formats/matfile.h"

namespace {

const std::string& tempPath() {
  static const std::string path = [] {
    const char* dir = std::getenv("TMPDIR");
    std::string p = std::string(dir && *dir ? dir : "/tmp") + "/flaps_fuzz_matfile_" + std::to_string(getpid()) + ".mat";
    std::atexit([] { std::remove(tempPath().c_str()); });
    return p;
  }();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = tempPath();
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
  std::remove(path.c_str());
  return 0;
}
