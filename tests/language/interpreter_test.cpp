// The statement subset of decisions.md "Control program".
#include <gtest/gtest.h>

#include <sstream>

#include "flaps/language/interpreter.h"
#include "flaps/language/options.h"

using namespace flaps;
using namespace flaps::lang;

namespace {

struct Harness {
  std::ostringstream out, err;
  std::vector<std::string> ran;
  std::vector<std::string> failing{"restore_bad"};
  Interpreter interp;
  Harness()
      : interp([this] {
          Interpreter::Hooks h;
          h.out = &out;
          h.err = &err;
          h.commandNames = [] { return std::vector<std::string>{"restore", "print", "restore_bad", "stab"}; };
          h.runCommand = [this](const CommandCall& c) {
            std::string arg = c.options.empty() ? "" : c.options[0].key.text;
            ran.push_back(c.name + ":" + arg);
            if (c.name == "restore" && arg == "missing.sf") throw Error("cannot open missing.sf");
            if (c.name == "restore_bad") throw Error("bad", c.options.at(0).loc);
          };
          h.shell = [this](const std::string& s) {
            ran.push_back("!" + s);
            return 0;
          };
          h.maxSteps = 100000;
          return h;
        }()) {}
  int run(const std::string& text) {
    Deck d = parseDeck(text, "i.ax");
    interp.checkCommands(d);
    try {
      interp.run(d);
    } catch (const ExitRequest& e) {
      return e.code;
    }
    return -1;
  }
  double real(const std::string& n) {
    const RtValue* v = interp.variable(n);
    EXPECT_TRUE(v) << n;
    return v ? std::get<double>(*v) : 0;
  }
  int64_t integer(const std::string& n) {
    const RtValue* v = interp.variable(n);
    EXPECT_TRUE(v) << n;
    return v ? std::get<int64_t>(*v) : 0;
  }
};

}  // namespace

TEST(Interpreter, ArithmeticAndTypes) {
  Harness h;
  h.run("int i = 7 / 2; Real x = 7 / 2.0; int m = 17 % 5; Real y = 2 + 3 * 4 - (1 - 3) * 2;\n"
        "int t = 3.9; bool b = 2 > 1 && !(3 <= 2) || false; Real p = pow(2, 10) + fabs(-1.5) + sqrt(9);\n"
        "Real q = exp(log(5.0)); string s = \"ab\" + \"cd\"; Real z = 1.5e2 + 2D1;");
  EXPECT_EQ(h.integer("i"), 3);
  EXPECT_DOUBLE_EQ(h.real("x"), 3.5);
  EXPECT_EQ(h.integer("m"), 2);
  EXPECT_DOUBLE_EQ(h.real("y"), 18);
  EXPECT_EQ(h.integer("t"), 3);
  EXPECT_TRUE(std::get<bool>(*h.interp.variable("b")));
  EXPECT_DOUBLE_EQ(h.real("p"), 1024 + 1.5 + 3);
  EXPECT_NEAR(h.real("q"), 5.0, 1e-14);
  EXPECT_EQ(std::get<std::string>(*h.interp.variable("s")), "abcd");
  EXPECT_DOUBLE_EQ(h.real("z"), 170);
}

TEST(Interpreter, LoopsVectorsAndCout) {
  Harness h;
  h.run("vector<Real> v; int n = 0\nfor (int i = 0; i < 5; i++) { v.push_back(i * 0.5) }\n"
        "while (n < v.size()) { n += 1 }\nReal s = 0; for (int k = 0; k < v.size(); ++k) s = s + v[k];\n"
        "v[0] = 10; vector<string> names = {\"a\", \"b\"}; names.push_back(\"c\");\n"
        "cout << \"n=\" << n << \" s=\" << s << \" v0=\" << v[0] << \" \" << names[2] << endl;");
  EXPECT_EQ(h.integer("n"), 5);
  EXPECT_DOUBLE_EQ(h.real("s"), 0 + 0.5 + 1 + 1.5 + 2);
  EXPECT_EQ(h.out.str(), "n=5 s=5 v0=10 c\n");
}

TEST(Interpreter, IfElseAndScopes) {
  Harness h;
  h.run("int a = 1; if (a == 1) { int a = 5; a = a + 1 } else a = 3;\nif (a != 1) a = 100; else { a = 2 }");
  EXPECT_EQ(h.integer("a"), 2);
}

