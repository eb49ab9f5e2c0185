// libFuzzer target for savefiles. Any byte string must either decode or
// throw flaps::Error; anything else (a crash, an ASan report, another
// exception, an allocation far beyond the input's size) is a bug.
//
// Random bytes almost never carry a valid CRC, so whole-file mode alone would
// test little beyond the framing. Inputs whose first byte has the high bit set
// therefore go straight to one kind's payload reader (chosen by the low bits),
// which is what a checksum-valid but malicious record would reach.
#include <cstddef>
#include <cstdint>
#include <string>

#include "flaps/database/savefile.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const char* kinds[] = {"matrix", "sparse", "intarray", "nodes",
                                "freedoms", "coordsys", "subset", "matrix"};
  try {
    if (size > 0 && (data[0] & 0x80)) {
      const auto* reader = flaps::db::findKindReader(kinds[data[0] & 7]);
      if (!reader) __builtin_trap();  // built-in kinds are always registered
      flaps::xdr::Reader in(data + 1, size - 1, "fuzz payload");
      auto obj = (*reader)(in);
      (void)obj->describe();
      flaps::xdr::Writer w;
      obj->write(w);
      return 0;
    }
    auto entries = flaps::db::readSavefileData(data, size, "fuzz.sf");
    for (const auto& e : entries) {
      (void)e.object->describe();
      flaps::xdr::Writer w;
      e.object->write(w);
    }
  } catch (const flaps::Error&) {
  }
  return 0;
}
