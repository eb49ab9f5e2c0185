// Validation of stab on the 2-DOF typical section of ../shared/data/typsec
// (exact Theodorsen aerodynamics; the README there gives the exact flutter
// point: 4116.583 in/s = 203.2509 knots at 6.489835 Hz, sea level).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "run_apex.h"

namespace fs = std::filesystem;

namespace {

const fs::path kData = fs::path(FLAPS_SHARED_DATA) / "typsec";

std::string importAll(bool withRfr) {
  std::string text;
  for (const auto& e : fs::directory_iterator(kData)) {
    std::string f = e.path().filename().string();
    if (e.path().extension() != ".mtx") continue;
    bool rfrZero = f.find("rfr+0.000000000e+00") != std::string::npos;
    if (f[0] == 'Q' && !withRfr && !rfrZero) continue;
    text += "import { \"" + e.path().string() + "\" }\n";
  }
  return text;
}

// Reads "flutter speed V knots, frequency F Hz" printed by the deck.
bool parseResult(const std::string& out, double& v, double& f) {
  std::smatch m;
  std::regex re("flutter speed ([-+0-9.eE]+) knots, frequency ([-+0-9.eE]+) Hz");
  if (!std::regex_search(out, m, re)) return false;
  v = std::stod(m[1]);
  f = std::stod(m[2]);
  return true;
}

void checkFlutter(const std::string& name, bool withRfr) {
  if (!fs::exists(kData / "M.mtx")) GTEST_SKIP() << "reference data not present: " << kData;
  std::string deck = importAll(withRfr) +
                     "param { i=genforce, o=gaf }\n"
                     "stab { id=pk, mass=mass, stif=stif, gaf=gaf, active=(vtas, freq, growth), alt=0,\n"
                     "       vtas[0:400], freq[1:20], target{ growth=0 } }\n"
                     "vector<Real> v = targetValues(\"pk\", \"growth\", \"vtas\");\n"
                     "vector<Real> f = targetValues(\"pk\", \"growth\", \"freq\");\n"
                     "if (v.size() != 1) exit(3);\n"
                     "cout << \"flutter speed \" << v[0] << \" knots, frequency \" << f[0] << \" Hz\" << endl;\n"
                     "end\n";
  flaps::testing::ScratchDir dir("stab_" + name);
  auto r = flaps::testing::runApex(dir.path(), deck);
  ASSERT_EQ(r.status, 0) << r.output;
  double v = 0, f = 0;
  ASSERT_TRUE(parseResult(r.output, v, f)) << r.output;
  EXPECT_NEAR(v, 203.2509, 203.2509 * 5e-4) << r.output;
  EXPECT_NEAR(f, 6.489835, 6.489835 * 5e-4) << r.output;
}

}  // namespace

TEST(StabTypicalSection, PkFlutterOnRfiTables) { checkFlutter("rfi", false); }

TEST(StabTypicalSection, PkFlutterOnRfrRfiTables) { checkFlutter("rfrrfi", true); }
