// Format detection by extension and content, the catalog, and refused proprietary sources.
#include "flaps/formats/detect.h"
#include "flaps/formats/dmig.h"
#include "flaps/formats/matfile.h"
#include "flaps/formats/matrix_market.h"
#include "flaps/formats/op4.h"
#include "helpers.h"

using namespace ft;

TEST(Detect, ExtensionsAndNames) {
  EXPECT_EQ(formatFromExtension("a/b.OP4"), Format::Output4);
  EXPECT_EQ(formatFromExtension("x.pch"), Format::Dmig);
  EXPECT_EQ(formatFromExtension("x.mat"), Format::MatFile);
  EXPECT_EQ(formatFromExtension("x.mtx"), Format::MatrixMarket);
  EXPECT_EQ(formatFromExtension("x.unv"), Format::Universal);
  EXPECT_EQ(formatFromExtension("dir.v2/file"), Format::Unknown);
  EXPECT_EQ(formatFromName("output4"), Format::Output4);
  EXPECT_EQ(formatFromName("Matrix Market"), Format::MatrixMarket);
  EXPECT_EQ(formatFromName("matlab"), Format::MatFile);
  EXPECT_EQ(formatFromName("bap"), Format::NastranDatabase);
}

TEST(Detect, ContentWinsOverMisleadingExtension) {
  NamedMatrix m = make("KX", randomEntries(3, 3, 1.0, 1), false, false);
  struct Case { std::string file; Format want; };
  std::vector<Case> cases;
  std::string p = tempPath("really_op4.mat");
  writeText(p, writeOp4Bytes({m}));
  cases.push_back({p, Format::Output4});
  p = tempPath("binary_op4.txt");
  Op4WriteOptions bo;
  bo.binary = true;
  bo.bigEndian = true;
  writeText(p, writeOp4Bytes({m}, bo));
  cases.push_back({p, Format::Output4});
  p = tempPath("really_mm.op4");
  writeText(p, writeMatrixMarketText(m));
  cases.push_back({p, Format::MatrixMarket});
  p = tempPath("really_dmig.mm");
  writeText(p, writeDmigText({m}));
  cases.push_back({p, Format::Dmig});
  p = tempPath("really_mat.op4");
  writeMatFile(p, {m});
  cases.push_back({p, Format::MatFile});
  p = tempPath("really_mat73.dat");
  writeMatFile(p, {m}, MatWriteOptions{MatWriteOptions::Version::V73, false});
  cases.push_back({p, Format::MatFile});
  p = tempPath("really_unv.op4");
  writeText(p, "    -1\n    15\n         1         0         0         1  1.0E+00  2.0E+00  3.0E+00\n    -1\n");
  cases.push_back({p, Format::Universal});
  for (const Case& c : cases) {
    EXPECT_EQ(detectFormat(c.file), c.want) << c.file;
    auto ms = readMatrices(c.file);
    ASSERT_FALSE(ms.empty()) << c.file;
    if (c.want != Format::Universal) {
      EXPECT_TRUE(bitEqual(ms[0], m)) << c.file;
    }
  }
}

TEST(Detect, CatalogListsMatrices) {
  std::string p = tempPath("cat.op4");
  writeOp4(p, {make("KHH", randomEntries(10, 10, 1.0, 1), false, false),
               make("QHHL", randomEntries(10, 70, 1.0, 2), true, true)});
  auto c = catalog(p);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].name, "KHH");
  EXPECT_EQ(c[0].rows, 10);
  EXPECT_FALSE(c[0].complex);
  EXPECT_EQ(c[1].name, "QHHL");
  EXPECT_EQ(c[1].cols, 70);
  EXPECT_TRUE(c[1].complex);
  EXPECT_TRUE(c[1].sparse);
  EXPECT_NE(c[1].detail.find("output4"), std::string::npos);
  std::string u = tempPath("cat.unv");
  writeText(u, "    -1\n    15\n         1         0         0         1  1.0E+00  2.0E+00  3.0E+00\n    -1\n");
  ImportOptions o;
  o.set = 4;
  auto cu = catalog(u, o);
  ASSERT_EQ(cu.size(), 1u);
  EXPECT_EQ(cu[0].name, "nodes,set=4");
}

TEST(Detect, ProprietarySourcesAreRefused) {
  std::string p = tempPath("model.MASTER");
  writeText(p, "binary stuff");
  try {
    readMatrices(p);
    FAIL() << "no error";
  } catch (const flaps::Error& e) {
    EXPECT_NE(std::string(e.what()).find("not supported"), std::string::npos) << e.what();
  }
  ImportOptions o;
  o.format = Format::Elfini;
  EXPECT_THROW(readMatrices(p, o), flaps::Error);
  o.format = Format::Atlas;
  EXPECT_THROW(readMatrices(p, o), flaps::Error);
  std::string junk = tempPath("junk.xyz");
  writeText(junk, "nothing recognisable\n");
  EXPECT_THROW(readMatrices(junk), flaps::Error);
  EXPECT_THROW(readMatrices(tempPath("does_not_exist.op4")), flaps::Error);
}
