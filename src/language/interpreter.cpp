#include "flaps/language/interpreter.h"
#include "flaps/parameters/constants.h"

#include <cmath>
#include <iomanip>
#include <iostream>
#include <ostream>
#include <sstream>

namespace flaps::lang {

namespace {

enum : size_t { kBool, kInt, kReal, kString, kVecReal, kVecInt, kVecString };

std::string kindName(const RtValue& v) {
  static const char* names[] = {"bool", "int", "Real", "string", "vector<Real>", "vector<int>", "vector<string>"};
  return names[v.index()];
}

std::string realText(double x) {
  std::ostringstream o;
  o << std::setprecision(10) << x;
  return o.str();
}

bool isNumber(const RtValue& v) { return v.index() == kInt || v.index() == kReal || v.index() == kBool; }

double asReal(const RtValue& v, const SourceLoc& loc, const std::string& what) {
  switch (v.index()) {
    case kBool: return std::get<bool>(v) ? 1 : 0;
    case kInt: return static_cast<double>(std::get<int64_t>(v));
    case kReal: return std::get<double>(v);
  }
  throw Error(what + ": expected a number, found a " + kindName(v), loc);
}

int64_t asInt(const RtValue& v, const SourceLoc& loc, const std::string& what) {
  switch (v.index()) {
    case kBool: return std::get<bool>(v) ? 1 : 0;
    case kInt: return std::get<int64_t>(v);
    case kReal: {
      double x = std::get<double>(v);
      if (!std::isfinite(x) || std::fabs(x) > 9e18) throw Error(what + ": " + realText(x) + " is not a valid integer", loc);
      return static_cast<int64_t>(x);
    }
  }
  throw Error(what + ": expected an integer, found a " + kindName(v), loc);
}

// 2.5: constants for conversions; also usable in statements.
const std::map<std::string, double>& constants() {
  static const std::map<std::string, double> c = [] {
    std::map<std::string, double> m;
    for (const auto& k : parameters::constants()) m[k.name] = k.value;
    return m;
  }();
  return c;
}

}  // namespace

std::string describe(const RtValue& v) {
  switch (v.index()) {
    case kBool: return std::get<bool>(v) ? "true" : "false";
    case kInt: return std::to_string(std::get<int64_t>(v));
    case kReal: return realText(std::get<double>(v));
    case kString: return std::get<std::string>(v);
    case kVecReal: {
      std::string s = "(";
      for (double x : std::get<std::vector<double>>(v)) s += (s.size() > 1 ? ", " : "") + realText(x);
      return s + ")";
    }
    case kVecInt: {
      std::string s = "(";
      for (int64_t x : std::get<std::vector<int64_t>>(v)) s += (s.size() > 1 ? ", " : "") + std::to_string(x);
      return s + ")";
    }
    default: {
      std::string s = "(";
      for (const auto& x : std::get<std::vector<std::string>>(v)) s += (s.size() > 1 ? ", " : "") + x;
      return s + ")";
    }
  }
}

bool truthy(const RtValue& v, const SourceLoc& loc) {
  switch (v.index()) {
    case kBool: return std::get<bool>(v);
    case kInt: return std::get<int64_t>(v) != 0;
    case kReal: return std::get<double>(v) != 0;
  }
  throw Error("a " + kindName(v) + " cannot be used as a condition", loc);
}

RtValue convertTo(TypeName t, const RtValue& v, const SourceLoc& loc) {
  auto mismatch = [&]() -> RtValue {
    throw Error("cannot assign a " + kindName(v) + " to a " + typeNameText(t), loc);
  };
  switch (t) {
    case TypeName::Bool: return isNumber(v) ? RtValue(truthy(v, loc)) : mismatch();
    case TypeName::Int: return isNumber(v) ? RtValue(asInt(v, loc, "assignment")) : mismatch();
    case TypeName::Real: return isNumber(v) ? RtValue(asReal(v, loc, "assignment")) : mismatch();
    case TypeName::String: return v.index() == kString ? v : mismatch();
    case TypeName::VecReal:
      if (v.index() == kVecReal) return v;
      if (v.index() == kVecInt) {
        std::vector<double> r;
        for (int64_t x : std::get<std::vector<int64_t>>(v)) r.push_back(static_cast<double>(x));
        return r;
      }
      return mismatch();
    case TypeName::VecInt: return v.index() == kVecInt ? v : mismatch();
    case TypeName::VecString: return v.index() == kVecString ? v : mismatch();
  }
  return mismatch();
}

// ------------------------------------------------------------ functions

double FunctionCall::real(size_t i) const { return asReal(args.at(i), loc, name + " argument " + std::to_string(i + 1)); }
int64_t FunctionCall::integer(size_t i) const { return asInt(args.at(i), loc, name + " argument " + std::to_string(i + 1)); }
std::string FunctionCall::string(size_t i) const {
  if (args.at(i).index() != kString)
    throw Error(name + " argument " + std::to_string(i + 1) + ": expected a string, found a " + kindName(args[i]), loc);
  return std::get<std::string>(args[i]);
}
std::vector<double> FunctionCall::realVector(size_t i) const {
  const RtValue& v = args.at(i);
  if (v.index() == kVecReal) return std::get<std::vector<double>>(v);
  if (v.index() == kVecInt) return std::get<std::vector<double>>(convertTo(TypeName::VecReal, v, loc));
  if (isNumber(v)) return {real(i)};
  throw Error(name + " argument " + std::to_string(i + 1) + ": expected a vector<Real>, found a " + kindName(v), loc);
}
void FunctionCall::arity(size_t n) const {
  if (args.size() != n)
    throw Error(name + " takes " + std::to_string(n) + " argument" + (n == 1 ? "" : "s") + ", not " +
                    std::to_string(args.size()),
                loc);
}

FunctionRegistry& FunctionRegistry::instance() {
  static FunctionRegistry r;
  return r;
}

void FunctionRegistry::add(const std::string& name, Function f) { functions_[name] = std::move(f); }

const Function* FunctionRegistry::find(const std::string& name) const {
  auto it = functions_.find(name);
  return it == functions_.end() ? nullptr : &it->second;
}

std::vector<std::string> FunctionRegistry::names() const {
  std::vector<std::string> n;
  for (const auto& [k, f] : functions_) n.push_back(k);
  return n;
}

FunctionRegistry::FunctionRegistry() {
  auto unary = [this](const std::string& nm, double (*f)(double)) {
    add(nm, [f](const FunctionCall& c) -> RtValue {
      c.arity(1);
      return f(c.real(0));
    });
  };
  unary("abs", [](double x) { return std::fabs(x); });
  unary("fabs", [](double x) { return std::fabs(x); });
  unary("acos", [](double x) { return std::acos(x); });
  unary("asin", [](double x) { return std::asin(x); });
  unary("atan", [](double x) { return std::atan(x); });
  unary("cos", [](double x) { return std::cos(x); });
  unary("sin", [](double x) { return std::sin(x); });
  unary("tan", [](double x) { return std::tan(x); });
  unary("tanh", [](double x) { return std::tanh(x); });
  unary("exp", [](double x) { return std::exp(x); });
  unary("sign", [](double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); });
  unary("floor", [](double x) { return std::floor(x); });
  unary("ceil", [](double x) { return std::ceil(x); });
  add("sqrt", [](const FunctionCall& c) -> RtValue {
    c.arity(1);
    double x = c.real(0);
    if (x < 0) throw Error("sqrt of a negative number (" + realText(x) + ")", c.loc);
    return std::sqrt(x);
  });
  add("log", [](const FunctionCall& c) -> RtValue {
    c.arity(1);
    double x = c.real(0);
    if (x <= 0) throw Error("log of a number that is not positive (" + realText(x) + ")", c.loc);
    return std::log(x);
  });
  add("log10", [](const FunctionCall& c) -> RtValue {
    c.arity(1);
    double x = c.real(0);
    if (x <= 0) throw Error("log10 of a number that is not positive (" + realText(x) + ")", c.loc);
    return std::log10(x);
  });
  add("pow", [](const FunctionCall& c) -> RtValue {
    c.arity(2);
    return std::pow(c.real(0), c.real(1));
  });
  add("atan2", [](const FunctionCall& c) -> RtValue {
    c.arity(2);
    return std::atan2(c.real(0), c.real(1));
  });
  add("max", [](const FunctionCall& c) -> RtValue {
    c.arity(2);
    return std::max(c.real(0), c.real(1));
  });
  add("min", [](const FunctionCall& c) -> RtValue {
    c.arity(2);
    return std::min(c.real(0), c.real(1));
  });
  // Placeholders until stab registers the real ones (decisions.md): no
  // solution exists yet, so checkTarget is false and targetValues fails.
  add("checkTarget", [](const FunctionCall& c) -> RtValue {
    c.arity(5);
    std::string id = c.string(0);
    if (c.out) *c.out << "checkTarget: no such solution \"" << id << "\"\n";
    return false;
  });
  add("targetValues", [](const FunctionCall& c) -> RtValue {
    c.arity(3);
    throw Error("targetValues: no such solution \"" + c.string(0) + "\"", c.loc);
  });
}

