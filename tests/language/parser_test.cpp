// Deck structure: commands and options (2.1, 10.1-10.3), comments, end, data blocks (2.2).
#include <gtest/gtest.h>

#include "flaps/language/options.h"
#include "flaps/language/parser.h"

using namespace flaps;
using namespace flaps::lang;

namespace {
const CommandCall& cmd(const Deck& d, size_t i) {
  EXPECT_EQ(d.statements.at(i)->kind, Stmt::Kind::Command);
  return *d.statements.at(i)->command;
}
}  // namespace

TEST(Parser, OptionsSeparatedByCommasAndNewlinesWithComments) {
  Deck d = parseDeck("stab {\n    id=pk, # neutral-stability\n# mode=1 # track mode one or...\n    mode=2 # ... track mode two\n}\n",
                     "s.ax");
  const CommandCall& c = cmd(d, 0);
  EXPECT_EQ(c.name, "stab");
  ASSERT_EQ(c.options.size(), 2u);
  EXPECT_EQ(c.options[0].key.text, "id");
  EXPECT_EQ(c.options[0].value->text, "pk");
  EXPECT_EQ(c.options[1].key.text, "mode");
  EXPECT_EQ(c.options[1].value->text, "2");
  EXPECT_EQ(c.options[1].loc.line, 4);
  EXPECT_EQ(c.options[1].loc.column, 5);
  EXPECT_EQ(c.optionsText, "    id=pk,\n    mode=2");
}

TEST(Parser, QuotesProtectCommasAndWhitespace) {
  Deck d = parseDeck("alge{ \"mass,fuel=0\" = \"AEMHH,MASSCOND=111\"\n    \"mass,fuel=10\" = \"AEMHH,MASSCOND=112\"\n"
                     "    \"mass,fuel=20\" = \"AEMHH,MASSCOND=113\"\n}",
                     "a.ax");
  const CommandCall& c = cmd(d, 0);
  ASSERT_EQ(c.options.size(), 3u);
  EXPECT_EQ(c.options[2].key.text, "mass,fuel=20");
  EXPECT_EQ(c.options[2].key.quote, Quote::Double);
  EXPECT_EQ(c.options[2].value->text, "AEMHH,MASSCOND=113");
}

TEST(Parser, OptionOptionsAfterKeywordsAndValues) {
  Deck d = parseDeck("x { AEKHH{col=(33,34 to 40)}\n node=9934{ orient=(0,0,1) }\n hingegap=0.1{ nominal=6.28 }\n"
                     " sdgc=(14,16 to 20){fwdfus(Forward Fuselage)[0:10]<HZPRS>=0.02}\n x{} }",
                     "o.ax");
  const CommandCall& c = cmd(d, 0);
  ASSERT_EQ(c.options.size(), 5u);
  EXPECT_EQ(c.options[0].key.text, "AEKHH");
  EXPECT_FALSE(c.options[0].value);
  ASSERT_EQ(c.options[0].key.options.size(), 1u);
  EXPECT_EQ(toIntList(*c.options[0].key.options[0].value), (std::vector<int64_t>{33, 34, 35, 36, 37, 38, 39, 40}));
  EXPECT_EQ(c.options[1].value->text, "9934");
  EXPECT_EQ(c.options[1].value->options[0].value->text, "(0,0,1)");
  EXPECT_EQ(c.options[2].value->options[0].key.text, "nominal");
  const Value& sdgc = *c.options[3].value;
  EXPECT_EQ(toIntList(sdgc).size(), 6u);
  ASSERT_EQ(sdgc.options.size(), 1u);
  const Option& p = sdgc.options[0];
  EXPECT_EQ(p.form, Option::Form::Parameter);
  EXPECT_EQ(p.key.text, "fwdfus(Forward Fuselage)[0:10]<HZPRS>");
  EXPECT_EQ(p.value->text, "0.02");
  EXPECT_EQ(p.rawText, "fwdfus(Forward Fuselage)[0:10]<HZPRS>=0.02");
  EXPECT_TRUE(c.options[4].key.hasOptions);
  EXPECT_TRUE(c.options[4].key.options.empty());
}

TEST(Parser, ParameterDefinitionsOf10_3) {
  Deck d = parseDeck("param { i=gstif001\n    gc = 2{freq2(Second Mode Freq) [0:10]}\n"
                     "    sdgc = 2{sdamp2(Second Mode damping)[0:0.2] = 0.01}\n}\n"
                     "extract { irulty = \"modes,set=11\"{row=621010/ty} }\n",
                     "p.ax");
  const CommandCall& c = cmd(d, 0);
  const Option& f = c.options[1].value->options.at(0);
  EXPECT_EQ(f.form, Option::Form::Parameter);
  EXPECT_EQ(f.key.text, "freq2(Second Mode Freq) [0:10]");
  EXPECT_FALSE(f.value);
  const Option& s = c.options[2].value->options.at(0);
  EXPECT_EQ(s.rawText, "sdamp2(Second Mode damping)[0:0.2] = 0.01");
  EXPECT_EQ(s.value->text, "0.01");
  const CommandCall& e = cmd(d, 1);
  EXPECT_EQ(e.options[0].value->text, "modes,set=11");
  EXPECT_EQ(e.options[0].value->options[0].value->text, "621010/ty");
}

