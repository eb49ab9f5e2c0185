// The data-management commands through their run() on a Context built here:
// print, catalog, purge, rename, save, restore, import, export.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "commands/catalog.h"
#include "commands/export.h"
#include "commands/import.h"
#include "commands/print.h"
#include "commands/purge.h"
#include "commands/rename.h"
#include "commands/restore.h"
#include "commands/save.h"
#include "flaps/database/savefile.h"
#include "flaps/formats/matrix_market.h"
#include "flaps/language/parser.h"
#include "manual_examples.h"

using namespace flaps;
using namespace flaps::commands;
using flaps::db::MatrixId;
namespace fs = std::filesystem;

namespace {

struct Job {
  Context ctx;
  std::ostringstream out, err;
  fs::path dir;
  fs::path oldCwd;
  Job() {
    ctx.out = &out;
    ctx.err = &err;
    dir = fs::temp_directory_path() / ("flaps_cmd_test_" + std::to_string(::getpid()) + "_" +
                                       std::to_string(counter()++));
    fs::create_directories(dir);
    oldCwd = fs::current_path();
    fs::current_path(dir);  // savefile, automatic .mm files land here
  }
  ~Job() {
    fs::current_path(oldCwd);
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  static int& counter() {
    static int n = 0;
    return n;
  }
  std::string run(Command& c, const std::string& options) {
    lang::CommandCall call;
    call.name = c.name();
    call.options = lang::parseOptions(options, "test.ax");
    call.optionsText = options;
    out.str("");
    c.run(call, ctx);
    return out.str();
  }
  std::vector<std::string> ids() const {
    return db::testing::idsOf(ctx.database.entries());
  }
};

Eigen::MatrixXd numbered(int r, int c, double base) {
  Eigen::MatrixXd m(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) m(i, j) = base + i + 0.1 * j;
  return m;
}

}  // namespace

TEST(PrintCommand, NodesAndFreedomsExampleSection10164) {
  Job job;
  auto nodes = std::make_shared<db::Nodes>();
  for (int k = 0; k < 7; ++k) nodes->nodes.push_back({1 + k, 0, 100.0 * k, 0, 0, 1 + 2 * k});
  for (int k = 0; k < 7; ++k) nodes->nodes.push_back({101 + k, 8, 100.0 * k, 0, 0, 2 + 2 * k});
  auto fr = std::make_shared<db::Freedoms>();
  for (int node = 2; node <= 7; ++node)
    for (int dof : {3, 4, 5}) fr->freedoms.push_back({node, dof});
  job.ctx.database.put(MatrixId::parse("nodes,set=1"), nodes);
  job.ctx.database.put(MatrixId::parse("freedoms,set=1"), fr);
  job.ctx.database.put(MatrixId::parse("nodes,set=2"), nodes);
  PrintCommand print;
  std::string text = job.run(print, "set=1, nodes, freedoms");
  std::istringstream in(text);
  std::vector<std::string> l;
  for (std::string s; std::getline(in, s);) l.push_back(s);
  ASSERT_EQ(l.size(), 1u + 14 + 1 + 1 + 18 + 1) << text;
  EXPECT_EQ(l[0], "nodes,set=1 14 by 1 Node {");
  EXPECT_EQ(l[5], "    5) 5/9 (0,400,0)");
  EXPECT_EQ(l[12], "    12) 105/10 (8,400,0)");
  EXPECT_EQ(l[15], "}");
  EXPECT_EQ(l[16], "freedoms,set=1 18 by 1 Freedom {");
  EXPECT_EQ(l[17], "    1) 2/tz internal node 3");
  EXPECT_EQ(l[26], "    10) 5/tz internal node 9");
  EXPECT_EQ(l[34], "    18) 7/ry internal node 13");
  EXPECT_EQ(l[35], "}");
}

TEST(PrintCommand, WideMatricesGoToMatrixMarket) {
  Job job;
  job.ctx.database.put(MatrixId::parse("small"), std::make_shared<db::Matrix>(numbered(100, 5, 1)));
  job.ctx.database.put(MatrixId::parse("big,rfi=0.02"), std::make_shared<db::Matrix>(numbered(100, 20, 1)));
  PrintCommand print;
  std::string text = job.run(print, "small");
  EXPECT_NE(text.find("small 100 by 5 Real {"), std::string::npos);
  EXPECT_NE(text.find("  100)   1.000000e+02  1.001000e+02"), std::string::npos) << text.substr(0, 400);
  // (100,20) at pagewidth 130: Matrix Market, with the id in "% mid:", in a file whose name
  // a shell takes unquoted.
  text = job.run(print, "big");  // found through the automatic ellipsis
  EXPECT_NE(text.find("written to big_rfi_0.02.mm"), std::string::npos) << text;
  auto back = formats::readMatrixMarket("big_rfi_0.02.mm");
  EXPECT_EQ(back.name, "big,rfi=0.02");
  EXPECT_EQ(std::get<formats::RealDense>(back.data), numbered(100, 20, 1));
  // With pagewidth 500 it prints.
  job.ctx.output.pageWidth = 500;
  text = job.run(print, "big");
  EXPECT_NE(text.find("big,rfi=0.02 100 by 20 Real {"), std::string::npos);
  // o=x.mm forces Matrix Market whatever the size.
  job.run(print, "small, o=s.mm");
  EXPECT_EQ(std::get<formats::RealDense>(formats::readMatrixMarket("s.mm").data), numbered(100, 5, 1));
  // o=file.txt: the text goes there.
  job.run(print, "small, o=small.txt");
  std::ifstream f("small.txt");
  std::string first;
  std::getline(f, first);
  EXPECT_EQ(first, "small 100 by 5 Real {");
  // Errors: nothing selected; misspelt id; matview without the visualization hook.
  EXPECT_THROW(job.run(print, ""), Error);
  EXPECT_THROW(job.run(print, "nonesuch"), Error);
  EXPECT_THROW(job.run(print, "small, o=a.mm, big"), Error);
  EXPECT_THROW(job.run(print, "small, sparkle"), Error);
}

TEST(CatalogCommand, IdsAttributesAndRegularExpressions) {
  Job job;
  db::testing::fill(job.ctx.database, db::testing::saveExampleIds());
  CatalogCommand catalog;
  std::string all = job.run(catalog, "");
  EXPECT_NE(all.find("41 matrices of 41 in the database"), std::string::npos) << all;
  EXPECT_NE(all.find("gmass001"), std::string::npos);
  std::string some = job.run(catalog, "rfi=0.002");
  EXPECT_NE(some.find("7 matrices of 41"), std::string::npos) << some;
  some = job.run(catalog, "\"freedoms,...\"");
  EXPECT_NE(some.find("2 matrices of 41"), std::string::npos) << some;
  // A regular expression (appendix I): the gm matrices with one digit.
  some = job.run(catalog, "'^gm[0-9]$'");
  EXPECT_NE(some.find("4 matrices of 41"), std::string::npos) << some;
  some = job.run(catalog, "'mach=0\\.51$'");
  EXPECT_NE(some.find("9 matrices of 41"), std::string::npos) << some;
  EXPECT_NE(job.run(catalog, "nothing_like_this").find("0 matrices"), std::string::npos);
}

TEST(PurgeCommand, ExamplesSection1017) {
  auto left = [] {
    std::vector<std::string> v;
    for (const auto& s : db::testing::canonical(db::testing::purgeExampleIds()))
      if (s.find("rfi=0.04") != std::string::npos) v.push_back(s);
    return v;
  }();
  PurgeCommand purge;
  {
    Job job;
    db::testing::fill(job.ctx.database, db::testing::purgeExampleIds());
    job.run(purge, "\"genforce,...\"");
    EXPECT_TRUE(job.ctx.database.entries().empty());
  }
  for (const char* opts : {"\"genforce,rfi=0.02...\"", "rfi=0.02", "'genforce,rfi=0.02,...'"}) {
    Job job;
    db::testing::fill(job.ctx.database, db::testing::purgeExampleIds());
    job.run(purge, opts);
    EXPECT_EQ(job.ids(), left) << opts;
  }
  {
    // Several ids, separated by commas or newlines; a plain name is exact.
    Job job;
    db::testing::fill(job.ctx.database, {"a", "b", "c,x=1", "c,x=2"});
    job.run(purge, "a\n\"c,x=2\"");
    EXPECT_EQ(job.ids(), (std::vector<std::string>{"b", "c,x=1"}));
    job.run(purge, "c");  // no automatic ellipsis for purge: a warning, nothing removed
    EXPECT_EQ(job.ids().size(), 2u);
    EXPECT_NE(job.err.str().find("nothing matches c"), std::string::npos) << job.err.str();
  }
}

TEST(RenameCommand, ExamplesSection1018) {
  Job job;
  db::testing::fill(job.ctx.database, {"AEQHH,rfi=0.01,rfr=0,mach=0.8", "AEQHH,rfi=0.02,rfr=0,mach=0.8",
                                       "other,rfi=0.01"});
  RenameCommand rename;
  job.run(rename, "AEQHH to gaf");
  EXPECT_EQ(job.ids(), (std::vector<std::string>{"gaf,rfi=0.01,rfr=0,mach=0.8",
                                                 "gaf,rfi=0.02,rfr=0,mach=0.8", "other,rfi=0.01"}));
  job.run(rename, "rfi to kval");  // every id with rfi
  EXPECT_EQ(job.ids(), (std::vector<std::string>{"gaf,kval=0.01,rfr=0,mach=0.8",
                                                 "gaf,kval=0.02,rfr=0,mach=0.8", "other,kval=0.01"}));
  job.run(rename, "kval=1e-2 to kval=0.22");  // numbers compare as numbers
  EXPECT_EQ(job.ids(), (std::vector<std::string>{"gaf,kval=0.22,rfr=0,mach=0.8",
                                                 "gaf,kval=0.02,rfr=0,mach=0.8", "other,kval=0.22"}));

  // The manual's chain on one matrix: AEQHH,rfi=0.01,rfr=0,mach=0.8.
  Job j2;
  db::testing::fill(j2.ctx.database, {"AEQHH,rfi=0.01,rfr=0,mach=0.8"});
  j2.run(rename, "rfi=1e-2 to kval=0.22");
  EXPECT_EQ(j2.ids(), std::vector<std::string>{"AEQHH,kval=0.22,rfr=0,mach=0.8"});
  Job j3;
  db::testing::fill(j3.ctx.database, {"AEQHH,rfi=0.01,rfr=0,mach=0.8", "AEQHH,rfi=0.01,rfr=0,mach=0.9"});
  // Attributes left out of `new` are removed: the manual's result gf,rfi=0.01.
  j3.run(rename, "AEQHH, mach=0.8,rfr=0 to gf");
  EXPECT_EQ(j3.ids(), (std::vector<std::string>{"gf,rfi=0.01", "AEQHH,rfi=0.01,rfr=0,mach=0.9"}));
  // Quoted sides work the same.
  j3.run(rename, "\"AEQHH,mach=0.9\" to \"H,m=9\"");
  EXPECT_EQ(j3.ids(), (std::vector<std::string>{"gf,rfi=0.01", "H,rfi=0.01,rfr=0,m=9"}));
  // Errors: nothing matches; two matrices would become one; no "to".
  EXPECT_THROW(j3.run(rename, "nonesuch to x"), Error);
  EXPECT_THROW(j3.run(rename, "gf"), Error);
  Job j4;
  db::testing::fill(j4.ctx.database, {"a,x=1", "a,x=2"});
  EXPECT_THROW(j4.run(rename, "a,x to b"), Error);
  EXPECT_EQ(j4.ids(), (std::vector<std::string>{"a,x=1", "a,x=2"}));  // unchanged
  // A swap is done at once.
  Job j5;
  db::testing::fill(j5.ctx.database, {"p,s=1", "p,s=2"});
  auto first = j5.ctx.database.get(MatrixId::parse("p,s=1"));
  j5.run(rename, "s=1 to s=3");
  EXPECT_EQ(j5.ctx.database.get(MatrixId::parse("p,s=3")), first);
}

TEST(SaveRestoreCommands, ExamplesSection1019And1020) {
  Job job;
  db::testing::fill(job.ctx.database, db::testing::saveExampleIds());
  SaveCommand save;
  RestoreCommand restore;
  // save {} writes every matrix on "savefile".
  job.run(save, "");
  EXPECT_EQ(db::catalogSavefile("savefile").size(), 41u);
  // save { rfi=0.002 } replaces it with the seven matrices of the manual.
  job.run(save, "rfi=0.002");
  auto cat = db::catalogSavefile("savefile");
  ASSERT_EQ(cat.size(), 7u);
  EXPECT_EQ(cat[0].first, "gaf,rfi=0.002");
  // save { "freedoms,..." } on a named file; o= with a path.
  fs::create_directories("Apex");
  job.run(save, "\"freedoms,...\", o=Apex/fr.sf");
  cat = db::catalogSavefile("Apex/fr.sf");
  ASSERT_EQ(cat.size(), 2u);
  EXPECT_EQ(cat[1].first, "freedoms,set=1,stage=1");
  // append keeps what the file had.
  job.run(save, "gm1, o=Apex/fr.sf, append");
  EXPECT_EQ(db::catalogSavefile("Apex/fr.sf").size(), 3u);
  // restore {} reads "savefile" back, bit for bit, replacing what is there.
  Job fresh;
  fs::copy_file(job.dir / "savefile", fresh.dir / "savefile");
  fresh.run(restore, "");
  ASSERT_EQ(fresh.ctx.database.entries().size(), 7u);
  auto a = job.ctx.database.getAs<db::Matrix>(MatrixId::parse("gaf,rfi=0.002"));
  auto b = fresh.ctx.database.getAs<db::Matrix>(MatrixId::parse("gaf,rfi=2e-3"));
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->real(), b->real());
  fresh.run(restore, "./savefile");
  EXPECT_EQ(fresh.ctx.database.entries().size(), 7u);
  // A savefile that selects nothing, a missing file, a damaged file: errors.
  EXPECT_THROW(job.run(save, "nonesuch"), Error);
  EXPECT_THROW(fresh.run(restore, "no_such.sf"), Error);
  std::ofstream("junk.sf") << "not a savefile at all";  // in fresh's directory (the cwd)
  size_t before = fresh.ctx.database.entries().size();
  try {
    fresh.run(restore, "junk.sf");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("junk.sf"), std::string::npos);
    EXPECT_EQ(e.where().file, "test.ax");
  }
  EXPECT_EQ(fresh.ctx.database.entries().size(), before);
}

