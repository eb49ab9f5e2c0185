// libFuzzer target: Universal-file reader. Any input must read or throw flaps::Error.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "flaps/core/error.h"

#include "flaps/formats/universal.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    flaps::formats::readUniversalText(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.unv");
  } catch (const flaps::Error&) {
  }
  return 0;
}