TEST(Parser, ElementOptions) {
  Deck d = parseDeck("param { i=k, [3,5]=4.0, [1,1] = 2*freq^2 }", "e.ax");
  const CommandCall& c = cmd(d, 0);
  ASSERT_EQ(c.options.size(), 3u);
  EXPECT_EQ(c.options[1].form, Option::Form::Element);
  EXPECT_EQ(c.options[1].key.text, "3,5");
  EXPECT_EQ(c.options[1].value->text, "4.0");
  EXPECT_EQ(c.options[2].value->text, "2*freq^2");
}

TEST(Parser, EquationsKeepInnerQuotes) {
  Deck d = parseDeck("alge { x = 2*\"gaf,rfi=0.1\" + y }", "q.ax");
  EXPECT_EQ(cmd(d, 0).options[0].value->text, "2*\"gaf,rfi=0.1\" + y");
  EXPECT_EQ(cmd(d, 0).options[0].value->quote, Quote::None);
}

TEST(Parser, EndStopsTheProgramAndDataBlocksFollow) {
  Deck d = parseDeck("print { a }\nend\nthis is ignored { not parsed\nmydata {{\n1 2 3\n  }} not the end\n}}\n"
                     "junk between\nother  {{\n}}\n",
                     "d.ax");
  EXPECT_TRUE(d.sawEnd);
  ASSERT_EQ(d.statements.size(), 1u);
  ASSERT_EQ(d.blocks.size(), 2u);
  EXPECT_EQ(d.blocks[0].name, "mydata");
  EXPECT_EQ(d.blocks[0].content, "1 2 3\n  }} not the end\n");
  EXPECT_EQ(d.blocks[1].name, "other");
  EXPECT_EQ(d.blocks[1].content, "");
}

TEST(Parser, DataBlockWithoutEnd) {
  Deck d = parseDeck("import { m.mm }\nm.mm {{\n%%MatrixMarket matrix array real general\n}}\n", "d.ax");
  EXPECT_FALSE(d.sawEnd);
  ASSERT_EQ(d.blocks.size(), 1u);
  EXPECT_EQ(d.blocks[0].name, "m.mm");
}

TEST(Parser, ShellLinesAndCommandsAsExpressions) {
  Deck d = parseDeck("! ls -l | grep '^d'\nif (!restore {savefile}) {\n    restore{anothersavefile}\n}\n", "c.ax");
  ASSERT_EQ(d.statements.size(), 2u);
  EXPECT_EQ(d.statements[0]->kind, Stmt::Kind::Shell);
  EXPECT_EQ(d.statements[0]->shell, " ls -l | grep '^d'");
  const Stmt& s = *d.statements[1];
  EXPECT_EQ(s.kind, Stmt::Kind::If);
  EXPECT_EQ(s.expr->kind, Expr::Kind::Unary);
  EXPECT_EQ(s.expr->args[0]->kind, Expr::Kind::Command);
  EXPECT_EQ(s.expr->args[0]->command->options[0].key.text, "savefile");
}

TEST(Parser, CommandBraceOnNextLineAndEmptyOptions) {
  Deck d = parseDeck("catalog\n{\n}\ncatalog{}", "b.ax");
  ASSERT_EQ(d.statements.size(), 2u);
  EXPECT_TRUE(cmd(d, 0).options.empty());
  EXPECT_TRUE(cmd(d, 1).options.empty());
}

TEST(Parser, ValuesKeepInnerWhitespaceButNotOuter) {
  Deck d = parseDeck("vis { title =   My  plot   , plot = (freq, x1 to x10 by 2)\n}", "w.ax");
  EXPECT_EQ(cmd(d, 0).options[0].value->text, "My  plot");
  EXPECT_EQ(toStringList(*cmd(d, 0).options[1].value).size(), 6u);
}

TEST(Parser, MultiLineListInsideParentheses) {
  Deck d = parseDeck("stab { rset = (1 to 50,\n 61, # comment\n 62) }", "l.ax");
  EXPECT_EQ(toIntList(*cmd(d, 0).options[0].value).size(), 52u);
}

TEST(Parser, IncompleteInputIsDistinguished) {
  for (const char* t : {"stab { id=pk", "stab { id=\"pk", "if (x", "{ int i", "stab { a=(1,2", "d {{\nabc\n",
                        "cout << \"abc"})
    EXPECT_THROW(parseDeck(t, "i.ax"), IncompleteInput) << t;
  EXPECT_NO_THROW(parseDeck("stab { id=pk }", "i.ax"));
}

// Option-options inside parentheses belong to the value's text (manual 10.5 MAC example,
// 10.15.3 i=(gm1{fuel=0}, ...)).
TEST(ParserBraces, OptionOptionsInsideParenthesesStayInTheValue) {
  auto opts = flaps::lang::parseOptions("a = MAC(b{col=(1,3 to 10)}, c{col=(2,3 to 10)})\n"
                                        "i = (gm1{fuel=0}, gm2{fuel=25})",
                                        "t.ax");
  ASSERT_EQ(opts.size(), 2u);
  ASSERT_TRUE(opts[0].value);
  EXPECT_EQ(opts[0].value->text, "MAC(b{col=(1,3 to 10)}, c{col=(2,3 to 10)})");
  ASSERT_TRUE(opts[1].value);
  EXPECT_EQ(opts[1].value->text, "(gm1{fuel=0}, gm2{fuel=25})");
  EXPECT_THROW(flaps::lang::parseOptions("a = (b{col=1}", "t.ax"), flaps::Error);
}