// ------------------------------------------------------------ interpreter

Interpreter::Interpreter(Hooks hooks) : hooks_(std::move(hooks)) {
  scopes_.emplace_back();
  for (const auto& [name, value] : constants()) scopes_[0][name] = Var{TypeName::Real, value};
}

const RtValue* Interpreter::variable(const std::string& name) const {
  for (auto it = scopes_.rbegin(); it != scopes_.rend(); ++it) {
    auto f = it->find(name);
    if (f != it->end()) return &f->second.value;
  }
  return nullptr;
}

Interpreter::Var* Interpreter::lookup(const std::string& name) {
  for (auto it = scopes_.rbegin(); it != scopes_.rend(); ++it) {
    auto f = it->find(name);
    if (f != it->end()) return &f->second;
  }
  return nullptr;
}

void Interpreter::checkName(const CommandCall& c, const std::vector<std::string>& names) const {
  for (const auto& n : names)
    if (n == c.name) return;
  std::string msg = "unknown command '" + c.name + "'";
  std::string near = nearestName(c.name, names);
  if (!near.empty()) msg += "; did you mean '" + near + "'?";
  throw Error(msg, c.loc);
}

void Interpreter::checkCommandsIn(const Expr& e, const std::vector<std::string>& names) const {
  if (e.kind == Expr::Kind::Command) checkName(*e.command, names);
  for (const auto& a : e.args)
    if (a) checkCommandsIn(*a, names);
}

