// libFuzzer target for the deck parser and the statement interpreter: any
// input must end in a parsed deck or a flaps::Error, never a crash or a hang.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "flaps/language/interpreter.h"
#include "flaps/language/options.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  try {
    flaps::lang::Deck deck = flaps::lang::parseDeck(text, "fuzz.ax");
    flaps::lang::Interpreter::Hooks hooks;
    // Commands only exercise the typed accessors; nothing touches the system.
    hooks.runCommand = [](const flaps::lang::CommandCall& c) {
      for (const auto& o : c.options)
        if (o.value) {
          try {
            (void)flaps::lang::toRealList(*o.value);
          } catch (const flaps::Error&) {
          }
          try {
            (void)flaps::lang::toStringList(*o.value);
          } catch (const flaps::Error&) {
          }
        }
    };
    hooks.shell = [](const std::string&) { return 0; };
    hooks.maxSteps = 20000;
    static std::ostringstream sink;
    sink.str("");
    hooks.out = &sink;
    hooks.err = &sink;
    flaps::lang::Interpreter interp(hooks);
    interp.run(deck);
  } catch (const flaps::Error&) {
  } catch (const flaps::lang::ExitRequest&) {
  }
  return 0;
}
