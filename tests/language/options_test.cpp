// Numbers (manual 2.4), lists (10.1), typed accessors and their errors.
#include <gtest/gtest.h>

#include "flaps/language/options.h"
#include "flaps/language/parser.h"

using namespace flaps;
using namespace flaps::lang;

namespace {
Value bare(const std::string& t) {
  auto opts = parseOptions("k=" + t);
  return *opts.at(0).value;
}
}  // namespace

TEST(Numbers, AllFormsOf2_4AreEqual) {
  for (const char* s : {"314", "314.0", "0.0314e+4", "31400.00D-2", ".314E+3"}) {
    auto z = parseNumber(s);
    ASSERT_TRUE(z) << s;
    EXPECT_DOUBLE_EQ(z->real(), 314.0) << s;
    EXPECT_EQ(z->imag(), 0.0) << s;
  }
}

TEST(Numbers, ComplexFormsOf2_4) {
  for (const char* s : {"(3.14+i6.28)", "(0.0314e+2 + i.628d+1)", "(314D-2 + 0.628e+1i)", "(3.14+6.28j)"}) {
    auto z = parseNumber(s);
    ASSERT_TRUE(z) << s;
    EXPECT_DOUBLE_EQ(z->real(), 3.14) << s;
    EXPECT_DOUBLE_EQ(z->imag(), 6.28) << s;
  }
  EXPECT_EQ(*parseNumber("(1-i2)"), std::complex<double>(1, -2));
  EXPECT_EQ(*parseNumber("(0+i1)"), std::complex<double>(0, 1));
  EXPECT_EQ(*parseNumber("(-2.5)"), std::complex<double>(-2.5, 0));
  EXPECT_EQ(*parseNumber("-7e-1"), std::complex<double>(-0.7, 0));
}

TEST(Numbers, RejectsNonNumbers) {
  for (const char* s : {"", "abc", "1.2.3", "e5", "(1+i2", "1+i2", "(i1+i2)", "0x10", "inf", "nan", "1e", "(,)"})
    EXPECT_FALSE(parseNumber(s)) << s;
}

TEST(Lists, IntListsOf10_1) {
  EXPECT_EQ(toIntList(bare("(77 to 89 by 3)")), (std::vector<int64_t>{77, 80, 83, 86, 89}));
  EXPECT_EQ(toIntList(bare("(77, 80, 83, 86, 89)")), (std::vector<int64_t>{77, 80, 83, 86, 89}));
  EXPECT_EQ(toIntList(bare("(14,16 to 20)")), (std::vector<int64_t>{14, 16, 17, 18, 19, 20}));
  EXPECT_EQ(toIntList(bare("(1 to 5, 61, 62)")), (std::vector<int64_t>{1, 2, 3, 4, 5, 61, 62}));
  EXPECT_EQ(toIntList(bare("7")), (std::vector<int64_t>{7}));
  EXPECT_EQ(toIntList(bare("(5 to 1 by -2)")), (std::vector<int64_t>{5, 3, 1}));
}

TEST(Lists, FloatListsOf10_1) {
  std::vector<double> a = toRealList(bare("(1.0 to 2.5 by 0.5)"));
  std::vector<double> b = toRealList(bare("(1.0, 1.5, 2.0, 2.5)"));
  ASSERT_EQ(a.size(), 4u);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_DOUBLE_EQ(a[i], b[i]);
  // A stride that is not exact in binary still reaches the end point.
  std::vector<double> c = toRealList(bare("(0 to 1 by 0.1)"));
  ASSERT_EQ(c.size(), 11u);
  EXPECT_NEAR(c.back(), 1.0, 1e-12);
}

TEST(Lists, StringListsOf10_1) {
  EXPECT_EQ(toStringList(bare("(freq, x1 to x10 by 2)")),
            (std::vector<std::string>{"freq", "x1", "x3", "x5", "x7", "x9"}));
  EXPECT_EQ(toStringList(bare("(freq, x1, x3, x5, x7, x9)")),
            (std::vector<std::string>{"freq", "x1", "x3", "x5", "x7", "x9"}));
  std::vector<std::string> ids{"AEMHH,MASSID=AAA", "AEMHH,MASSID=ACA", "AEMHH,MASSID=AEA"};
  EXPECT_EQ(toStringList(bare("(\"AEMHH,MASSID=AAA\" to \"AEMHH,MASSID=AEA\" by 2)")), ids);
  EXPECT_EQ(toStringList(bare("(\"AEMHH,MASSID=AAA\", \"AEMHH,MASSID=ACA\", \"AEMHH,MASSID=AEA\")")), ids);
  EXPECT_EQ(toStringList(bare("(freq, vtas, growth)")), (std::vector<std::string>{"freq", "vtas", "growth"}));
  EXPECT_EQ(toStringList(bare("(m08 to m11)")), (std::vector<std::string>{"m08", "m09", "m10", "m11"}));
}

