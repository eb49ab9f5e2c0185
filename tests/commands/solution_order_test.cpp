// Issue 17.9: targetValues returns the targets in one order (by mode, then along the
// curve) for every parameter, so two calls pair up point by point; checkTarget still
// compares sorted values (decisions.md).
#include <gtest/gtest.h>

#include <sstream>

#include "flaps/commands/command.h"
#include "flaps/commands/context.h"
#include "flaps/core/error.h"
#include "flaps/language/interpreter.h"
#include "flaps/solutions/solution.h"

using namespace flaps;

namespace {

solutions::SolutionPoint target(double vtas, double freq) {
  solutions::SolutionPoint p;
  p.values = Eigen::Vector2d(vtas, freq);
  p.kind = solutions::PointKind::Target;
  p.targetParam = "growth";
  return p;
}

// Curves stored out of mode order, with targets whose speeds do not rise with
// frequency: sorting each parameter on its own would pair them wrongly.
std::shared_ptr<solutions::Solution> crossing() {
  auto s = std::make_shared<solutions::Solution>();
  s->id = "pk";
  s->params = {{"vtas", "Velocity (TAS)", "knots"}, {"freq", "Frequency", "Hz"}};
  solutions::SolutionCurve m3, m2;
  m3.mode = 3;
  m3.points = {target(982.86, 11.77)};
  m2.mode = 2;
  m2.points = {target(610.0, 3.09), solutions::SolutionPoint{}, target(450.0, 4.5)};
  m2.points[1].values = Eigen::Vector2d(500.0, 4.0);
  s->curves = {m3, m2};
  return s;
}

}  // namespace

TEST(SolutionOrder, TargetValuesPairAcrossParameters) {
  auto s = crossing();
  const auto v = s->targetValues("growth", "vtas");
  const auto f = s->targetValues("growth", "freq");
  ASSERT_EQ(v.size(), 3u);
  ASSERT_EQ(f.size(), 3u);
  // Mode 2 first, along its curve, then mode 3; each speed beside its own frequency.
  EXPECT_EQ(v, (std::vector<double>{610.0, 450.0, 982.86}));
  EXPECT_EQ(f, (std::vector<double>{3.09, 4.5, 11.77}));
}

TEST(SolutionOrder, CheckTargetStillComparesSortedValues) {
  commands::Registry::instance();  // registers the deck functions
  commands::Context ctx;
  std::ostringstream out;
  ctx.out = &out;
  ctx.database.put(solutions::solutionId("pk"), crossing());
  lang::FunctionCall c;
  c.name = "checkTarget";
  c.host = &ctx;
  c.out = &out;
  c.args = {lang::RtValue(std::string("pk")), lang::RtValue(std::string("growth")), lang::RtValue(std::string("vtas")),
            lang::RtValue(std::vector<double>{982.86, 450.0, 610.0}), lang::RtValue(int64_t{6})};
  const lang::Function* f = lang::FunctionRegistry::instance().find("checkTarget");
  ASSERT_NE(f, nullptr);
  EXPECT_TRUE(std::get<bool>((*f)(c))) << out.str();
}

// Issue 17.10: a run that found no points has no columns; targetValues says
// that it has no target points rather than that the parameter is unknown.
TEST(SolutionOrder, NoPointsSaysNoTargetPoints) {
  solutions::Solution empty;
  empty.id = "pv20";
  try {
    empty.targetValues("fpitch", "vtas");
    FAIL() << "targetValues on a solution without points returned";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("solution 'pv20' has no target points"), std::string::npos) << what;
    EXPECT_EQ(what.find("no parameter"), std::string::npos) << what;
  }
  // A solution with points still names an unknown parameter.
  auto s = crossing();
  try {
    s->targetValues("growth", "cg");
    FAIL() << "unknown parameter accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("has no parameter 'cg'"), std::string::npos) << e.what();
  }
}
