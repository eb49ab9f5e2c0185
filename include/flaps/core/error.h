// Errors that reach the user.
//
// Every message a user sees names where the fault is: the deck, line and column
// (with the line quoted and the column marked), or a file and record. Commands
// throw flaps::Error; the interpreter decides whether to stop (batch) or carry
// on (interactive). C++ source locations never appear unless FLAPS_DEBUG is set.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace flaps {

// A place in user input: a deck (or any text file) and a 1-based line and column.
struct SourceLoc {
  std::string file;      // deck name, data-file path, or "<stdin>"
  int line = 0;          // 1-based; 0 when unknown
  int column = 0;        // 1-based; 0 when unknown
  std::string lineText;  // the text of that line, quoted in messages
  std::string record;    // for binary files: "record 12", "byte 4096" ...

  bool known() const { return !file.empty(); }
};

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  Error(const std::string& message, SourceLoc where)
      : std::runtime_error(message), where_(std::move(where)) {}

  const SourceLoc& where() const { return where_; }
  // Attach a location if none is set yet (inner code may know less than outer code).
  Error& at(const SourceLoc& where) {
    if (!where_.known()) where_ = where;
    return *this;
  }
  // The full text: "deck.ax:12:7: error: message", the quoted line and a caret.
  std::string formatted() const;

 private:
  SourceLoc where_;
};

// Formats a location-bearing message (also used for warnings).
std::string formatMessage(const std::string& severity, const std::string& message,
                          const SourceLoc& where);

// Nearest name for "did you mean" suggestions (Damerau-Levenshtein distance);
// empty when nothing is close enough to be a plausible misspelling.
std::string nearestName(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace flaps
