// The deck parser (manual chapter 2, sections 10.1-10.3; decisions.md
// "Control program").
//
// A deck is a control program followed by data blocks. The control program
// is a sequence of statements of a small C-like language whose most common
// statement is a command call `name { options }`. Parsing is a single
// recursive-descent pass over the characters, because the two sub-languages
// tokenise differently: inside a command's braces, whitespace and commas only
// separate options and almost any character may be part of a value, while the
// statement language has ordinary C tokens.
//
// Read-time environment expansion (expand.h) is done here on bare words and
// double-quoted text; what remains is expanded when an option is used.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "flaps/core/error.h"
#include "flaps/language/ast.h"

namespace flaps::lang {

struct Expr;
struct Stmt;
using ExprPtr = std::unique_ptr<Expr>;
using StmtPtr = std::unique_ptr<Stmt>;

enum class TypeName { Bool, Int, Real, String, VecReal, VecInt, VecString };
std::string typeNameText(TypeName t);

struct Expr {
  enum class Kind {
    Int, Real, String, Bool,  // literals
    Var,                      // name
    Unary,                    // op args[0]   (! - + ++ --, prefix)
    Postfix,                  // args[0] op   (++ --)
    Binary,                   // args[0] op args[1]
    Assign,                   // args[0] op args[1]  (= += -= *= /=)
    Call,                     // name(args)
    Method,                   // args[0].name(args[1..])
    Index,                    // args[0][args[1]]
    Command,                  // a command used as a boolean expression
    InitList,                 // { a, b, c } in a declaration
  };
  Kind kind;
  std::string name;  // Var, Call, Method; operator text for Unary/Binary/Assign/Postfix
  int64_t intValue = 0;
  double realValue = 0;
  std::string stringValue;
  bool boolValue = false;
  std::vector<ExprPtr> args;
  std::unique_ptr<CommandCall> command;
  SourceLoc loc;
};

struct Declarator {
  std::string name;
  ExprPtr init;  // may be null
  SourceLoc loc;
};

struct Stmt {
  enum class Kind { Command, Expr, Decl, If, While, For, Block, Exit, Cout, Shell, Empty };
  Kind kind;
  SourceLoc loc;
  std::unique_ptr<CommandCall> command;  // Command
  ExprPtr expr;                          // Expr, Exit (code), If/While/For (condition)
  TypeName type = TypeName::Int;         // Decl
  std::vector<Declarator> decls;         // Decl
  std::vector<StmtPtr> body;             // Block; If: body[0]=then, body[1]=else (optional)
                                         // While: body[0]; For: body[0]=init, body[1]=body
  ExprPtr step;                          // For
  std::vector<ExprPtr> items;            // Cout (null item = endl)
  std::string shell;                     // Shell: the command line after '!'
};

struct DataBlock {
  std::string name;
  std::string content;  // the lines between "name {{" and "}}", each ending in '\n'
  SourceLoc loc;
};

struct Deck {
  std::string file;
  std::vector<StmtPtr> statements;
  std::vector<DataBlock> blocks;
  bool sawEnd = false;  // the control program finished with `end` (or `quit`)
};

// Thrown when the text ends inside an open construct (a brace, bracket,
// parenthesis or quote); the interactive prompt then reads another line.
class IncompleteInput : public Error {
 public:
  using Error::Error;
};

// Parses a whole deck. Throws Error (with file, line, column, the quoted
// line and a caret) for malformed input; IncompleteInput for unclosed constructs.
Deck parseDeck(std::string_view text, const std::string& file);

// Options of one command written as text, e.g. "id=pk, mode=2" (tests, tools).
std::vector<Option> parseOptions(std::string_view text, const std::string& file = "<options>");

}  // namespace flaps::lang
