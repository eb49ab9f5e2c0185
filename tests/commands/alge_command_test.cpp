// alge, extract and merge as commands: options parsed by the deck parser,
// matrices in a real Database (manual 4.1-4.3, 10.5, 10.9, 10.13).
#include <gtest/gtest.h>

#include <sstream>

#include "commands/alge.h"
#include "commands/extract.h"
#include "commands/merge.h"
#include "flaps/language/interpreter.h"
#include "flaps/language/parser.h"

using namespace flaps;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;

namespace {

struct Job {
  commands::Context ctx;
  std::ostringstream out;
  Job() { ctx.out = &out; }

  void put(const std::string& id, MatrixXd m) {
    ctx.database.put(db::MatrixId::parse(id), std::make_shared<db::Matrix>(std::move(m)));
  }
  void putc(const std::string& id, MatrixXcd m) {
    ctx.database.put(db::MatrixId::parse(id), std::make_shared<db::Matrix>(std::move(m)));
  }
  const db::Matrix& get(const std::string& id) const {
    auto m = ctx.database.getAs<db::Matrix>(db::MatrixId::parse(id));
    if (!m) throw std::runtime_error("no matrix " + id);
    return *m;
  }
  bool has(const std::string& id) const { return ctx.database.get(db::MatrixId::parse(id)) != nullptr; }

  // Runs `name { body }` as the deck line "name { body }" (body may span lines).
  void run(const std::string& name, const std::string& body) {
    std::string deck = name + " {" + body + "}\n";
    lang::Deck d = lang::parseDeck(deck, "deck.ax");
    ASSERT_EQ(d.statements.size(), 1u);
    ASSERT_TRUE(d.statements[0]->command);
    lang::CommandCall& call = *d.statements[0]->command;
    if (name == "alge") commands::AlgeCommand().run(call, ctx);
    else if (name == "extract") commands::ExtractCommand().run(call, ctx);
    else commands::MergeCommand().run(call, ctx);
  }
  Error fault(const std::string& name, const std::string& body) {
    try {
      run(name, body);
    } catch (const Error& e) {
      return e;
    }
    ADD_FAILURE() << "no error for " << name << " {" << body << "}";
    return Error("none");
  }
};

// genforce with rfr in {0, 0.1} and rfi in {0.02, 0.04} at mach 0.8, 6 by 6,
// each a distinct well-conditioned matrix.
void addGenforce(Job& job, const std::string& name = "genforce") {
  int k = 0;
  for (const char* rfr : {"0", "0.1"})
    for (const char* rfi : {"0.02", "0.04"}) {
      MatrixXd m = MatrixXd::Identity(6, 6) * (10.0 + k);
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j)
          if (i != j) m(i, j) = 0.1 * (i + 1) + 0.01 * (j + 1) + k;
      job.put(name + ",rfr=" + rfr + ",rfi=" + rfi + ",mach=0.8", m);
      ++k;
    }
}

}  // namespace

TEST(AlgeCommand, PartialIdAppliesToEverySelectedMatrix) {
  Job job;
  addGenforce(job);
  job.run("alge", " gf = 2*\"genforce,rfr=0\"{ col=(1 to 6 by 2) } ");
  for (const char* rfi : {"0.02", "0.04"}) {
    std::string src = std::string("genforce,rfr=0,rfi=") + rfi + ",mach=0.8";
    std::string dst = std::string("gf,rfr=0,rfi=") + rfi + ",mach=0.8";
    ASSERT_TRUE(job.has(dst)) << job.out.str();
    const MatrixXd& a = job.get(src).real();
    const MatrixXd& g = job.get(dst).real();
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) EXPECT_EQ(g(i, j), (j % 2 == 0 ? 2.0 : 1.0) * a(i, j));
  }
  // rfr=0.1 was not selected.
  EXPECT_FALSE(job.has("gf,rfr=0.1,rfi=0.02,mach=0.8"));
  EXPECT_EQ(job.ctx.database.select(db::MatrixId::parse("gf,...")).size(), 2u);
}

TEST(AlgeCommand, InvertEveryGenforce) {
  // 4.1: igenforce = genforce(-1) inverts each genforce, keeping its attributes.
  Job job;
  addGenforce(job);
  job.run("alge", " igenforce = genforce(-1) ");
  auto all = job.ctx.database.select(db::MatrixId::parse("igenforce,..."));
  ASSERT_EQ(all.size(), 4u);
  for (const auto& e : all) {
    db::MatrixId src = e.id;
    db::MatrixId g("genforce");
    for (auto& a : src.attributes()) g.setAttribute(a.name, a.value);
    const MatrixXd& inv = std::dynamic_pointer_cast<db::Matrix>(e.object)->real();
    const MatrixXd& m = job.get(g.str()).real();
    EXPECT_LT((inv * m - MatrixXd::Identity(6, 6)).norm(), 1e-13) << e.id.str();
  }
}

