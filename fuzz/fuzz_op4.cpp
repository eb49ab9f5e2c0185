// libFuzzer target: OUTPUT4 reader (text and binary). Any input must read or throw flaps::Error.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "flaps/core/error.h"

#include "flaps/formats/op4.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  flaps::formats::ReadLimits lim;
  lim.maxDimension = 1 << 16;
  lim.maxDenseEntries = 1 << 16;
  try {
    flaps::formats::readOp4Bytes(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.op4", lim);
  } catch (const flaps::Error&) {
  }
  return 0;
}
