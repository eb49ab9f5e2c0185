// Matrix ids and database selection against every example of manual 2.3,
// 10.17 and 10.20 (with the matrices those sections list).
#include <gtest/gtest.h>

#include <cstdlib>

#include "flaps/database/database.h"
#include "manual_examples.h"

using namespace flaps::db;
using namespace flaps::db::testing;

namespace {

bool same(const std::string& a, const std::string& b, int nsig = 6) {
  return MatrixId::parse(a).sameAs(MatrixId::parse(b), nsig);
}

}  // namespace

TEST(MatrixId, ParseAndCanonicalText) {
  auto id = MatrixId::parse(" genforce , aerocase=3, aerocond = 2,rfr=0,rfi=0.02,mach=0.8 ");
  EXPECT_EQ(id.name(), "genforce");
  ASSERT_EQ(id.attributes().size(), 5u);
  EXPECT_EQ(id.attributes()[1].name, "aerocond");
  EXPECT_EQ(id.attributes()[1].value, "2");
  EXPECT_FALSE(id.ellipsis());
  EXPECT_EQ(id.str(), "genforce,aerocase=3,aerocond=2,rfr=0,rfi=0.02,mach=0.8");
  EXPECT_EQ(*id.attribute("mach"), "0.8");
  EXPECT_FALSE(id.attribute("Mach"));

  auto p = MatrixId::parse("genforce,aerocond=2,...");
  EXPECT_TRUE(p.ellipsis());
  EXPECT_EQ(p.str(), "genforce,aerocond=2,...");
  // The 10.17 spelling with the ellipsis glued to the value.
  auto q = MatrixId::parse("genforce,rfi=0.02...");
  EXPECT_TRUE(q.ellipsis());
  EXPECT_EQ(*q.attribute("rfi"), "0.02");
  auto a = MatrixId::parse("id=pk");
  EXPECT_TRUE(a.name().empty());
  EXPECT_EQ(a.str(), "id=pk");
  EXPECT_EQ(MatrixId::parse("...").str(), "...");
  EXPECT_EQ(MatrixId::parse(MatrixId::parse("x,a=1,b=(1+i2),...").str()).str(), "x,a=1,b=(1+i2),...");
}

TEST(MatrixId, SyntaxErrors) {
  for (const char* bad : {"", "  ", "a,b", "a,=1", "a,x=", "a,x=1,x=2", "a,...,b=1", ",a=1",
                          "a,,b=1", "a b", "a,x y=1", "a,x=1=2", "a,x=1...,y=2"}) {
    EXPECT_THROW(MatrixId::parse(bad), flaps::Error) << "\"" << bad << "\"";
  }
  flaps::SourceLoc loc{"deck.ax", 4, 9, "print{'a,b'}", ""};
  try {
    MatrixId::parse("a,b", loc);
    FAIL();
  } catch (const flaps::Error& e) {
    EXPECT_EQ(e.where().line, 4);
    EXPECT_NE(std::string(e.what()).find("\"b\" has no value"), std::string::npos) << e.what();
  }
}

TEST(MatrixId, FloatingPointAttributesSection23) {
  // "genforce,rfi=0.01" is equivalent to "genforce,rfi=1e-2" and to "genforce,rfi=0.01000001".
  EXPECT_TRUE(same("genforce,rfi=0.01", "genforce,rfi=1e-2"));
  EXPECT_TRUE(same("genforce,rfi=0.01", "genforce,rfi=0.01000001"));
  // A difference in the 6th significant figure is a different id ...
  EXPECT_FALSE(same("genforce,rfi=0.01", "genforce,rfi=0.0100001"));
  EXPECT_FALSE(same("genforce,rfi=0.01", "genforce,rfi=0.0101"));
  // ... and with AXNSIG=8 even the 8th figure counts.
  EXPECT_FALSE(same("genforce,rfi=0.01", "genforce,rfi=0.01000001", 8));
  EXPECT_TRUE(same("genforce,rfi=0.01", "genforce,rfi=0.0100000001", 8));
  // Rounding to 6 figures: 1.000004 -> 1.00000, 1.000006 -> 1.00001.
  EXPECT_TRUE(same("x,v=1", "x,v=1.000004"));
  EXPECT_FALSE(same("x,v=1", "x,v=1.000006"));
  // Every number form of 2.4, and complex values (u+iv), (u+vi), j for i.
  for (const char* v : {"314", "314.0", "0.0314e+4", "31400.00D-2", ".314E+3"})
    EXPECT_TRUE(same("x,v=314", std::string("x,v=") + v)) << v;
  EXPECT_TRUE(same("x,s=(3.14+i6.28)", "x,s=(0.0314e+2 + i.628d+1)"));
  EXPECT_TRUE(same("x,s=(3.14+i6.28)", "x,s=(314D-2 + 0.628e+1i)"));
  EXPECT_TRUE(same("x,s=(1-j2)", "x,s=(1.0-2i)"));
  EXPECT_FALSE(same("x,s=(1+i2)", "x,s=(1-i2)"));
  EXPECT_TRUE(same("x,m=0", "x,m=0.0"));
  EXPECT_TRUE(same("x,m=-0", "x,m=0"));
  EXPECT_FALSE(same("x,m=0", "x,m=1e-300"));
  // Non-numbers compare as strings, case sensitively; strtod's extras are strings here.
  EXPECT_FALSE(same("x,id=pk", "x,id=PK"));
  EXPECT_FALSE(same("x,v=inf", "x,v=INF"));
  EXPECT_FALSE(same("x,v=0x10", "x,v=16"));
  EXPECT_FALSE(same("x,v=1e", "x,v=1"));
  // Attribute order does not matter; attribute names are case sensitive.
  EXPECT_TRUE(same("g,rfi=0.02,mach=0.8", "g,mach=0.80,rfi=2e-2"));
  EXPECT_FALSE(same("g,mach=0.8", "g,Mach=0.8"));
}