void Interpreter::checkCommandsIn(const Stmt& s, const std::vector<std::string>& names) const {
  if (s.command) checkName(*s.command, names);
  if (s.expr) checkCommandsIn(*s.expr, names);
  if (s.step) checkCommandsIn(*s.step, names);
  for (const auto& d : s.decls)
    if (d.init) checkCommandsIn(*d.init, names);
  for (const auto& i : s.items)
    if (i) checkCommandsIn(*i, names);
  for (const auto& b : s.body)
    if (b) checkCommandsIn(*b, names);
}

void Interpreter::checkCommands(const Deck& deck) const {
  if (!hooks_.commandNames) return;
  std::vector<std::string> names = hooks_.commandNames();
  for (const auto& s : deck.statements) checkCommandsIn(*s, names);
}

void Interpreter::run(const Deck& deck) {
  steps_ = 0;  // the runaway-loop limit applies to each run
  for (const auto& s : deck.statements) exec(*s);
}

void Interpreter::runCommandStmt(const CommandCall& call) {
  if (!hooks_.runCommand) throw Error("commands cannot be run here", call.loc);
  try {
    hooks_.runCommand(call);
  } catch (const ExitRequest&) {
    throw;
  } catch (const IncompleteInput& e) {
    throw Error(e.what(), e.where());
  } catch (const Error& e) {
    std::string msg = e.what();
    if (msg.find(call.name) == std::string::npos) msg = call.name + ": " + msg;
    SourceLoc where = e.where().known() ? e.where() : call.loc;
    if (where.file != call.loc.file)
      msg += " (command " + call.name + " at " + call.loc.file + ":" + std::to_string(call.loc.line) + ")";
    throw Error(msg, where);
  } catch (const std::bad_alloc&) {
    throw Error(call.name + ": out of memory", call.loc);
  } catch (const std::exception& e) {
    // Not a user error: an internal failure, still reported at the command.
    throw Error(call.name + " failed: " + e.what(), call.loc);
  }
}

bool Interpreter::runCommandExpr(const CommandCall& call) {
  try {
    runCommandStmt(call);
    return true;
  } catch (const Error& e) {
    if (hooks_.err) *hooks_.err << e.formatted() << '\n';
    return false;
  }
}