TEST(AlgeCommand, TwoPartialIdsPairByAttributes) {
  Job job;
  addGenforce(job);
  addGenforce(job, "gaf");
  job.run("alge", " d = \"genforce,rfr=0.1\" - 2*\"gaf,rfr=0.1\" ");
  auto all = job.ctx.database.select(db::MatrixId::parse("d,..."));
  ASSERT_EQ(all.size(), 2u);
  for (const auto& e : all) {
    const MatrixXd& d = std::dynamic_pointer_cast<db::Matrix>(e.object)->real();
    std::string gen = "genforce,rfr=0.1,rfi=" + *e.id.attribute("rfi") + ",mach=0.8";
    EXPECT_LT((d + job.get(gen).real()).norm(), 1e-12) << e.id.str();  // g - 2g = -g
  }
}

TEST(AlgeCommand, ExactIdKeepsTheOutputName) {
  Job job;
  job.put("AEMHH,MASSID=OEW", MatrixXd::Identity(3, 3) * 37.4);
  job.run("alge", " scale = 1/sqrt(37.4)\n    M = scale*\"AEMHH,MASSID=OEW\"\n");
  ASSERT_TRUE(job.has("M"));
  EXPECT_NEAR(job.get("M").real()(2, 2), std::sqrt(37.4), 1e-14);
  EXPECT_NE(job.out.str().find("scale = 0.163517"), std::string::npos) << job.out.str();
}