TEST(Lists, StringListAsAKeywordOfPrint) {
  auto opts = parseOptions("(\"AEMHH,MASSID=AAA\" to \"AEMHH,MASSID=AEA\" by 2)");
  ASSERT_EQ(opts.size(), 1u);
  EXPECT_FALSE(opts[0].value);
  EXPECT_EQ(toStringList(opts[0].key).size(), 3u);
}

TEST(Lists, Errors) {
  EXPECT_THROW(toIntList(bare("(1 to)")), Error);
  EXPECT_THROW(toIntList(bare("(1 to 5 by 0)")), Error);
  EXPECT_THROW(toIntList(bare("(1 to 5 by -1)")), Error);
  EXPECT_THROW(toIntList(bare("(1.5)")), Error);
  EXPECT_THROW(toIntList(bare("(1 to 100000000000)")), Error);
  EXPECT_THROW(toStringList(bare("(abc to xyz)")), Error);
  try {
    toIntList(bare("(1, x, 3)"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("\"x\""), std::string::npos);
    EXPECT_EQ(e.where().column, 3);  // the value starts after "k="
  }
}

TEST(Accessors, TypedValuesAndBooleans) {
  EXPECT_EQ(toInt(bare("42")), 42);
  EXPECT_EQ(toInt(bare("4.2e1")), 42);
  EXPECT_THROW(toInt(bare("4.5")), Error);
  EXPECT_DOUBLE_EQ(toReal(bare("31400.00D-2")), 314.0);
  EXPECT_THROW(toReal(bare("(1+i1)")), Error);
  EXPECT_EQ(toComplex(bare("(1+i1)")), std::complex<double>(1, 1));
  EXPECT_TRUE(toBool(bare("yes")));
  EXPECT_FALSE(toBool(bare("Off")));
  EXPECT_THROW(toBool(bare("maybe")), Error);
}

TEST(Accessors, OptionReaderFindsMarksAndRejects) {
  Deck d = parseDeck("stab { id=pk, mas=AEMHH, nmode=4, fuel=(0,10,20), verbose }", "deck.ax");
  const CommandCall& call = *d.statements[0]->command;
  OptionReader r(call, {{"id", ""}, {"mass", ""}, {"nmode", ""}, {"fuel", ""}, {"verbose", ""}});
  EXPECT_EQ(r.getString("id", ""), "pk");
  EXPECT_EQ(r.getInt("nmode", 0), 4);
  EXPECT_EQ(r.getRealList("fuel"), (std::vector<double>{0, 10, 20}));
  EXPECT_TRUE(r.getFlag("verbose"));
  EXPECT_EQ(r.getInt("absent", -1), -1);
  ASSERT_EQ(r.unused().size(), 1u);
  try {
    r.rejectUnused();
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "unknown option 'mas' for stab; did you mean 'mass'?");
    EXPECT_EQ(e.where().file, "deck.ax");
    EXPECT_EQ(e.where().line, 1);
    EXPECT_EQ(e.where().column, 15);
  }
}

TEST(Accessors, RepeatedKeywordIsAnError) {
  Deck d = parseDeck("stab { id=a\n id=b }", "deck.ax");
  OptionReader r(*d.statements[0]->command, {{"id", ""}});
  try {
    r.getString("id");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.where().line, 2);
  }
  OptionReader r2(*d.statements[0]->command, {{"id", ""}});
  EXPECT_EQ(r2.findAll("id").size(), 2u);
}

// Issue 17.3: a literal beyond the range of a double is an error, never inf.
TEST(Numbers, OutOfRangeLiteralsAreErrors) {
  for (const char* t : {"1e400", "-1e309", "(1+i1e400)"}) {
    try {
      toComplex(bare(t));
      ADD_FAILURE() << t;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(toReal(bare("1e400")), Error);
  EXPECT_THROW(toRealList(bare("(1, 1e400)")), Error);
  EXPECT_DOUBLE_EQ(toReal(bare("1.7e308")), 1.7e308);
  // In deck expressions, at the literal's column.
  try {
    parseDeck("Real x = 2*1e400;\n", "deck.ax");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
    EXPECT_EQ(e.where().column, 12);
  }
}