void Interpreter::exec(const Stmt& s) {
  if (++steps_ > hooks_.maxSteps) throw Error("the program ran too many statements (runaway loop?)", s.loc);
  if (++depth_ > 500) {
    --depth_;
    throw Error("statements nested too deeply", s.loc);
  }
  struct Leave {
    int& d;
    ~Leave() { --d; }
  } leave{depth_};
  switch (s.kind) {
    case Stmt::Kind::Empty: return;
    case Stmt::Kind::Command: runCommandStmt(*s.command); return;
    case Stmt::Kind::Expr: {
      // A lone name that is a command: run it without options ("catalog").
      if (s.expr->kind == Expr::Kind::Var && !lookup(s.expr->name)) {
        std::vector<std::string> names = hooks_.commandNames ? hooks_.commandNames() : std::vector<std::string>{};
        for (const auto& n : names)
          if (n == s.expr->name) {
            CommandCall c;
            c.name = n;
            c.loc = s.expr->loc;
            runCommandStmt(c);
            return;
          }
      }
      eval(*s.expr);
      return;
    }
    case Stmt::Kind::Decl:
      for (const auto& d : s.decls) {
        if (scopes_.back().count(d.name))
          throw Error("'" + d.name + "' is already declared in this block", d.loc);
        RtValue v;
        if (d.init && d.init->kind == Expr::Kind::InitList) {
          std::vector<RtValue> items;
          for (const auto& a : d.init->args) items.push_back(eval(*a));
          if (s.type == TypeName::VecReal) {
            std::vector<double> r;
            for (const auto& x : items) r.push_back(asReal(x, d.loc, "initialiser"));
            v = r;
          } else if (s.type == TypeName::VecInt) {
            std::vector<int64_t> r;
            for (const auto& x : items) r.push_back(asInt(x, d.loc, "initialiser"));
            v = r;
          } else if (s.type == TypeName::VecString) {
            std::vector<std::string> r;
            for (const auto& x : items) {
              if (x.index() != kString) throw Error("vector<string> initialiser needs strings", d.loc);
              r.push_back(std::get<std::string>(x));
            }
            v = r;
          } else {
            if (items.size() != 1) throw Error("a " + typeNameText(s.type) + " takes one initial value", d.loc);
            v = convertTo(s.type, items[0], d.loc);
          }
        } else if (d.init) {
          v = convertTo(s.type, eval(*d.init), d.init->loc);
        } else {
          switch (s.type) {
            case TypeName::Bool: v = false; break;
            case TypeName::Int: v = int64_t{0}; break;
            case TypeName::Real: v = 0.0; break;
            case TypeName::String: v = std::string(); break;
            case TypeName::VecReal: v = std::vector<double>(); break;
            case TypeName::VecInt: v = std::vector<int64_t>(); break;
            case TypeName::VecString: v = std::vector<std::string>(); break;
          }
        }
        scopes_.back()[d.name] = Var{s.type, v};
      }
      return;
    case Stmt::Kind::If:
      if (truthy(eval(*s.expr), s.expr->loc)) exec(*s.body[0]);
      else if (s.body.size() > 1) exec(*s.body[1]);
      return;
    case Stmt::Kind::While:
      while (truthy(eval(*s.expr), s.expr->loc)) {
        exec(*s.body[0]);
        if (++steps_ > hooks_.maxSteps) throw Error("the loop ran too many times (runaway loop?)", s.loc);
      }
      return;
    case Stmt::Kind::For: {
      scopes_.emplace_back();
      struct Pop {
        std::vector<std::map<std::string, Var>>& s;
        ~Pop() { s.pop_back(); }
      } pop{scopes_};
      exec(*s.body[0]);
      while (!s.expr || truthy(eval(*s.expr), s.expr->loc)) {
        exec(*s.body[1]);
        if (s.step) eval(*s.step);
        if (++steps_ > hooks_.maxSteps) throw Error("the loop ran too many times (runaway loop?)", s.loc);
      }
      return;
    }
    case Stmt::Kind::Block: {
      scopes_.emplace_back();
      struct Pop {
        std::vector<std::map<std::string, Var>>& s;
        ~Pop() { s.pop_back(); }
      } pop{scopes_};
      for (const auto& b : s.body) exec(*b);
      return;
    }
    case Stmt::Kind::Exit: {
      int code = 0;
      if (s.expr) code = static_cast<int>(asInt(eval(*s.expr), s.expr->loc, "exit"));
      throw ExitRequest{code};
    }
    case Stmt::Kind::Cout: {
      std::ostream* o = outStream();
      std::ostream& out = o ? *o : std::cout;
      for (const auto& item : s.items) {
        if (!item) out << '\n' << std::flush;
        else out << describe(eval(*item));
      }
      return;
    }
    case Stmt::Kind::Shell: {
      if (!hooks_.shell) throw Error("shell lines are not allowed here", s.loc);
      int rc = hooks_.shell(s.shell);
      if (rc != 0 && hooks_.err)
        *hooks_.err << formatMessage("warning", "shell command exited with status " + std::to_string(rc), s.loc)
                    << '\n';
      return;
    }
  }
}