TEST(AlgeCommand, ShouldBeZeroThroughTheDeckParser) {
  Job job;
  std::srand(3);
  job.put("Q", MatrixXd::Random(8, 5));
  job.run("alge", " shouldbezero = (Q (T)*Q)(-1)*(Q(t)*Q) - Q(-1)*Q ");
  EXPECT_LT(job.get("shouldbezero").real().cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(job.get("shouldbezero").rows(), 5);
}

TEST(AlgeCommand, QuotedExpressionsAndComplexResults) {
  Job job;
  MatrixXd b = MatrixXd::Ones(2, 2), m1(2, 1), m2(2, 1);
  m1 << 1, 2;
  m2 << 3, 4;
  job.put("b", b);
  job.put("m1", m1);
  job.put("m2", m2);
  job.run("alge", " t = \"PI*sqrt(1/3) * pow(3, .5)\"\n    a = t*b\n    c = t*t*b\n");
  EXPECT_NEAR(job.get("a").real()(0, 0), M_PI, 1e-15);
  EXPECT_NEAR(job.get("c").real()(1, 0), M_PI * M_PI, 1e-14);
  job.run("alge", " modes = \"(1+i0)*m1 + (0+i1)*m2\" ");
  ASSERT_TRUE(job.get("modes").isComplex());
  EXPECT_EQ(job.get("modes").complex()(1, 0), std::complex<double>(2, 4));
  // A matrix named G and the constant @G.
  job.put("G", b);
  job.run("alge", " a = (G+b)/@G ");
  EXPECT_NEAR(job.get("a").real()(0, 1), 2.0 / 386.0885826, 1e-17);
}

TEST(AlgeCommand, ErrorsPointIntoTheDeckLine) {
  Job job;
  job.put("A", MatrixXd::Ones(2, 3));
  job.put("AEKHH", MatrixXd::Ones(2, 2));
  // Deck line: "alge { x = A*A }": the '*' is column 13.
  Error e = job.fault("alge", " x = A*A ");
  EXPECT_NE(std::string(e.what()).find("dimension mismatch in '*'"), std::string::npos) << e.what();
  EXPECT_EQ(e.where().file, "deck.ax");
  EXPECT_EQ(e.where().line, 1);
  EXPECT_EQ(e.where().column, 13);
  EXPECT_NE(e.formatted().find("alge { x = A*A }"), std::string::npos) << e.formatted();

  e = job.fault("alge", "\n  y = 2*AEKH\n");
  EXPECT_NE(std::string(e.what()).find("did you mean 'AEKHH'?"), std::string::npos) << e.what();
  EXPECT_EQ(e.where().line, 2);
  EXPECT_EQ(e.where().column, 9);

  e = job.fault("alge", " z = (AEKHH - AEKHH)(-1) ");
  EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
  EXPECT_EQ(e.where().column, 27);
}

// AEKHH(i,j) = 100 i + j (1-based), so every extracted element names itself.
MatrixXd numbered(int n, int m) {
  MatrixXd a(n, m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) a(i, j) = 100.0 * (i + 1) + (j + 1);
  return a;
}

TEST(ExtractCommand, ExamplesOf1093) {
  Job job;
  job.put("AEKHH", numbered(12, 12));
  job.run("extract", " a = AEKHH{ rows=(1 to 10 by 2), col=(1 to 10 by 2)} ");
  const MatrixXd& a = job.get("a").real();
  ASSERT_EQ(a.rows(), 5);
  ASSERT_EQ(a.cols(), 5);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) EXPECT_EQ(a(i, j), 100.0 * (2 * i + 1) + (2 * j + 1));
  job.run("extract", " b = AEKHH{ rset=(1 to 10 by 2) } ");
  EXPECT_EQ(job.get("b").real(), a);
  job.run("extract", " d = AEKHH{diag} ");
  ASSERT_EQ(job.get("d").rows(), 12);
  ASSERT_EQ(job.get("d").cols(), 1);
  EXPECT_EQ(job.get("d").real()(6, 0), 707.0);

  // Node/freedom rows from the freedoms of set 33.
  auto f = std::make_shared<db::Freedoms>();
  for (int64_t node : {1011, 2021, 3021})
    for (int dof = 1; dof <= 6; ++dof) f->freedoms.push_back({node, dof});
  job.ctx.database.put(db::MatrixId::parse("freedoms,set=33"), f);
  job.put("modes,set=33", numbered(18, 4));
  job.run("extract", " a = \"modes,set=33\"{rows=(2021/tx, 2021/2, 3021/1, 3021/ty)} ");
  const MatrixXd& m = job.get("a").real();
  ASSERT_EQ(m.rows(), 4);
  ASSERT_EQ(m.cols(), 4);
  // 2021/tx is freedom 7, 2021/ty 8, 3021/tx 13, 3021/ty 14.
  EXPECT_EQ(m(0, 0), 701.0);
  EXPECT_EQ(m(1, 3), 804.0);
  EXPECT_EQ(m(2, 1), 1302.0);
  EXPECT_EQ(m(3, 2), 1403.0);

  // gaf at rfi=0.02: diagonals 191..196 of a 200 by 200 matrix.
  job.put("gaf,rfi=0.02", numbered(200, 200));
  job.put("gaf,rfi=0.04", MatrixXd::Zero(200, 200));
  job.run("extract", " a = gaf{rfi=0.02, diag=(191 to 196)} ");
  ASSERT_EQ(job.get("a").rows(), 6);
  ASSERT_EQ(job.get("a").cols(), 1);
  EXPECT_EQ(job.get("a").real()(5, 0), 19600.0 + 196.0);

  job.run("extract", "\n    a = identity{col=3, size=10}\n    b = I{col=4, size=10}\n    c = I{col=6}\n    size = 10\n");
  for (auto [name, k] : {std::pair{"a", 3}, {"b", 4}, {"c", 6}}) {
    const MatrixXd& v = job.get(name).real();
    ASSERT_EQ(v.rows(), 10);
    ASSERT_EQ(v.cols(), 1);
    EXPECT_EQ(v.sum(), 1.0);
    EXPECT_EQ(v(k - 1, 0), 1.0) << name;
  }
}

TEST(ExtractCommand, ZerosEsetAndPartialIds) {
  Job job;
  job.put("K", numbered(4, 4));
  job.run("extract", " z = K{rows=(2, 0, 4), col=(0, 1)} ");
  MatrixXd expect(3, 2);
  expect << 0, 201, 0, 0, 0, 401;
  EXPECT_EQ(job.get("z").real(), expect);
  job.run("extract", " e = K{eset=(1, 3)} ");
  MatrixXd e(2, 2);
  e << 202, 204, 402, 404;
  EXPECT_EQ(job.get("e").real(), e);
  addGenforce(job);
  job.run("extract", " g = \"genforce,rfr=0\"{diag=(1, 6)} ");
  EXPECT_TRUE(job.has("g,rfr=0,rfi=0.02,mach=0.8"));
  EXPECT_TRUE(job.has("g,rfr=0,rfi=0.04,mach=0.8"));
  EXPECT_EQ(job.get("g,rfr=0,rfi=0.04,mach=0.8").real()(1, 0), 11.0);
  // Complex stays complex.
  MatrixXcd c = numbered(3, 3).cast<std::complex<double>>() * std::complex<double>(0, 1);
  job.putc("C", c);
  job.run("extract", " cc = C{col=2} ");
  ASSERT_TRUE(job.get("cc").isComplex());
  EXPECT_EQ(job.get("cc").complex()(2, 0), std::complex<double>(0, 302));
}

