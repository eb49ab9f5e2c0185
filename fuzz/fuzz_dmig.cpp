// libFuzzer target: DMIG reader. Any input must read or throw flaps::Error.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "flaps/core/error.h"

#include "flaps/formats/dmig.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  flaps::formats::ReadLimits lim;
  lim.maxDimension = 1 << 16;
  lim.maxDenseEntries = 1 << 16;
  try {
    flaps::formats::readDmigText(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.dmig", lim);
  } catch (const flaps::Error&) {
  }
  return 0;
}
