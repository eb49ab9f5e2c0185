// Environment-variable expansion in deck text (manual 2.1.1, 10.3, 10.14;
// decisions.md "Control program"; the full rules are in docs/language.md).
//
// Two moments matter. When the deck is READ, references in bare words and
// double quotes are replaced by the variables defined at that moment; a
// variable that is not defined then is left in place. When an option is USED
// (options.h text()), every reference still present is replaced from the
// environment of that moment. Single-quoted text is only ever expanded at use.
//
// Escapes: `$$` is a literal dollar at any time. `\$` in bare words and double
// quotes is the here-document escape of the shell: the backslash is dropped and
// the reference is read as if the shell had passed it through, which is what
// the manual's Lnv example (10.14) requires. `\$` in single quotes stays a
// literal dollar.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace flaps::lang {

// Looks a variable up; nullopt when it is undefined.
using EnvLookup = std::function<std::optional<std::string>(const std::string&)>;

// The process environment (getenv).
std::optional<std::string> processEnv(const std::string& name);

struct ExpandRules {
  // Undefined variables: false = leave "$NAME" in place, true = replace by "".
  bool undefinedToEmpty = false;
  // The variable being assigned in an env="NAME=..." option: a reference to
  // it that expands to nothing also removes one adjacent ':' so that
  // "PATH=${PATH}:/x" with PATH unset gives "/x", not ":/x".
  std::string assigned;
  // Read-time pass: `\$` drops its backslash and `$$` is kept for use time.
  // Use-time pass (false): `$$` and `\$` become a literal '$'.
  bool readTime = false;
};

// Replaces $NAME and ${NAME} (NAME = letter or '_' then letters, digits, '_').
// Throws flaps::Error (without location) for an unterminated "${".
std::string expandVariables(std::string_view text, const EnvLookup& env,
                            const ExpandRules& rules);

// Use-time expansion from the process environment (what text() does).
std::string expandAtUse(std::string_view text);

// For env="NAME=value" options: the NAME when the text has that shape, else "".
std::string assignedName(std::string_view text);

}  // namespace flaps::lang
