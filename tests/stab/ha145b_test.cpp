// Validation of stab on HA145B (../shared/data/ha145b, the BAH wing of
// NASTRAN's test problem): a p-k run at sea level from 0 to 2500 knots must
// track all 10 modes without switching. After normalization, consecutive
// points of every curve must have |q_i^* q_(i+1)| > 0.9 (issue 5, item 7).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "flaps/commands/command.h"
#include "flaps/database/savefile.h"
#include "flaps/solutions/solution.h"
#include "run_apex.h"

namespace fs = std::filesystem;

TEST(StabHa145b, PkTracksAllTenModesWithoutSwitching) {
  const fs::path op4 = fs::path(FLAPS_SHARED_DATA) / "ha145b" / "ha145b.op4";
  if (!fs::exists(op4)) GTEST_SKIP() << "reference data not present: " << op4;
  std::ostringstream deck;
  deck << flaps::testing::ha145bGafDeck(op4)
       << "stab { id=pk, mass=MHH, stif=KHH, gaf=gaf, active=(vtas, freq, growth), alt=0,\n"
          "       vtas[0:2500], freq[0.01:100], print=nogc }\n"
          "save { id=pk, o=pk.sf }\nend\n";

  flaps::testing::ScratchDir scratch("ha145b");
  const fs::path& dir = scratch.path();
  auto run = flaps::testing::runApex(dir, deck.str());
  std::stringstream log(run.output);
  ASSERT_EQ(run.status, 0) << log.str();

  flaps::commands::Registry::instance();  // registers the solution kind for reading
  auto entries = flaps::db::readSavefile((dir / "pk.sf").string());
  std::shared_ptr<flaps::solutions::Solution> sol;
  for (const auto& e : entries)
    if (auto s = std::dynamic_pointer_cast<flaps::solutions::Solution>(e.object)) sol = s;
  ASSERT_TRUE(sol) << log.str();
  ASSERT_EQ(sol->curves.size(), 10u) << log.str();
  const int vtas = sol->column("vtas");
  ASSERT_GE(vtas, 0);
  // Modes 1 and 2 approach static divergence (the manual's stab10 reports
  // divergence of two modes): their frequency falls toward zero and tracking
  // ends there; every other mode reaches the maximum speed.
  int reachedMax = 0;
  for (const auto& c : sol->curves) {
    ASSERT_GE(c.points.size(), 2u) << "mode " << c.mode;
    if (c.points.back().values(vtas) > 2499.0) ++reachedMax;
    else EXPECT_LE(c.mode, 2) << "mode " << c.mode << ": " << c.termination;
    double worst = 1.0;
    for (size_t i = 0; i + 1 < c.points.size(); ++i) {
      const auto a = c.points[i].gc.normalized(), b = c.points[i + 1].gc.normalized();
      worst = std::min(worst, std::abs(a.dot(b)));
    }
    EXPECT_GT(worst, 0.9) << "mode " << c.mode;
  }
  EXPECT_GE(reachedMax, 8);
}

// Issue 17.9: targetValues gives vtas and freq in one order, so v[i] and f[i] are the
// same flutter point: each pair the deck prints must be one target point of the
// solution (the crossing near 983 knots is at 11.77 Hz, not 3.09 Hz).
TEST(StabHa145b, TargetValuesPairUpPointByPoint) {
  const fs::path op4 = fs::path(FLAPS_SHARED_DATA) / "ha145b" / "ha145b.op4";
  if (!fs::exists(op4)) GTEST_SKIP() << "reference data not present: " << op4;
  std::ostringstream deck;
  deck << flaps::testing::ha145bGafDeck(op4)
       << "stab { id=pk, mass=MHH, stif=KHH, gaf=gaf, active=(vtas[0:2500], freq[0.01:100], growth), alt=0,\n"
          "       print=nogc, target{ growth=0 } }\n"
          "save { id=pk, o=pk.sf }\n"
          "vector<Real> v = targetValues(\"pk\", \"growth\", \"vtas\");\n"
          "vector<Real> f = targetValues(\"pk\", \"growth\", \"freq\");\n"
          "for (int i = 0; i < v.size(); i++) { cout << \"pair \" << v[i] << \" \" << f[i] << endl; }\nend\n";
  flaps::testing::ScratchDir scratch("ha145b_pairs");
  auto run = flaps::testing::runApex(scratch.path(), deck.str());
  ASSERT_EQ(run.status, 0) << run.output;
  flaps::commands::Registry::instance();
  std::shared_ptr<flaps::solutions::Solution> sol;
  for (const auto& e : flaps::db::readSavefile((scratch.path() / "pk.sf").string()))
    if (auto s = std::dynamic_pointer_cast<flaps::solutions::Solution>(e.object)) sol = s;
  ASSERT_TRUE(sol);
  const int cv = sol->column("vtas"), cf = sol->column("freq");
  std::istringstream lines(run.output);
  int pairs = 0;
  bool near983 = false;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("pair ", 0) != 0) continue;
    double v = 0, f = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "pair %lf %lf", &v, &f), 2) << line;
    bool found = false;
    for (const auto* t : sol->targets("growth"))
      found = found || (std::abs(t->values(cv) - v) <= 1e-6 * v && std::abs(t->values(cf) - f) <= 1e-6 * f);
    EXPECT_TRUE(found) << line;
    if (std::abs(v - 982.86) < 1.0) {
      near983 = true;
      EXPECT_NEAR(f, 11.77, 0.01) << line;
    }
    ++pairs;
  }
  EXPECT_GE(pairs, 2) << run.output;
  EXPECT_TRUE(near983) << run.output;
}