TEST(ExtractCommand, Errors) {
  Job job;
  job.put("K", numbered(4, 4));
  job.put("R", numbered(4, 3));
  Error e = job.fault("extract", " a = K{rows=(1, 5)} ");
  EXPECT_NE(std::string(e.what()).find("row 5 is outside 1..4"), std::string::npos) << e.what();
  EXPECT_EQ(e.where().line, 1);
  e = job.fault("extract", " a = R{rset=(1,2)} ");
  EXPECT_NE(std::string(e.what()).find("square"), std::string::npos) << e.what();
  e = job.fault("extract", " a = K{rows=(2021/tx)} ");
  EXPECT_NE(std::string(e.what()).find("set="), std::string::npos) << e.what();
  e = job.fault("extract", " a = K{rows=(1), diag} ");
  EXPECT_NE(std::string(e.what()).find("one of"), std::string::npos) << e.what();
  e = job.fault("extract", " a = I{col=2} ");
  EXPECT_NE(std::string(e.what()).find("size"), std::string::npos) << e.what();
  e = job.fault("extract", " a = Kx{col=2} ");
  EXPECT_NE(std::string(e.what()).find("did you mean"), std::string::npos) << e.what();
  e = job.fault("extract", " a = K{rows=(2021/tq)}, set=1 ");
  EXPECT_NE(std::string(e.what()).find("not node/freedom"), std::string::npos) << e.what();
}

TEST(MergeCommand, RowsColumnsAndZeros) {
  Job job;
  MatrixXd tya = numbered(1, 193), rza = 2 * numbered(1, 193), rxa = 3 * numbered(2, 193);
  job.put("tya", tya);
  job.put("rza", rza);
  job.put("rxa", rxa);
  job.run("merge", "psi{rows=(tya, rza, rxa) }");
  const MatrixXd& psi = job.get("psi").real();
  ASSERT_EQ(psi.rows(), 4);
  ASSERT_EQ(psi.cols(), 193);
  EXPECT_EQ(psi.row(0), tya.row(0));
  EXPECT_EQ(psi.row(1), rza.row(0));
  EXPECT_EQ(psi.bottomRows(2), rxa);
  // The list as the manual prints it (rxa twice) stacks 1+1+2+2 rows.
  job.run("merge", "psi{rows=(tya, rza, rxa, rxa) }");
  EXPECT_EQ(job.get("psi").rows(), 6);

  job.put("a", numbered(3, 2));
  job.putc("b", numbered(3, 1).cast<std::complex<double>>() * std::complex<double>(0, 1));
  job.run("merge", "c{col=(a, 0, b)}");
  const db::Matrix& c = job.get("c");
  ASSERT_TRUE(c.isComplex());
  ASSERT_EQ(c.cols(), 4);
  EXPECT_EQ(c.complex()(2, 1), std::complex<double>(302, 0));
  EXPECT_EQ(c.complex()(1, 2), std::complex<double>(0, 0));
  EXPECT_EQ(c.complex()(1, 3), std::complex<double>(0, 201));

  auto n1 = std::make_shared<db::Nodes>(), n2 = std::make_shared<db::Nodes>();
  n1->nodes.push_back({1, 0, 0, 0, 0});
  n2->nodes.push_back({2, 1, 0, 0, 0});
  job.ctx.database.put(db::MatrixId::parse("n1"), n1);
  job.ctx.database.put(db::MatrixId::parse("n2"), n2);
  job.run("merge", "n{rows=(n1, n2)}");
  auto n = job.ctx.database.getAs<db::Nodes>(db::MatrixId::parse("n"));
  ASSERT_TRUE(n);
  ASSERT_EQ(n->nodes.size(), 2u);
  EXPECT_EQ(n->nodes[1].number, 2);
}

TEST(MergeCommand, Errors) {
  Job job;
  job.put("a", numbered(3, 2));
  job.put("b", numbered(2, 3));
  Error e = job.fault("merge", "c{rows=(a, b)}");
  EXPECT_NE(std::string(e.what()).find("same number of columns"), std::string::npos) << e.what();
  e = job.fault("merge", "c{rows=(a), col=(a)}");
  EXPECT_NE(std::string(e.what()).find("not both"), std::string::npos) << e.what();
  e = job.fault("merge", "c{rowz=(a)}");
  EXPECT_NE(std::string(e.what()).find("did you mean 'rows'?"), std::string::npos) << e.what();
  e = job.fault("merge", "c{rows=(a, x)}");
  EXPECT_NE(std::string(e.what()).find("no matrix"), std::string::npos) << e.what();
  auto n1 = std::make_shared<db::Nodes>();
  job.ctx.database.put(db::MatrixId::parse("n1"), n1);
  e = job.fault("merge", "c{col=(n1, n1)}");
  EXPECT_NE(std::string(e.what()).find("by rows only"), std::string::npos) << e.what();
}