TEST(Interpreter, CommandsAsBooleans) {
  Harness h;
  h.run("if (!restore {missing.sf}) {\n    restore{another.sf}\n}\nbool ok = restore{x.sf};");
  EXPECT_EQ(h.ran, (std::vector<std::string>{"restore:missing.sf", "restore:another.sf", "restore:x.sf"}));
  EXPECT_TRUE(std::get<bool>(*h.interp.variable("ok")));
  EXPECT_NE(h.err.str().find("cannot open missing.sf"), std::string::npos);
}

TEST(Interpreter, FailingCommandStatementStopsWithFileLineAndCommand) {
  Harness h;
  try {
    h.run("print{a}\nrestore_bad { zz }\nprint{b}");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "restore_bad: bad");
    EXPECT_EQ(e.where().file, "i.ax");
    EXPECT_EQ(e.where().line, 2);
    EXPECT_EQ(e.where().column, 15);
  }
  EXPECT_EQ(h.ran.size(), 2u);  // print{b} never ran
}

TEST(Interpreter, ErrorWithoutLocationGetsTheCommandsLocation) {
  Harness h;
  try {
    h.run("\n  restore { missing.sf }");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "restore: cannot open missing.sf");
    EXPECT_EQ(e.where().line, 2);
    EXPECT_EQ(e.where().column, 3);
  }
}

TEST(Interpreter, ExitAndShell) {
  Harness h;
  EXPECT_EQ(h.run("! echo hi\nint k = 2\nif (k == 2) exit(k + 1)\nprint{never}"), 3);
  EXPECT_EQ(h.ran, (std::vector<std::string>{"! echo hi"}));
}

TEST(Interpreter, CheckTargetPlaceholderSaysNoSuchSolution) {
  Harness h;
  h.run("vector<Real> f = {1.0, 2.0}; bool ok = checkTarget(\"pk\", \"growth\", \"vtas\", f, 4);");
  EXPECT_FALSE(std::get<bool>(*h.interp.variable("ok")));
  EXPECT_NE(h.out.str().find("no such solution \"pk\""), std::string::npos);
  EXPECT_THROW(h.run("vector<Real> t = targetValues(\"pk\", \"growth\", \"vtas\");"), Error);
}

TEST(Interpreter, FunctionRegistryAcceptsNewFunctions) {
  FunctionRegistry::instance().add("twice", [](const FunctionCall& c) -> RtValue {
    c.arity(1);
    return 2 * c.real(0);
  });
  Harness h;
  h.run("Real w = twice(21);");
  EXPECT_DOUBLE_EQ(h.real("w"), 42);
}

TEST(Interpreter, UnknownCommandIsReportedBeforeAnythingRuns) {
  Harness h;
  try {
    h.run("print{a}\nrestor{b}");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "unknown command 'restor'; did you mean 'restore'?");
    EXPECT_EQ(e.where().line, 2);
  }
  EXPECT_TRUE(h.ran.empty());
}

TEST(Interpreter, RuntimeErrors) {
  Harness h;
  auto msg = [&](const std::string& t) {
    try {
      h.run(t);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(msg("int q = 1 / 0;"), "integer division by zero");
  EXPECT_EQ(msg("vector<int> v; int x = v[3];"), "index 3 is outside the vector (size 0)");
  EXPECT_EQ(msg("undeclared = 3;"), "'undeclared' is not declared (declare it first, e.g. Real undeclared;)");
  EXPECT_EQ(msg("Real r = sqrtt(2);"), "unknown function 'sqrtt'; did you mean 'sqrt'?");
  EXPECT_EQ(msg("string s = 3;"), "cannot assign a int to a string");
  EXPECT_EQ(msg("while (true) { }"), "the loop ran too many times (runaway loop?)");
  EXPECT_EQ(msg("Real l = log(-1);"), "log of a number that is not positive (-1)");
  EXPECT_EQ(msg("--3;"), "only a variable or a vector element v[i] can be assigned or incremented");  // found by fuzzing
  EXPECT_EQ(msg("PI = 3;"), "'PI' is a predefined constant");
}

TEST(Interpreter, ConstantsOf2_5) {
  Harness h;
  h.run("Real a = PI; Real b = DPR * RPD; Real c = HZPRS * 2 * PI; Real d = KPIPS; Real g = G;");
  EXPECT_DOUBLE_EQ(h.real("a"), 3.14159265358979323846);
  EXPECT_DOUBLE_EQ(h.real("b"), 1.0);
  EXPECT_DOUBLE_EQ(h.real("c"), 1.0);
  EXPECT_NEAR(h.real("d"), 0.0493736500, 1e-10);  // eq. 2.1
  EXPECT_DOUBLE_EQ(h.real("g"), 386.0885826);
}