RtValue Interpreter::assign(const Expr& target, RtValue v, const SourceLoc& loc) {
  if (target.kind == Expr::Kind::Var) {
    Var* var = lookup(target.name);
    if (!var) throw Error("'" + target.name + "' is not declared (declare it first, e.g. Real " + target.name + ";)", target.loc);
    if (constants().count(target.name) && scopes_.size() >= 1 && &scopes_[0][target.name] == var)
      throw Error("'" + target.name + "' is a predefined constant", target.loc);
    var->value = convertTo(var->type, v, loc);
    return var->value;
  }
  if (target.kind != Expr::Kind::Index || target.args.size() < 2)
    throw Error("only a variable or a vector element v[i] can be assigned or incremented", target.loc);
  // v[i] = x
  const Expr& base = *target.args[0];
  if (base.kind != Expr::Kind::Var) throw Error("only elements of a named vector can be assigned", target.loc);
  Var* var = lookup(base.name);
  if (!var) throw Error("'" + base.name + "' is not declared", base.loc);
  int64_t i = asInt(eval(*target.args[1]), target.args[1]->loc, "index");
  auto check = [&](size_t n) {
    if (i < 0 || static_cast<size_t>(i) >= n)
      throw Error("index " + std::to_string(i) + " is outside " + base.name + " (size " + std::to_string(n) + ")",
                  target.loc);
  };
  switch (var->value.index()) {
    case kVecReal: {
      auto& vec = std::get<std::vector<double>>(var->value);
      check(vec.size());
      vec[static_cast<size_t>(i)] = asReal(v, loc, "assignment");
      return vec[static_cast<size_t>(i)];
    }
    case kVecInt: {
      auto& vec = std::get<std::vector<int64_t>>(var->value);
      check(vec.size());
      vec[static_cast<size_t>(i)] = asInt(v, loc, "assignment");
      return vec[static_cast<size_t>(i)];
    }
    case kVecString: {
      auto& vec = std::get<std::vector<std::string>>(var->value);
      check(vec.size());
      if (v.index() != kString) throw Error("cannot assign a " + kindName(v) + " to a string element", loc);
      vec[static_cast<size_t>(i)] = std::get<std::string>(v);
      return vec[static_cast<size_t>(i)];
    }
  }
  throw Error("'" + base.name + "' is a " + kindName(var->value) + ", not a vector", base.loc);
}

static RtValue arith(const std::string& op, const RtValue& a, const RtValue& b, const SourceLoc& loc) {
  if (op == "+" && a.index() == kString && b.index() == kString)
    return std::get<std::string>(a) + std::get<std::string>(b);
  if (op == "==" || op == "!=" || op == "<" || op == ">" || op == "<=" || op == ">=") {
    int cmp;
    if (a.index() == kString && b.index() == kString) {
      int c = std::get<std::string>(a).compare(std::get<std::string>(b));
      cmp = c < 0 ? -1 : (c > 0 ? 1 : 0);
    } else if (isNumber(a) && isNumber(b)) {
      if (a.index() != kReal && b.index() != kReal) {
        int64_t x = asInt(a, loc, op), y = asInt(b, loc, op);
        cmp = x < y ? -1 : (x > y ? 1 : 0);
      } else {
        double x = asReal(a, loc, op), y = asReal(b, loc, op);
        if (std::isnan(x) || std::isnan(y)) return op == "!=";
        cmp = x < y ? -1 : (x > y ? 1 : 0);
      }
    } else if (a.index() == b.index() && (op == "==" || op == "!=")) {
      return (a == b) == (op == "==");
    } else {
      throw Error("cannot compare a " + kindName(a) + " with a " + kindName(b), loc);
    }
    if (op == "==") return cmp == 0;
    if (op == "!=") return cmp != 0;
    if (op == "<") return cmp < 0;
    if (op == ">") return cmp > 0;
    if (op == "<=") return cmp <= 0;
    return cmp >= 0;
  }
  if (!isNumber(a) || !isNumber(b))
    throw Error("operator '" + op + "' needs numbers, not a " + kindName(a) + " and a " + kindName(b), loc);
  if (a.index() != kReal && b.index() != kReal) {
    int64_t x = asInt(a, loc, op), y = asInt(b, loc, op);
    if (op == "+") return static_cast<int64_t>(static_cast<uint64_t>(x) + static_cast<uint64_t>(y));
    if (op == "-") return static_cast<int64_t>(static_cast<uint64_t>(x) - static_cast<uint64_t>(y));
    if (op == "*") return static_cast<int64_t>(static_cast<uint64_t>(x) * static_cast<uint64_t>(y));
    if (y == 0) throw Error("integer division by zero", loc);
    if (x == INT64_MIN && y == -1) throw Error("integer overflow in division", loc);
    if (op == "/") return x / y;
    return x % y;
  }
  double x = asReal(a, loc, op), y = asReal(b, loc, op);
  if (op == "+") return x + y;
  if (op == "-") return x - y;
  if (op == "*") return x * y;
  if (op == "/") return x / y;
  return std::fmod(x, y);
}