TEST(SaveRestoreCommands, IdPkSelection) {
  Job job;
  db::testing::fill(job.ctx.database, {"target,id=pk,n=1", "target,id=pk,n=2", "curve,id=pk",
                                       "target,id=other"});
  SaveCommand save;
  job.run(save, "id=pk, o=pk.sf");
  EXPECT_EQ(db::catalogSavefile("pk.sf").size(), 3u);
  // "target,id=pk" has no exact match: the automatic ellipsis finds both targets.
  job.run(save, "\"target,id=pk\", o=t.sf");
  auto cat = db::catalogSavefile("t.sf");
  ASSERT_EQ(cat.size(), 2u);
  EXPECT_EQ(cat[0].first, "target,id=pk,n=1");
}

TEST(ImportExportCommands, MatrixMarketRoundTrip) {
  Job job;
  Eigen::MatrixXcd c(2, 3);
  c << std::complex<double>(1, 2), 0.1, -3, std::complex<double>(0, 1e-300), 5, 6;
  job.ctx.database.put(MatrixId::parse("genforce,rfr=0,rfi=0.02"), std::make_shared<db::Matrix>(c));
  job.ctx.database.put(MatrixId::parse("k"), std::make_shared<db::Matrix>(numbered(3, 3, 1.0 / 3)));
  ExportCommand exp;
  ImportCommand imp;
  job.run(exp, "o=gf.mm, \"genforce,...\"");
  {
    std::ifstream f("gf.mm");
    std::string banner, mid;
    std::getline(f, banner);
    std::getline(f, mid);
    EXPECT_EQ(mid, "% mid: genforce,rfr=0,rfi=0.02");
  }
  Job other;
  fs::copy_file(job.dir / "gf.mm", other.dir / "gf.mm");
  other.run(imp, "gf.mm");
  auto back = other.ctx.database.getAs<db::Matrix>(MatrixId::parse("genforce,rfr=0,rfi=0.02"));
  ASSERT_TRUE(back);
  EXPECT_EQ(back->complex(), c);  // bit-exact (17 digits)
  // Without a "% mid:" line the id is the file's base name.
  std::ofstream("stiff.mm") << "%%MatrixMarket matrix array real general\n2 1\n1.5\n-2\n";
  other.run(imp, "i=stiff.mm");
  auto s = other.ctx.database.getAs<db::Matrix>(MatrixId::parse("stiff"));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->real()(1, 0), -2.0);
  // Exporting several matrices to one .mm file, non-matrices, no o=: errors.
  EXPECT_THROW(job.run(exp, "o=two.mm, k, genforce"), Error);
  EXPECT_THROW(job.run(exp, "k"), Error);
  EXPECT_THROW(other.run(imp, "missing.mm"), Error);
  // print{o=x.mm} writes the same file layout (into the cwd, other's directory).
  PrintCommand print;
  job.run(print, "k, o=k.mm");
  auto km = formats::readMatrixMarket("k.mm");
  EXPECT_EQ(km.name, "k");
  EXPECT_EQ(std::get<formats::RealDense>(km.data), numbered(3, 3, 1.0 / 3));
}
