// Typed access to command options (manual 10.1): every command reads its
// options through these functions so that errors have the same wording and
// always point at the offending value.
//
// Lists: "(i, j, k)", "(i to j)", "(i to j by k)" for integers, reals and
// strings ("(freq, x1 to x10 by 2)" -> freq x1 x3 x5 x7 x9;
// ("AEMHH,MASSID=AAA" to "AEMHH,MASSID=AEA" by 2) -> AAA ACA AEA). A single
// item without parentheses is a one-element list.
// Environment variables still present in a value's text (single-quoted, or
// undefined when the deck was read) are expanded when the value is used.
#pragma once

#include <complex>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "flaps/language/ast.h"

namespace flaps::lang {

// Use-time text of a value: remaining $VAR / ${VAR} replaced from the
// current environment (undefined variables stay as written).
std::string text(const Value& v);

// Numbers in every form of manual 2.4: 314, .314E+3, 31400.00D-2,
// (3.14+i6.28), (314D-2 + 0.628e+1i), j for i. nullopt if not a number.
std::optional<std::complex<double>> parseNumber(std::string_view s);

int64_t toInt(const Value& v);
double toReal(const Value& v);
std::complex<double> toComplex(const Value& v);
bool toBool(const Value& v);  // true/false/yes/no/on/off/1/0
std::vector<int64_t> toIntList(const Value& v);
std::vector<double> toRealList(const Value& v);
std::vector<std::string> toStringList(const Value& v);

// Describes an option a command knows, for checking and for "did you mean".
struct OptionInfo {
  std::string name;
  std::string help;  // one line, shown in errors and docs
};

// A view of one command's options that records which were used.
class OptionReader {
 public:
  OptionReader(const CommandCall& call, std::vector<OptionInfo> known);

  const CommandCall& call() const { return call_; }
  // The option with this keyword (Form::Keyword), marking it used; nullptr if absent.
  // A keyword given twice is an error unless `allowRepeat`.
  const Option* find(std::string_view keyword, bool allowRepeat = false);
  std::vector<const Option*> findAll(std::string_view keyword);
  bool has(std::string_view keyword) { return find(keyword) != nullptr; }

  std::string getString(std::string_view key, const std::string& dflt);
  std::optional<std::string> getString(std::string_view key);
  int64_t getInt(std::string_view key, int64_t dflt);
  double getReal(std::string_view key, double dflt);
  bool getFlag(std::string_view key);  // bare keyword => true; key=bool otherwise
  std::vector<int64_t> getIntList(std::string_view key);
  std::vector<double> getRealList(std::string_view key);
  std::vector<std::string> getStringList(std::string_view key);

  // Options not yet used, in order (for commands whose other options are
  // matrix ids, equations or parameter definitions).
  std::vector<const Option*> unused() const;
  void markUsed(const Option* opt);
  // Throws for the first unused option: "unknown option 'mas' for stab; did you mean 'mass'?"
  void rejectUnused() const;

 private:
  const CommandCall& call_;
  std::vector<OptionInfo> known_;
  std::vector<bool> used_;
};

// Error at a value or option, with the command's name in the message.
[[noreturn]] void fail(const Value& v, const std::string& message);
[[noreturn]] void fail(const Option& o, const std::string& message);

}  // namespace flaps::lang
