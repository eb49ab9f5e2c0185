// Object kinds: descriptions, accessors, and the printed layouts of 10.16.
#include <gtest/gtest.h>

#include <sstream>

#include "flaps/database/object.h"

using namespace flaps::db;

namespace {

// The nodal set of the manual's print example (10.16.4, demo merge1): nodes
// 1-7 along y at x=0 and 101-107 at x=8, numbered internally in pairs.
Nodes exampleNodes() {
  Nodes n;
  for (int k = 0; k < 7; ++k) n.nodes.push_back({1 + k, 0, 100.0 * k, 0, 0, 1 + 2 * k});
  for (int k = 0; k < 7; ++k) n.nodes.push_back({101 + k, 8, 100.0 * k, 0, 0, 2 + 2 * k});
  return n;
}

std::string printed(const Object& o, int width = 130) {
  std::ostringstream s;
  PrintSettings ps;
  ps.pageWidth = width;
  EXPECT_TRUE(o.print(s, ps));
  return s.str();
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

}  // namespace

TEST(Objects, NodesPrintLayoutSection10164) {
  Nodes n = exampleNodes();
  EXPECT_EQ(n.describe(), "14 by 1 Node");
  auto l = lines(printed(n));
  ASSERT_EQ(l.size(), 14u);
  // The lines the manual shows legibly.
  EXPECT_EQ(l[4], "    5) 5/9 (0,400,0)");
  EXPECT_EQ(l[5], "    6) 6/11 (0,500,0)");
  EXPECT_EQ(l[6], "    7) 7/13 (0,600,0)");
  EXPECT_EQ(l[10], "    11) 104/8 (8,300,0)");
  EXPECT_EQ(l[11], "    12) 105/10 (8,400,0)");
  EXPECT_EQ(l[0], "    1) 1/1 (0,0,0)");
  EXPECT_EQ(l[7], "    8) 101/2 (8,0,0)");
  EXPECT_EQ(n.indexOf(104), 10);
  EXPECT_EQ(n.indexOf(99), -1);
  // Without an internal number the index stands in.
  Nodes m;
  m.nodes.push_back({42, 1.5, -2, 1e-3, 7, 0});
  EXPECT_EQ(printed(m), "    1) 42/1 (1.5,-2,0.001) cs 7\n");
}

TEST(Objects, FreedomsPrintLayoutSection10164) {
  Nodes n = exampleNodes();
  Freedoms f;
  for (int node = 2; node <= 7; ++node)
    for (int dof : {3, 4, 5}) f.freedoms.push_back({node, dof});
  EXPECT_EQ(f.describe(), "18 by 1 Freedom");
  std::ostringstream s;
  f.printWithNodes(s, &n);
  auto l = lines(s.str());
  ASSERT_EQ(l.size(), 18u);
  EXPECT_EQ(l[0], "    1) 2/tz internal node 3");
  EXPECT_EQ(l[1], "    2) 2/rx internal node 3");
  EXPECT_EQ(l[2], "    3) 2/ry internal node 3");
  EXPECT_EQ(l[11], "    12) 5/ry internal node 9");
  EXPECT_EQ(l[12], "    13) 6/tz internal node 11");
  EXPECT_EQ(l[17], "    18) 7/ry internal node 13");
  EXPECT_EQ(lines(printed(f))[0], "    1) 2/tz");
  EXPECT_EQ(f.indexOf({5, 4}), 10);
  EXPECT_EQ(f.indexOf({5, 6}), -1);
}

TEST(Objects, FreedomNames) {
  const char* names[] = {"tx", "ty", "tz", "rx", "ry", "rz"};
  for (int d = 1; d <= 6; ++d) {
    EXPECT_EQ(Freedom::dofName(d), names[d - 1]);
    EXPECT_EQ(Freedom::dofFromName(names[d - 1]), d);
    EXPECT_EQ(Freedom::dofFromName(std::to_string(d)), d);
  }
  EXPECT_EQ(Freedom::dofFromName("TY"), 2);
  EXPECT_EQ(Freedom::dofFromName("7"), 0);
  EXPECT_EQ(Freedom::dofFromName("tw"), 0);
  EXPECT_EQ(Freedom::dofFromName(""), 0);
  EXPECT_EQ((Freedom{621010, 2}.str()), "621010/ty");
}

TEST(Objects, MatrixPrintsWhenARowFitsThePage) {
  // 10.16.3: a real (100,5) prints at pagewidth 130, a (100,20) does not,
  // but does at pagewidth 500.
  Matrix narrow(Eigen::MatrixXd::Random(100, 5));
  Matrix wide(Eigen::MatrixXd::Random(100, 20));
  std::ostringstream s;
  PrintSettings ps;
  EXPECT_TRUE(narrow.print(s, ps));
  auto l = lines(s.str());
  ASSERT_EQ(l.size(), 101u);  // column numbers + 100 rows
  for (const auto& line : l) EXPECT_LE(line.size(), 130u);
  std::ostringstream w;
  EXPECT_FALSE(wide.print(w, ps));
  EXPECT_TRUE(w.str().empty());  // nothing written when it does not fit
  ps.pageWidth = 500;
  EXPECT_TRUE(wide.print(w, ps));
  for (const auto& line : lines(w.str())) EXPECT_LE(line.size(), 500u);
  // Values: 6 significant figures, row by row.
  Eigen::MatrixXd a(2, 2);
  a << 1, -2.5, 1e-300, 3;
  auto p = lines(printed(Matrix(a)));
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[1], "    1)   1.000000e+00 -2.500000e+00");
  EXPECT_EQ(p[2], "    2)  1.000000e-300  3.000000e+00");
  Eigen::MatrixXcd c(1, 1);
  c(0, 0) = {1, -2};
  EXPECT_EQ(lines(printed(Matrix(c)))[1], "    1)  ( 1.000000e+00,-2.000000e+00)");
}

