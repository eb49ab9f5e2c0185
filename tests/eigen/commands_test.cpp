// The eigen, modes, gyro and reduce commands end to end: results through the
// database, and bad input reported at the deck's line with the matrix named.
#include <gtest/gtest.h>

#include <cmath>

#include "../stab/run_apex.h"

using flaps::testing::runApex;
using flaps::testing::ScratchDir;

namespace {

// A 3-mass chain as data blocks (sparse K and M through Matrix Market coordinate files).
const char* kChain = R"(end
chainK {{
%%MatrixMarket matrix coordinate real symmetric
% mid: K
3 3 5
1 1 2000
2 1 -1000
2 2 2000
3 2 -1000
3 3 1000
}}
chainM {{
%%MatrixMarket matrix coordinate real symmetric
% mid: M
3 3 3
1 1 2
2 2 2
3 3 2
}}
badM {{
%%MatrixMarket matrix coordinate real symmetric
% mid: Mbad
3 3 3
1 1 2
2 2 -2
3 3 2
}}
chainF {{
%%MatrixMarket matrix array real general
% mid: freedoms,set=1
2 2
1
2
3
3
}}
)";

std::string deck(const std::string& body) {
  return "import { chainK }\nimport { chainM }\nimport { badM }\nimport { chainF }\n" + body + kChain;
}

}  // namespace