RtValue Interpreter::eval(const Expr& e) {
  if (++depth_ > 500) {
    --depth_;
    throw Error("expression nested too deeply", e.loc);
  }
  struct Leave {
    int& d;
    ~Leave() { --d; }
  } leave{depth_};
  switch (e.kind) {
    case Expr::Kind::Int: return e.intValue;
    case Expr::Kind::Real: return e.realValue;
    case Expr::Kind::String: return e.stringValue;
    case Expr::Kind::Bool: return e.boolValue;
    case Expr::Kind::InitList: throw Error("a {...} list is only allowed in a declaration", e.loc);
    case Expr::Kind::Var: {
      if (Var* v = lookup(e.name)) return v->value;
      std::vector<std::string> names;
      for (const auto& sc : scopes_)
        for (const auto& [n, v] : sc) names.push_back(n);
      std::string msg = "'" + e.name + "' is not a declared variable";
      std::vector<std::string> cmds = hooks_.commandNames ? hooks_.commandNames() : std::vector<std::string>{};
      std::vector<std::string> all = names;
      all.insert(all.end(), cmds.begin(), cmds.end());
      std::string near = nearestName(e.name, all);
      if (!near.empty()) msg += "; did you mean '" + near + "'?";
      throw Error(msg, e.loc);
    }
    case Expr::Kind::Unary: {
      const std::string& op = e.name;
      if (op == "++" || op == "--") {
        RtValue v = eval(*e.args[0]);
        return assign(*e.args[0], arith(op == "++" ? "+" : "-", v, int64_t{1}, e.loc), e.loc);
      }
      RtValue v = eval(*e.args[0]);
      if (op == "!") return !truthy(v, e.loc);
      if (!isNumber(v)) throw Error("unary '" + op + "' needs a number, not a " + kindName(v), e.loc);
      if (op == "+") return v;
      if (v.index() == kReal) return -std::get<double>(v);
      return static_cast<int64_t>(0 - static_cast<uint64_t>(asInt(v, e.loc, "-")));
    }
    case Expr::Kind::Postfix: {
      RtValue v = eval(*e.args[0]);
      assign(*e.args[0], arith(e.name == "++" ? "+" : "-", v, int64_t{1}, e.loc), e.loc);
      return v;
    }
    case Expr::Kind::Binary: {
      if (e.name == "&&") return truthy(eval(*e.args[0]), e.loc) && truthy(eval(*e.args[1]), e.loc);
      if (e.name == "||") return truthy(eval(*e.args[0]), e.loc) || truthy(eval(*e.args[1]), e.loc);
      RtValue a = eval(*e.args[0]);
      RtValue b = eval(*e.args[1]);
      return arith(e.name, a, b, e.loc);
    }
    case Expr::Kind::Assign: {
      RtValue v = eval(*e.args[1]);
      if (e.name != "=") v = arith(e.name.substr(0, 1), eval(*e.args[0]), v, e.loc);
      return assign(*e.args[0], v, e.loc);
    }
    case Expr::Kind::Index: {
      RtValue base = eval(*e.args[0]);
      int64_t i = asInt(eval(*e.args[1]), e.args[1]->loc, "index");
      auto check = [&](size_t n) {
        if (i < 0 || static_cast<size_t>(i) >= n)
          throw Error("index " + std::to_string(i) + " is outside the vector (size " + std::to_string(n) + ")", e.loc);
        return static_cast<size_t>(i);
      };
      switch (base.index()) {
        case kVecReal: { auto& v = std::get<std::vector<double>>(base); return v[check(v.size())]; }
        case kVecInt: { auto& v = std::get<std::vector<int64_t>>(base); return v[check(v.size())]; }
        case kVecString: { auto& v = std::get<std::vector<std::string>>(base); return v[check(v.size())]; }
        case kString: {
          auto& v = std::get<std::string>(base);
          return std::string(1, v[check(v.size())]);
        }
      }
      throw Error("a " + kindName(base) + " cannot be indexed", e.loc);
    }
    case Expr::Kind::Method: return method(e);
    case Expr::Kind::Call: return callFunction(e);
    case Expr::Kind::Command: return runCommandExpr(*e.command);
  }
  throw Error("cannot evaluate this expression", e.loc);
}