TEST(Objects, MatrixRealComplexAccess) {
  Matrix r(Eigen::MatrixXd::Identity(2, 3));
  EXPECT_FALSE(r.isComplex());
  EXPECT_EQ(r.describe(), "2 by 3 Real");
  EXPECT_THROW(r.complex(), flaps::Error);
  EXPECT_EQ(r.asComplex()(1, 1), std::complex<double>(1, 0));
  r.complexMutable()(0, 1) = {0, 2};
  EXPECT_TRUE(r.isComplex());
  EXPECT_EQ(r.describe(), "2 by 3 Complex");
  EXPECT_THROW(r.real(), flaps::Error);
  r.demoteIfReal();
  EXPECT_TRUE(r.isComplex());  // a nonzero imaginary part stays complex
  r.complexMutable()(0, 1) = {5, 0};
  r.demoteIfReal();
  ASSERT_FALSE(r.isComplex());
  EXPECT_EQ(r.real()(0, 1), 5.0);
  auto copy = r.clone();
  EXPECT_EQ(copy->describe(), "2 by 3 Real");
}

TEST(Objects, OtherKindsDescribeAndPrint) {
  IntArray ia({3, -4});
  EXPECT_EQ(ia.describe(), "2 by 1 int");
  EXPECT_EQ(printed(ia), "    1) 3\n    2) -4\n");
  Subset sub;
  sub.nodeNumbers = {1, 101, 7, 8, 9, 10};
  EXPECT_EQ(sub.describe(), "6 by 1 int");  // as the 10.20.3 catalog shows subsets
  CoordSystems cs;
  cs.systems.resize(3);
  EXPECT_EQ(cs.describe(), "3 by 1 CoordSys");
  EXPECT_EQ(lines(printed(cs))[0], "    1) 0 origin (0,0,0) axes (1,0,0) (0,1,0) (0,0,1)");
  Eigen::SparseMatrix<double> s(3, 2);
  s.insert(2, 1) = 4.0;
  SparseMatrix sm(s);
  EXPECT_EQ(sm.describe(), "3 by 2 Real sparse, 1 nonzeros");
  auto l = lines(printed(sm));
  ASSERT_EQ(l.size(), 4u);
  EXPECT_EQ(l[3], "    3)   0.000000e+00  4.000000e+00");
  Eigen::SparseMatrix<double> big(10, 1000);
  std::ostringstream o;
  EXPECT_FALSE(SparseMatrix(big).print(o, PrintSettings{}));
}

TEST(Objects, KindRegistry) {
  registerBuiltinKinds();
  for (const char* k : {"matrix", "sparse", "intarray", "nodes", "freedoms", "coordsys", "subset"})
    EXPECT_NE(findKindReader(k), nullptr) << k;
  EXPECT_EQ(findKindReader("nonesuch"), nullptr);
  // A later library adds its own kind.
  registerKind("testkind", [](flaps::xdr::Reader& in) -> std::unique_ptr<Object> {
    return std::make_unique<IntArray>(in.getInts());
  });
  ASSERT_NE(findKindReader("testkind"), nullptr);
  flaps::xdr::Writer w;
  w.putInts({9});
  flaps::xdr::Reader r(w.bytes(), "test");
  auto obj = (*findKindReader("testkind"))(r);
  EXPECT_EQ(obj->describe(), "1 by 1 int");
}