TEST(EigenCommand, ChainFrequenciesThroughTheDatabase) {
  ScratchDir dir("eigen_cmd");
  // lambda_j = 1000 (1 - cos((2j-1) pi / 7)).
  const auto r = runApex(dir.path(), deck(
      "eigen { stif=K, mass=M, nmodes=2, method=sparse, shift=0 }\n"
      "eigen { stif=K, mass=M, nmodes=3, o=dmodes, freqs=dfreqs, gm=dgm, gk=dgk }\n"
      "Real l1 = 1000*(1 - cos(PI/7));\n"
      "Real f1 = sqrt(l1)/(2*PI);\n"
      "if (fabs(element(\"freqs\", 1, 1) - f1) > 1e-12*f1) exit(3);\n"
      "if (fabs(element(\"dfreqs\", 1, 1) - f1) > 1e-12*f1) exit(4);\n"
      "if (fabs(element(\"gk\", 1, 1) - l1) > 1e-9*l1) exit(5);\n"
      "if (fabs(element(\"gm\", 2, 2) - 1) > 1e-12) exit(6);\n"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("sparse shift-invert Lanczos"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("dense dsygvd"), std::string::npos) << r.output;
}

TEST(EigenCommand, BadInputIsLocatedAndNamesTheMatrix) {
  ScratchDir dir("eigen_bad");
  struct Case {
    std::string body, message;
  } cases[] = {
      {"eigen { stif=K, mass=Mbad, nmodes=2 }\n", "eigen: mass 'Mbad' is not positive definite"},
      {"eigen { stif=K, mass=Mbad, nmodes=2, method=sparse }\n", "eigen: mass 'Mbad' is not positive definite: diagonal element 2"},
      {"eigen { stif=M, mass=M, nmodes=2, set=1 }\n", "freedoms,set=1 lists 2"},
      {"eigen { stif=K, mass=M, nmdoes=2 }\n", "did you mean 'nmodes'"},
      {"eigen { stif=K, mass=M, freq=(5) }\n", "freq=(fmin, fmax)"},
      {"eigen { stif=K }\n", "give mass="},
      {"eigen { stif=K, mass=nothere }\n", "nothere"},
      {"gyro { freedoms=\"freedoms,set=1\", nodes=K, node=1{orient=(0,0,1)} }\n", "not nodes"},
      {"reduce { stif=K, mass=M, freedoms=\"freedoms,set=1\", retain=(9/tz) }\n", "lists 2 freedoms but the stiffness 'K' has 3"},
      {"gyro { freedoms=\"freedoms,set=1\", nodes=K, node=1{orient=(0,0,1), spinn=3} }\n", "did you mean 'spin'"},
      {"gyro { freedoms=\"freedoms,set=1\", nodes=K, node=1{spin=3} }\n", "needs orient=(x, y, z)"},
      {"eigen { stif=K, mass=M, method=qr }\n", "method=qr: use dense, sparse or auto"},
  };
  for (const auto& c : cases) {
    const auto r = runApex(dir.path(), deck(c.body));
    EXPECT_NE(r.status, 0) << c.body << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.body << r.output;
    // Located at the command's line in the deck (line 5, after the four imports).
    EXPECT_NE(r.output.find("deck.ax:5:"), std::string::npos) << c.body << r.output;
  }
}

TEST(EigenCommand, SingularStiffnessWithoutShift) {
  ScratchDir dir("eigen_sing");
  // A free two-mass chain: K singular.
  const std::string d = std::string("import { k2 }\nimport { m2 }\n") +
                        "eigen { stif=Kf, mass=Mf, nmodes=1, method=sparse, shift=0 }\nend\n"
                        "k2 {{\n%%MatrixMarket matrix coordinate real symmetric\n% mid: Kf\n2 2 3\n1 1 5\n2 1 -5\n2 2 5\n}}\n"
                        "m2 {{\n%%MatrixMarket matrix coordinate real symmetric\n% mid: Mf\n2 2 2\n1 1 1\n2 2 1\n}}\n";
  const auto r = runApex(dir.path(), d);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("deck.ax:3:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("stiffness 'Kf' is singular"), std::string::npos) << r.output;
  // With the default (negative) shift the rigid-body mode comes out at zero.
  const std::string ok = std::string("import { k2 }\nimport { m2 }\n") +
                         "eigen { stif=Kf, mass=Mf, nmodes=1, method=sparse, nrbm=1 }\n"
                         "if (element(\"freqs\", 1, 1) != 0) exit(2);\nend\n" + d.substr(d.find("k2 {{"));
  const auto r2 = runApex(dir.path(), ok);
  EXPECT_EQ(r2.status, 0) << r2.output;
}

#include "flaps/formats/dmig.h"
#include "flaps/structures/eigen.h"
#include "flaps/structures/frame.h"

TEST(EigenCommand, NastranDmigNodalModel) {
  // Engineers bring KAA and MAA as DMIG: a 2,400-freedom free frame written bit-exactly,
  // imported and solved by the sparse path; frequencies equal the engine's on the same matrices.
  namespace fs = flaps::structures;
  const auto f = fs::gridFrame(40, 10, 8.0, 5.0, fs::BeamSection{}, 0.5, false);
  std::vector<flaps::formats::Freedom> labels;
  for (const auto& x : f.freedoms.freedoms) labels.push_back({x.node, x.dof});
  auto named = [&](const char* name, const fs::SpMat& A) {
    auto m = flaps::formats::namedMatrix(name, flaps::formats::RealSparse(A));
    m.rowLabels = m.colLabels = labels;
    m.form = 6;  // symmetric
    return m;
  };
  ScratchDir dir("eigen_dmig");
  flaps::formats::writeDmig((dir.path() / "wing.dmig").string(), {named("KAA", f.K), named("MAA", f.M)});
  fs::VibrationOptions o;
  o.nmodes = 12;
  const auto ref = fs::vibrationSparse(f.K, f.M, o);
  std::ostringstream deck;
  deck.precision(17);
  deck << "import { wing.dmig }\neigen { stif=KAA, mass=MAA, nmodes=12, nrbm=6, sturm }\nint bad = 0;\n";
  for (int j = 7; j <= 12; ++j) {
    const double fr = std::sqrt(ref.lambda(j - 1)) / (2 * M_PI);
    deck << "if (fabs(element(\"freqs\", " << j << ", 1) - " << fr << ") > 1e-10*" << fr << ") bad = 1;\n";
  }
  deck << "if (bad != 0) exit(2);\n";
  const auto r = runApex(dir.path(), deck.str());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("sparse shift-invert Lanczos"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Sturm count 12"), std::string::npos) << r.output;
}