RtValue Interpreter::method(const Expr& e) {
  const Expr& base = *e.args[0];
  if (e.name == "size" || e.name == "length") {
    if (e.args.size() != 1) throw Error(e.name + "() takes no arguments", e.loc);
    RtValue v = eval(base);
    switch (v.index()) {
      case kVecReal: return static_cast<int64_t>(std::get<std::vector<double>>(v).size());
      case kVecInt: return static_cast<int64_t>(std::get<std::vector<int64_t>>(v).size());
      case kVecString: return static_cast<int64_t>(std::get<std::vector<std::string>>(v).size());
      case kString: return static_cast<int64_t>(std::get<std::string>(v).size());
    }
    throw Error("a " + kindName(v) + " has no " + e.name + "()", e.loc);
  }
  if (e.name == "push_back" || e.name == "clear") {
    if (base.kind != Expr::Kind::Var) throw Error(e.name + " needs a named vector", e.loc);
    Var* var = lookup(base.name);
    if (!var) throw Error("'" + base.name + "' is not declared", base.loc);
    if (e.name == "clear") {
      if (e.args.size() != 1) throw Error("clear() takes no arguments", e.loc);
      switch (var->value.index()) {
        case kVecReal: std::get<std::vector<double>>(var->value).clear(); return true;
        case kVecInt: std::get<std::vector<int64_t>>(var->value).clear(); return true;
        case kVecString: std::get<std::vector<std::string>>(var->value).clear(); return true;
      }
      throw Error("a " + kindName(var->value) + " has no clear()", e.loc);
    }
    if (e.args.size() != 2) throw Error("push_back takes one argument", e.loc);
    RtValue x = eval(*e.args[1]);
    switch (var->value.index()) {
      case kVecReal: std::get<std::vector<double>>(var->value).push_back(asReal(x, e.loc, "push_back")); return true;
      case kVecInt: std::get<std::vector<int64_t>>(var->value).push_back(asInt(x, e.loc, "push_back")); return true;
      case kVecString:
        if (x.index() != kString) throw Error("push_back on a vector<string> needs a string", e.loc);
        std::get<std::vector<std::string>>(var->value).push_back(std::get<std::string>(x));
        return true;
    }
    throw Error("'" + base.name + "' is a " + kindName(var->value) + ", not a vector", e.loc);
  }
  throw Error("unknown method '" + e.name + "' (known: size, push_back, clear)", e.loc);
}

std::ostream* Interpreter::outStream() const {
  if (hooks_.currentOut)
    if (std::ostream* o = hooks_.currentOut()) return o;
  return hooks_.out;
}

RtValue Interpreter::callFunction(const Expr& e) {
  const Function* f = FunctionRegistry::instance().find(e.name);
  if (!f) {
    std::string msg = "unknown function '" + e.name + "'";
    std::string near = nearestName(e.name, FunctionRegistry::instance().names());
    if (!near.empty()) msg += "; did you mean '" + near + "'?";
    throw Error(msg, e.loc);
  }
  FunctionCall c;
  c.name = e.name;
  c.loc = e.loc;
  c.out = outStream();
  c.host = hooks_.host;
  for (size_t i = 0; i < e.args.size(); ++i) c.args.push_back(eval(*e.args[i]));
  try {
    return (*f)(c);
  } catch (Error& err) {
    throw err.at(e.loc);
  } catch (const std::out_of_range&) {
    throw Error(e.name + ": wrong number of arguments", e.loc);
  }
}

}  // namespace flaps::lang
