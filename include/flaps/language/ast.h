// The parsed form of a control program (manual chapter 2, sections 10.1-10.3).
//
// A deck is a sequence of statements. The most common statement is a command
// call `name { options }`; options are `keyword = value`, bare keywords, or
// special forms (parameter definitions `name(desc)[min:max]<conv> = eqn`,
// element options `[i,j] = eqn`). Keywords and values may carry
// option-options in braces (section 10.2): `AEKHH{col=(33,34 to 40)}`.
//
// Values are kept as the text the user wrote (outer quotes removed, read-time
// environment expansion done). Commands interpret them through the typed
// accessors in flaps/language/options.h, which report errors at the value's
// location. Expressions (alge equations, parameter equations) are parsed by the
// library that owns their grammar, starting from Value::text and Value::loc.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "flaps/core/error.h"

namespace flaps::lang {

enum class Quote { None, Single, Double };

struct Option;

struct Value {
  // The text as written, with outer quotes removed. Bare words have
  // surrounding whitespace stripped; whitespace inside is kept as written
  // (e.g. "freq2(Second Mode Freq) [0:10]"), so each grammar can decide.
  // Trailing option-options are NOT part of `text`: see `options`.
  std::string text;
  Quote quote = Quote::None;
  // Option-options in braces directly after the value: `2{freq2[0:10]}`.
  std::vector<Option> options;
  bool hasOptions = false;  // true for `x{}` (empty braces are meaningful: 10.15.4)
  SourceLoc loc;            // where the value starts
};

struct Option {
  enum class Form {
    Keyword,     // keyword or keyword=value
    Element,     // [i,j] = equation (key.text holds "i,j")
    Parameter,   // parameter definition: name(desc)[min:max]<conv> [= equation]
  };
  Form form = Form::Keyword;
  // The keyword (or quoted matrix id used as a key, or the element/parameter
  // head). key.options holds option-options written after the keyword.
  Value key;
  std::optional<Value> value;  // absent for bare keywords
  // The whole option text as written ("name(desc)[0:10]<HZPRS>=0.02"), used by
  // parsers that take the option as a unit (parameter definitions).
  std::string rawText;
  SourceLoc loc;
};

// `name { options }`; also a command used as an expression in a statement.
struct CommandCall {
  std::string name;
  std::vector<Option> options;
  SourceLoc loc;  // the command name
  // The text between the braces as written (comments removed), echoed in the
  // header that runWithBanner prints (10.16.4 example).
  std::string optionsText;
};

}  // namespace flaps::lang
