// Environment expansion rules: manual 2.1.1 (AXPATH), 10.3 (fuel), 10.14 (Lnv);
// decisions.md (undefined at read time -> expanded at use).
#include <gtest/gtest.h>

#include <cstdlib>

#include "commands/output.h"
#include "flaps/language/expand.h"
#include "flaps/language/options.h"
#include "flaps/language/parser.h"

using namespace flaps;
using namespace flaps::lang;

namespace {

// The value of the first option of the first command of a one-line deck.
Value firstValue(const std::string& deck) {
  Deck d = parseDeck(deck, "t.ax");
  return d.statements.at(0)->command->options.at(0).value.value();
}

Value firstKey(const std::string& deck) {
  Deck d = parseDeck(deck, "t.ax");
  return d.statements.at(0)->command->options.at(0).key;
}

// Runs each line's env option the way output does, in order, and returns $name after each.
std::vector<std::string> runEnvLines(const std::vector<std::string>& lines, const char* name) {
  std::vector<std::string> seen;
  for (const auto& l : lines) {
    // Each deck line is read when the deck is read: parse them all first.
    (void)l;
  }
  std::string deck;
  for (const auto& l : lines) deck += l + "\n";
  Deck d = parseDeck(deck, "t.ax");
  for (const auto& st : d.statements) {
    commands::applyEnvironmentAssignment(*st->command->options.at(0).value);
    const char* v = std::getenv(name);
    seen.push_back(v ? v : "<unset>");
  }
  return seen;
}

}  // namespace

TEST(Expand, LnvExampleOf10_14) {
  setenv("Lnv", "lnv", 1);
  auto seen = runEnvLines({R"(output { env="Lnv=${Lnv}a" })", R"(    output { env='Lnv=${Lnv}b' })",
                           R"(output { env="Lnv=\${Lnv}c" })"},
                          "Lnv");
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_EQ(seen[0], "lnva");
  EXPECT_EQ(seen[1], "lnvab");
  EXPECT_EQ(seen[2], "lnvc");
}

TEST(Expand, AxpathExampleOf2_1_1) {
  unsetenv("AXPATH");
  auto seen = runEnvLines({R"(output { env="AXPATH=${AXPATH}:/proj/bin" })",
                           R"(output { env='AXPATH=${AXPATH}:/proj/local/bin' })",
                           R"(output { env="AXPATH=${AXPATH}:/ots/matlab/bin" })"},
                          "AXPATH");
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_EQ(seen[0], "/proj/bin");
  EXPECT_EQ(seen[1], "/proj/bin:/proj/local/bin");
  EXPECT_EQ(seen[2], "/ots/matlab/bin");
  unsetenv("AXPATH");
}

TEST(Expand, FuelExampleOf10_3UndefinedAtReadTimeIsExpandedAtUse) {
  unsetenv("fuel");
  Deck d = parseDeck("output{environment=\"fuel=9010\"}\nstab { mass = \"AEMHH,MASSID=$fuel\" }\n"
                     "stab { mass = 'AEMHH,MASSID=$fuel' }\n",
                     "t.ax");
  const Value& dq = *d.statements[1]->command->options[0].value;
  const Value& sq = *d.statements[2]->command->options[0].value;
  EXPECT_EQ(dq.text, "AEMHH,MASSID=$fuel");  // left in place: fuel was undefined when read
  EXPECT_EQ(dq.quote, Quote::Double);
  commands::applyEnvironmentAssignment(*d.statements[0]->command->options[0].value);
  EXPECT_EQ(text(dq), "AEMHH,MASSID=9010");
  EXPECT_EQ(text(sq), "AEMHH,MASSID=9010");  // decisions.md: single quotes expand at use
  unsetenv("fuel");
}

TEST(Expand, MassmatrixExampleOf10_3BareWord) {
  unsetenv("massmatrix");
  Deck d = parseDeck("output{environment=\"massmatrix=fuelcnt\"}\nstab { mass = $massmatrix }\n", "t.ax");
  commands::applyEnvironmentAssignment(*d.statements[0]->command->options[0].value);
  EXPECT_EQ(text(*d.statements[1]->command->options[0].value), "fuelcnt");
  unsetenv("massmatrix");
}

TEST(Expand, ReadTimeInBareAndDoubleNotSingle) {
  setenv("DIR", "/home/me", 1);
  EXPECT_EQ(firstKey("import { $DIR/myfile }").text, "/home/me/myfile");
  EXPECT_EQ(firstKey("import { ${DIR}/myfile }").text, "/home/me/myfile");
  EXPECT_EQ(firstValue("import { f=\"$DIR/my file\" }").text, "/home/me/my file");
  Value sq = firstKey("import { '$DIR/myfile' }");
  EXPECT_EQ(sq.text, "$DIR/myfile");
  setenv("DIR", "/other", 1);
  EXPECT_EQ(text(sq), "/other/myfile");  // expanded when used, with the value at that time
  unsetenv("DIR");
}

TEST(Expand, DollarEscapes) {
  setenv("X", "x", 1);
  ExpandRules read;
  read.readTime = true;
  EXPECT_EQ(expandVariables("a$$b", processEnv, read), "a$$b");  // kept for use time
  EXPECT_EQ(expandAtUse("a$$X"), "a$X");                           // literal dollar
  EXPECT_EQ(expandAtUse("\\$X"), "$X");                            // in single quotes: literal
  EXPECT_EQ(expandVariables("\\$X", processEnv, read), "x");       // here-document escape
  EXPECT_EQ(expandAtUse("cost $ 5"), "cost $ 5");                  // lone dollar
  EXPECT_EQ(expandAtUse("$UNDEFINED_FLAPS_VAR/x"), "$UNDEFINED_FLAPS_VAR/x");
  EXPECT_THROW(expandAtUse("${X"), Error);
  unsetenv("X");
}

TEST(Expand, SelfReferenceDropsOnlyItsOwnSeparator) {
  ExpandRules r;
  r.assigned = "P";
  auto none = [](const std::string&) { return std::optional<std::string>(); };
  EXPECT_EQ(expandVariables("P=${P}:/a", none, r), "P=/a");
  EXPECT_EQ(expandVariables("P=/a:${P}", none, r), "P=/a");
  EXPECT_EQ(expandVariables("P=/a::/b", none, r), "P=/a::/b");  // not ours to clean up
  auto some = [](const std::string&) { return std::optional<std::string>("/q"); };
  EXPECT_EQ(expandVariables("P=${P}:/a", some, r), "P=/q:/a");
  EXPECT_EQ(assignedName("AXPATH=${AXPATH}:x"), "AXPATH");
  EXPECT_EQ(assignedName("AEMHH,MASSID=3"), "");
}