TEST(MatrixId, CaseSensitivitySection231) {
  Database db;
  fill(db, {"genforce", "Genforce", "GENFORCE"});
  EXPECT_EQ(db.entries().size(), 3u);
  EXPECT_EQ(idsOf(db.fetch("Genforce", {})), std::vector<std::string>{"Genforce"});
  EXPECT_THROW(db.fetch("genForce", {}), flaps::Error);
}

TEST(MatrixId, SignificantFiguresFromEnvironment) {
  const char* old = std::getenv("AXNSIG");
  std::string saved = old ? old : "";
  setenv("AXNSIG", "9", 1);
  EXPECT_EQ(significantFiguresFromEnvironment(), 9);
  EXPECT_EQ(Database().significantFigures(), 9);
  setenv("AXNSIG", "bad", 1);
  EXPECT_EQ(significantFiguresFromEnvironment(), 6);
  setenv("AXNSIG", "-3", 1);
  EXPECT_EQ(significantFiguresFromEnvironment(), 6);
  unsetenv("AXNSIG");
  EXPECT_EQ(significantFiguresFromEnvironment(), 6);
  if (old) setenv("AXNSIG", saved.c_str(), 1);
}

TEST(Database, EllipsisSelectionSection23) {
  Database db;
  fill(db, purgeExampleIds());
  // Matrices that must not be selected.
  fill(db, {"genforce,aerocase=3,aerocond=1,rfr=0,rfi=0.02,mach=0.8", "gaf,aerocond=2",
            "genforce"});
  auto expected = canonical(purgeExampleIds());
  EXPECT_EQ(idsOf(db.select(MatrixId::parse("genforce,aerocond=2,..."))), expected);
  // print { aerocond=2 } selects by the attribute alone, any name: gaf too.
  auto byAttr = expected;
  byAttr.push_back("gaf,aerocond=2");
  EXPECT_EQ(idsOf(db.select(MatrixId::parse("aerocond=2"))), byAttr);
  // Without an ellipsis only the exact attribute set matches.
  EXPECT_TRUE(db.select(MatrixId::parse("genforce,aerocond=2")).empty());
  EXPECT_EQ(db.select(MatrixId::parse("genforce,aerocase=4,aerocond=2,rfr=0,rfi=0.04,mach=0.8"))
                .size(), 1u);
  // Attribute order in the pattern does not matter.
  EXPECT_EQ(db.select(MatrixId::parse("genforce,mach=0.8,rfi=4e-2,rfr=0,aerocond=2,aerocase=4"))
                .size(), 1u);
}

TEST(Database, AutomaticTrailingEllipsisSection23) {
  Database db;
  fill(db, purgeExampleIds());
  // alge { gaf = 2*genforce }: "genforce" is not found as such, so every genforce is fetched.
  EXPECT_EQ(idsOf(db.fetch("genforce", {})), canonical(purgeExampleIds()));
  EXPECT_THROW(db.fetch("genforce", {}, false), flaps::Error);
  // Once a plain "genforce" exists, the exact match wins.
  fill(db, {"genforce"});
  EXPECT_EQ(idsOf(db.fetch("genforce", {})), std::vector<std::string>{"genforce"});
  // fetchOne insists on one object.
  Database db2;
  fill(db2, purgeExampleIds());
  EXPECT_THROW(db2.fetchOne("genforce", {}), flaps::Error);
  EXPECT_EQ(db2.fetchOne("genforce,aerocase=5,rfi=0.04,...", {}).id.str(),
            "genforce,aerocase=5,aerocond=2,rfr=0,rfi=0.04,mach=0.8");
  // A misspelt name gets a suggestion; the error carries the location given.
  flaps::SourceLoc loc{"deck.ax", 7, 3, "", ""};
  try {
    db2.fetch("genforse", loc);
    FAIL();
  } catch (const flaps::Error& e) {
    EXPECT_EQ(e.where().line, 7);
    EXPECT_NE(std::string(e.what()).find("did you mean \"genforce\""), std::string::npos) << e.what();
  }
}