TEST(AlgeCommand, QuotedMacThroughTheDeckParser) {
  // 10.5's MAC example, quoted so that the deck parser keeps it whole.
  Job job;
  MatrixXd b = numbered(4, 10), c = numbered(4, 10);
  job.put("b", b);
  job.put("c", c);
  job.run("alge", " a = \"MAC(b{col=(1,3 to 10)}, c{col=(2,3 to 10)})\" ");
  const MatrixXd& a = job.get("a").real();
  ASSERT_EQ(a.rows(), 9);
  ASSERT_EQ(a.cols(), 9);
  // Reference: the MAC formula on the selected columns, written out.
  std::vector<int> cb = {1, 3, 4, 5, 6, 7, 8, 9, 10}, cc = {2, 3, 4, 5, 6, 7, 8, 9, 10};
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j) {
      Eigen::VectorXd x = b.col(cb[i] - 1), y = c.col(cc[j] - 1);
      double ref = std::pow(x.dot(y), 2) / (x.dot(x) * y.dot(y));
      EXPECT_NEAR(a(i, j), ref, 1e-14);
    }
  EXPECT_NEAR(a(1, 1), 1.0, 1e-15);  // column 3 of b against column 3 of c
}

TEST(AlgeCommand, DeckFunctionsReadMatrices) {
  Job job;
  MatrixXcd z(2, 2);
  z << std::complex<double>(1, 2), 3, std::complex<double>(0, -4), 0;
  job.putc("z", z);
  commands::registerMatrixFunctions();
  auto call = [&](const std::string& f, std::vector<lang::RtValue> args) {
    lang::FunctionCall c;
    c.name = f;
    c.args = std::move(args);
    c.host = &job.ctx;
    const lang::Function* fn = lang::FunctionRegistry::instance().find(f);
    if (!fn) throw std::runtime_error("no function " + f);
    return (*fn)(c);
  };
  EXPECT_EQ(std::get<double>(call("element", {std::string("z"), int64_t{1}, int64_t{1}})), 1.0);
  EXPECT_EQ(std::get<double>(call("imagElement", {std::string("z"), int64_t{2}, int64_t{1}})), -4.0);
  EXPECT_DOUBLE_EQ(std::get<double>(call("matrixNorm", {std::string("z")})), std::sqrt(1 + 4 + 9 + 16.0));
  EXPECT_EQ(std::get<int64_t>(call("matrixRows", {std::string("z")})), 2);
  EXPECT_THROW(call("element", {std::string("z"), int64_t{3}, int64_t{1}}), Error);
  EXPECT_THROW(call("matrixNorm", {std::string("nothere")}), Error);
}

TEST(AlgeCommand, EnvironmentVariablesInEquations) {
  Job job;
  job.put("b", MatrixXd::Ones(2, 2));
  ::setenv("FLAPS_ALGE_TEST_SCALE", "4", 1);
  job.run("alge", " a = $FLAPS_ALGE_TEST_SCALE*b ");
  EXPECT_EQ(job.get("a").real()(1, 1), 4.0);
  job.run("alge", " a = '$FLAPS_ALGE_TEST_SCALE*b' ");
  EXPECT_EQ(job.get("a").real()(0, 1), 4.0);
  ::unsetenv("FLAPS_ALGE_TEST_SCALE");
}

// Issue 17.3: out-of-range literals are errors at their column; a result with inf or nan
// entries from finite operands is an error, not a stored matrix.
TEST(AlgeCommand, OutOfRangeLiteralsAndNonFiniteResults) {
  Job job;
  job.put("B", MatrixXd::Ones(2, 2));
  // Deck line "alge { a = 1e400*I{size=2} }": the literal starts at column 12.
  Error e = job.fault("alge", " a = 1e400*I{size=2} ");
  EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
  EXPECT_EQ(e.where().column, 12);
  EXPECT_FALSE(job.has("a"));
  e = job.fault("alge", " c = 1e200*B*1e200 ");
  EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("(1,1)"), std::string::npos) << e.what();
  EXPECT_FALSE(job.has("c"));
  job.run("alge", " d = 1e200*B*1e100 ");
  EXPECT_DOUBLE_EQ(job.get("d").real()(1, 1), 1e300);
}
