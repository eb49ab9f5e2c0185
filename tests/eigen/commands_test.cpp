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

TEST(ImportCommand, DmigRowLabelsBecomeTheNodalSetsFreedoms) {
  // import{..., set=2} of KAA/MAA as DMIG makes freedoms,set=2 from their (grid,
  // component) labels, in the matrices' row order; eigen{set=2} then checks them.
  namespace fs = flaps::structures;
  const auto f = fs::gridFrame(4, 2, 10.0, 7.0, fs::BeamSection{}, 0.0, true);  // 6 nodes kept, 36 freedoms
  std::vector<flaps::formats::Freedom> labels;
  for (const auto& x : f.freedoms.freedoms) labels.push_back({x.node, x.dof});
  auto named = [&](const char* name, const fs::SpMat& A, const std::vector<flaps::formats::Freedom>& l) {
    auto m = flaps::formats::namedMatrix(name, flaps::formats::RealSparse(A));
    m.rowLabels = m.colLabels = l;
    m.form = 6;
    return m;
  };
  ScratchDir dir("import_dmig_freedoms");
  flaps::formats::writeDmig((dir.path() / "wing.dmig").string(), {named("KAA", f.K, labels), named("MAA", f.M, labels)});
  const auto r = runApex(dir.path(),
                         "import { wing.dmig, set=2 }\n"
                         "print { freedoms,set=2 }\n"
                         "eigen { stif=KAA, mass=MAA, nmodes=3, set=2 }\n");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("imported freedoms,set=2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("3 vibration modes of KAA (36 freedoms)"), std::string::npos) << r.output;
  // The labels as written: the first and last freedom, and the order in between.
  const std::string first = "1) " + std::to_string(labels.front().node) + "/tx";
  const std::string last = "36) " + std::to_string(labels.back().node) + "/rz";
  EXPECT_NE(r.output.find(first), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(last), std::string::npos) << r.output;
  const std::string seventh = "7) " + std::to_string(labels[6].node) + "/" + flaps::db::Freedom::dofName(labels[6].dof);
  EXPECT_NE(r.output.find(seventh), std::string::npos) << r.output;

  // A mass on other freedoms than the stiffness: no nodal set fits both.
  std::vector<flaps::formats::Freedom> shifted = labels;
  for (auto& l : shifted) l.node += 100;
  flaps::formats::writeDmig((dir.path() / "bad.dmig").string(), {named("KAA", f.K, labels), named("MAA", f.M, shifted)});
  const auto b = runApex(dir.path(), "\nimport { bad.dmig }\n");
  EXPECT_NE(b.status, 0);
  EXPECT_NE(b.output.find("deck.ax:2:"), std::string::npos) << b.output;
  EXPECT_NE(b.output.find("KAA (36 freedoms) and MAA (36) in bad.dmig have different row freedoms"), std::string::npos)
      << b.output;
  // A scalar point cannot be a nodal freedom.
  std::vector<flaps::formats::Freedom> scalar = labels;
  scalar[3].dof = 0;
  flaps::formats::writeDmig((dir.path() / "spoint.dmig").string(), {named("KAA", f.K, scalar)});
  const auto s = runApex(dir.path(), "import { spoint.dmig }\n");
  EXPECT_NE(s.status, 0);
  EXPECT_NE(s.output.find("scalar point"), std::string::npos) << s.output;
}

TEST(EigenCommand, SparseQuadraticAndBucklingMatchDense) {
  // eigen{vdamp=, method=sparse, shift=f}: the roots nearest 2 pi f i, equal to the
  // dense QZ's nearest ones; eigen{geom=, method=sparse} equal to dsygvd.
  namespace fs = flaps::structures;
  const auto f = fs::gridFrame(9, 4, 10.0, 7.0, fs::BeamSection{}, 0.4, true);  // 192 freedoms
  const int n = int(f.K.rows());
  fs::SpMat C = 3e-5 * f.K + 0.5 * f.M;
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 2; i < n; i += 6) {
    t.emplace_back(i, i, -0.2);
    if (i + 24 < n) {
      t.emplace_back(i, i + 24, 0.1);
      t.emplace_back(i + 24, i, 0.1);
    }
  }
  fs::SpMat Kg(n, n);
  Kg.setFromTriplets(t.begin(), t.end());
  std::vector<flaps::formats::Freedom> labels;
  for (const auto& x : f.freedoms.freedoms) labels.push_back({x.node, x.dof});
  auto named = [&](const char* name, const fs::SpMat& A) {
    auto m = flaps::formats::namedMatrix(name, flaps::formats::RealSparse(A));
    m.rowLabels = m.colLabels = labels;
    m.form = 6;
    return m;
  };
  ScratchDir dir("eigen_sparse_quad");
  flaps::formats::writeDmig((dir.path() / "wing.dmig").string(),
                            {named("KAA", f.K), named("MAA", f.M), named("CAA", C), named("KGAA", Kg)});
  const auto r = runApex(
      dir.path(),
      "import { wing.dmig }\n"
      "eigen { stif=KAA, mass=MAA, vdamp=CAA, method=sparse, shift=40, nmodes=5, freqs=sf, roots=sr, o=sq }\n"
      "eigen { stif=KAA, mass=MAA, vdamp=CAA, method=dense, shift=40, nmodes=5, freqs=df, roots=dr, o=dq }\n"
      "eigen { stif=KAA, geom=KGAA, method=sparse, nmodes=4, loads=sl, o=sb }\n"
      "eigen { stif=KAA, geom=KGAA, method=dense, nmodes=4, loads=dl, o=db }\n"
      "int bad = 0;\n"
      "for (int j = 1; j <= 5; j++) { if (fabs(element(\"sf\", j, 1) - element(\"df\", j, 1)) > 1e-9*element(\"df\", j, 1)) bad = 1; }\n"
      "for (int j = 1; j <= 4; j++) { if (fabs(element(\"sl\", j, 1) - element(\"dl\", j, 1)) > 1e-9*element(\"dl\", j, 1)) bad = 2; }\n"
      "if (bad != 0) exit(10 + bad);\n");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("shift-invert Arnoldi on the linearized pencil, shift 40 Hz"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("4 buckling load factors"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sparse Lanczos"), std::string::npos) << r.output;
  // nmodes=0: an error located at the command.
  const auto b = runApex(dir.path(), "import { wing.dmig }\neigen { stif=KAA, mass=MAA, vdamp=CAA, method=sparse, nmodes=0 }\n");
  EXPECT_NE(b.status, 0);
  EXPECT_NE(b.output.find("deck.ax:2:"), std::string::npos) << b.output;
}