TEST(Database, PurgeExamplesSection1017) {
  {
    Database db;
    fill(db, purgeExampleIds());
    // purge {"genforce,..."} purges all of them.
    EXPECT_EQ(db.removeMatching(MatrixId::parse("genforce,...")), 10u);
    EXPECT_TRUE(db.entries().empty());
  }
  std::vector<std::string> left;
  for (const auto& s : canonical(purgeExampleIds()))
    if (s.find("rfi=0.04") != std::string::npos) left.push_back(s);
  ASSERT_EQ(left.size(), 5u);
  for (const char* pattern : {"genforce,rfi=0.02...", "rfi=0.02"}) {
    Database db;
    fill(db, purgeExampleIds());
    EXPECT_EQ(db.removeMatching(MatrixId::parse(pattern)), 5u) << pattern;
    EXPECT_EQ(idsOf(db.entries()), left) << pattern;
  }
}

TEST(Database, SaveSelectionExamplesSection1020) {
  Database db;
  fill(db, saveExampleIds());
  ASSERT_EQ(db.entries().size(), 41u);
  // save { rfi=0.002 }
  EXPECT_EQ(idsOf(db.select(MatrixId::parse("rfi=0.002"))),
            canonical({"gaf,rfi=0.002",
                       "genforce, aerocase=1, aerocond=2,rfr=-0.01,rfi=0.002,mach=0",
                       "genforce,aerocase=1, aerocond=2,rfr=0,rfi=0.002,mach=0",
                       "genforce,aerocase=1,aerocond=2,rfr=0.01,rfi=0.002,mach=0",
                       "genforce, aerocase=2, aerocond=2,rfr=-0.01,rfi=0.002,mach=0.51",
                       "genforce,aerocase=2, aerocond=2,rfr=0,rfi=0.002,mach=0.51",
                       "genforce, aerocase=2, aerocond=2,rfr=0.01,rfi=0.002,mach=0.51"}));
  // save { "freedoms,..." }
  EXPECT_EQ(idsOf(db.select(MatrixId::parse("freedoms,..."))),
            (std::vector<std::string>{"freedoms,iset=1", "freedoms,set=1,stage=1"}));
  // print { set=10 } style: every object of a set, whatever its name.
  EXPECT_EQ(idsOf(db.select(MatrixId::parse("set=1"))),
            (std::vector<std::string>{"nodes,set=1", "freedoms,set=1,stage=1", "coordsys,set=1",
                                      "subset,set=1,id=n1", "subset,set=1,id=on2"}));
  // rfi=0 matches gaf,rfi=0 only (0.001 differs in the first figure).
  EXPECT_EQ(idsOf(db.select(MatrixId::parse("rfi=0"))), std::vector<std::string>{"gaf,rfi=0"});
  // "..." alone selects everything.
  EXPECT_EQ(db.select(MatrixId::parse("...")).size(), 41u);
  // Regular expressions over the canonical text (catalog, appendix I).
  EXPECT_EQ(db.selectRegex(std::regex("^gm[0-9]$")).size(), 4u);
  EXPECT_EQ(db.selectRegex(std::regex("mach=0\\.51")).size(), 9u);
}

TEST(Database, PutReplacesGetRemoveRename) {
  Database db;
  fill(db, {"a", "b,rfi=0.01", "c"});
  // Same id to 6 figures: replaced in place, keeping the catalog order.
  db.put(MatrixId::parse("b,rfi=1e-2"), std::make_shared<Matrix>(Eigen::MatrixXd::Zero(3, 3)));
  ASSERT_EQ(db.entries().size(), 3u);
  EXPECT_EQ(db.entries()[1].id.str(), "b,rfi=1e-2");
  EXPECT_EQ(db.getAs<Matrix>(MatrixId::parse("b,rfi=0.01000001"))->rows(), 3);
  EXPECT_EQ(db.get(MatrixId::parse("b")), nullptr);
  EXPECT_THROW(db.put(MatrixId::parse("rfi=1"), std::make_shared<IntArray>()), flaps::Error);
  EXPECT_THROW(db.put(MatrixId::parse("x,..."), std::make_shared<IntArray>()), flaps::Error);
  EXPECT_THROW(db.put(MatrixId::parse("x"), nullptr), flaps::Error);
  // rename onto an existing id replaces that object.
  auto cObj = db.get(MatrixId::parse("c"));
  db.rename(MatrixId::parse("c"), MatrixId::parse("a"));
  ASSERT_EQ(db.entries().size(), 2u);
  EXPECT_EQ(idsOf(db.entries()), (std::vector<std::string>{"b,rfi=1e-2", "a"}));
  EXPECT_EQ(db.get(MatrixId::parse("a")), cObj);
  EXPECT_THROW(db.rename(MatrixId::parse("zz"), MatrixId::parse("y")), flaps::Error);
  EXPECT_TRUE(db.remove(MatrixId::parse("a")));
  EXPECT_FALSE(db.remove(MatrixId::parse("a")));
  EXPECT_EQ(db.entries().size(), 1u);
}
