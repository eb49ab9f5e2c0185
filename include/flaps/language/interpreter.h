// The interpreter of the control program (decisions.md "Control program").
//
// Statements are executed directly from the tree parser.h builds. The
// interpreter knows nothing about particular commands: the driver passes
// hooks that run a command and list the known names, so this library stays
// below flaps_commands. Values are dynamically checked against the declared
// C-like types (bool, int, Real, string and vectors of Real, int, string).
#pragma once

#include <any>
#include <functional>
#include <iosfwd>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "flaps/language/parser.h"

namespace flaps::lang {

using RtValue = std::variant<bool, int64_t, double, std::string, std::vector<double>,
                             std::vector<int64_t>, std::vector<std::string>>;
std::string describe(const RtValue& v);  // for messages and cout

// A deck called exit(n).
struct ExitRequest {
  int code = 0;
};

// What a built-in function receives.
struct FunctionCall {
  std::string name;
  std::vector<RtValue> args;
  SourceLoc loc;
  std::ostream* out = nullptr;  // the job's standard output
  // The host's state; when apex runs the deck it holds a flaps::commands::Context*.
  std::any host;
  // Typed argument access with errors at the call site.
  double real(size_t i) const;
  int64_t integer(size_t i) const;
  std::string string(size_t i) const;
  std::vector<double> realVector(size_t i) const;
  void arity(size_t n) const;  // throws unless exactly n arguments
};
using Function = std::function<RtValue(const FunctionCall&)>;

// Functions a deck can call: the math functions of manual 5.4.4 and any that
// other libraries add (stab adds checkTarget and targetValues). Adding a name
// that exists replaces it, so a real implementation supersedes a placeholder.
class FunctionRegistry {
 public:
  static FunctionRegistry& instance();
  void add(const std::string& name, Function f);
  const Function* find(const std::string& name) const;
  std::vector<std::string> names() const;

 private:
  FunctionRegistry();
  std::map<std::string, Function> functions_;
};

class Interpreter {
 public:
  struct Hooks {
    // Runs a command; throws flaps::Error when it fails.
    std::function<void(const CommandCall&)> runCommand;
    // Known command names (for checks before running and for suggestions).
    std::function<std::vector<std::string>()> commandNames;
    // Runs a `!` shell line; returns its exit status. Its standard output
    // belongs where cout statements go (currentOut), which the host arranges.
    std::function<int(const std::string&)> shell;
    std::ostream* out = nullptr;  // cout
    // Where cout statements and function output go now, when a command can
    // move it during the run (output{out=}, 10.3); `out` when not set.
    std::function<std::ostream*()> currentOut;
    std::ostream* err = nullptr;  // failures of commands used as expressions
    std::any host;
    // Statements executed before the run is stopped as a runaway loop.
    long long maxSteps = 2'000'000'000LL;
  };

  explicit Interpreter(Hooks hooks);

  // Throws Error before running anything when the deck names an unknown
  // command (with a suggestion).
  void checkCommands(const Deck& deck) const;
  // Runs the statements; a failing command statement throws (Error with the
  // command named), exit(n) throws ExitRequest. Variables persist across
  // calls (the interactive prompt runs one chunk at a time).
  void run(const Deck& deck);

  // Variables declared at the outermost level (tests).
  const RtValue* variable(const std::string& name) const;

 private:
  struct Var {
    TypeName type;
    RtValue value;
  };
  std::ostream* outStream() const;
  Hooks hooks_;
  std::vector<std::map<std::string, Var>> scopes_;
  int depth_ = 0;
  long long steps_ = 0;

  void exec(const Stmt& s);
  RtValue eval(const Expr& e);
  Var* lookup(const std::string& name);
  RtValue assign(const Expr& target, RtValue v, const SourceLoc& loc);
  bool runCommandExpr(const CommandCall& call);
  void runCommandStmt(const CommandCall& call);
  RtValue callFunction(const Expr& e);
  RtValue method(const Expr& e);
  void checkCommandsIn(const Stmt& s, const std::vector<std::string>& names) const;
  void checkCommandsIn(const Expr& e, const std::vector<std::string>& names) const;
  void checkName(const CommandCall& c, const std::vector<std::string>& names) const;
};

// Converts to the declared type (int<-Real truncates toward zero, bool<-number
// is "not zero"); throws Error at `loc` when the kinds do not mix.
RtValue convertTo(TypeName t, const RtValue& v, const SourceLoc& loc);
bool truthy(const RtValue& v, const SourceLoc& loc);

}  // namespace flaps::lang
