// OUTPUT4 files from an independent writer (tests/formats/op4_writer.py, Python from the format
// descriptions): MSC ASCII sparse BIGMAT and non-BIGMAT columns, and NASTRAN-95's formatted
// dialect. Every value is compared with the numbers the writer printed, and a NASTRAN-95 QHHL
// (3 x 9) feeds stab through apex exactly as the same model in Matrix Market files does.
#include <cstdlib>
#include <map>

#include "flaps/formats/op4.h"
#include "helpers.h"
#include "../stab/run_apex.h"

using namespace ft;

namespace {

struct RefMatrix {
  int64_t rows = 0, cols = 0;
  bool complex = false, single = false;
  std::map<std::pair<int64_t, int64_t>, std::complex<double>> v;  // 0-based
};

std::map<std::string, RefMatrix> readReference(const std::string& path) {
  std::map<std::string, RefMatrix> out;
  std::istringstream in(slurp(path));
  std::string line;
  RefMatrix* cur = nullptr;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::vector<std::string> tok;
    for (std::string t; ls >> t;) tok.push_back(t);
    if (tok.size() == 5 && std::isalpha(static_cast<unsigned char>(tok[0][0]))) {
      cur = &out[tok[0]];
      cur->rows = std::stoll(tok[1]);
      cur->cols = std::stoll(tok[2]);
      cur->complex = tok[3] == "1";
      cur->single = tok[4] == "1";
    } else if (tok.size() == 4 && cur) {
      cur->v[{std::stoll(tok[0]) - 1, std::stoll(tok[1]) - 1}] = {std::strtod(tok[2].c_str(), nullptr),
                                                                   std::strtod(tok[3].c_str(), nullptr)};
    }
  }
  return out;
}

// Runs the Python writer into a fresh directory; empty when Debian's python3 with numpy is absent.
std::string writeFiles(const std::string& tag) {
  if (std::system("/usr/bin/python3 -c 'import numpy' >/dev/null 2>&1") != 0) return {};
  const std::string dir = tempPath(tag);
  const std::string cmd = "/usr/bin/python3 '" FLAPS_TEST_DIR "/op4_writer.py' '" + dir + "' '" FLAPS_TEST_DIR
                          "/../../demo/typsec.ax'";
  if (std::system(cmd.c_str()) != 0) return {};
  return dir;
}

void expectMatches(const std::vector<NamedMatrix>& ms, const std::map<std::string, RefMatrix>& ref,
                   const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    auto it = std::find_if(ms.begin(), ms.end(), [&](const NamedMatrix& m) { return m.name == name; });
    ASSERT_NE(it, ms.end());
    const RefMatrix& r = ref.at(name);
    ASSERT_EQ(it->rows(), r.rows);
    ASSERT_EQ(it->cols(), r.cols);
    EXPECT_EQ(it->isComplex(), r.complex);
    EXPECT_EQ(it->precision == Precision::Single, r.single);
    ComplexDense a = it->toComplexDense();
    size_t nonzero = 0;
    for (Eigen::Index j = 0; j < a.cols(); ++j)
      for (Eigen::Index i = 0; i < a.rows(); ++i) {
        auto f = r.v.find({i, j});
        const std::complex<double> want = f == r.v.end() ? 0.0 : f->second;
        EXPECT_EQ(a(i, j), want) << "(" << i + 1 << "," << j + 1 << ")";
        nonzero += a(i, j) != 0.0;
      }
    EXPECT_GT(nonzero, 0u);
  }
}

}  // namespace

TEST(Op4Dialects, MscAsciiSparseBigmatAndNonBigmat) {
  const std::string dir = writeFiles("op4_msc");
  if (dir.empty()) GTEST_SKIP() << "/usr/bin/python3 with numpy is absent";
  auto ref = readReference(dir + "/reference.txt");
  auto ms = readOp4(dir + "/msc.op4");
  ASSERT_EQ(ms.size(), 7u);
  expectMatches(ms, ref, {"SPB", "SPBC", "SPN", "SPNC", "DNS", "SPS", "SPSC"});
  for (const char* sparse : {"SPB", "SPBC", "SPN", "SPNC", "SPS", "SPSC"})
    EXPECT_TRUE(std::find_if(ms.begin(), ms.end(), [&](const NamedMatrix& m) { return m.name == sparse; })->isSparse());
}

TEST(Op4Dialects, OurSparseTextIsWhatTheIndependentReaderExpects) {
  // The writer counts words as NASTRAN does: a real double string of 2 values is L = 4 words.
  RealSparse s(5, 1);
  s.insert(1, 0) = 1.5;
  s.insert(2, 0) = -2.0;
  NamedMatrix m;
  m.name = "S";
  m.data = s;
  Op4WriteOptions o;
  o.storage = Op4WriteOptions::Storage::Sparse;
  std::string text = writeOp4Bytes({m}, o);
  EXPECT_NE(text.find("       1       0       5\n  327682\n"), std::string::npos) << text;  // IS = 2 + 65536*5
  o.bigmat = true;
  text = writeOp4Bytes({m}, o);
  EXPECT_NE(text.find("       1       0       6\n       5       2\n"), std::string::npos) << text;
}

TEST(Op4Dialects, Nastran95FormattedFile) {
  const std::string dir = writeFiles("op4_n95");
  if (dir.empty()) GTEST_SKIP() << "/usr/bin/python3 with numpy is absent";
  auto ref = readReference(dir + "/reference.txt");
  auto ms = readOp4(dir + "/n95.op4");
  ASSERT_EQ(ms.size(), 7u);
  expectMatches(ms, ref, {"KHH", "MHH", "QHHL", "NULLCOL", "SGL", "SGLC", "SPRS"});
  EXPECT_EQ(ms[0].form, 6);  // written negated
  EXPECT_EQ(ms[2].rows(), 3);
  EXPECT_EQ(ms[2].cols(), 9);
  EXPECT_TRUE(ms[6].isSparse());
  EXPECT_TRUE(looksLikeTextOp4(slurp(dir + "/n95.op4")));
}

TEST(Op4Dialects, Nastran95CountMismatchNamesTheLine) {
  const std::string t =
      "             1            2           -2            2     BAD     \n"
      "                1               1               4\n"
      "  0.100000000D+01\n"
      "                2               1               1\n"
      "  0.000000000E+00\n";
  try {
    readOp4Bytes(t, "bad95.op4");
    FAIL() << "no error";
  } catch (const flaps::Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad95.op4:2:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("4 words (2 numbers) but 1 numbers follow"), std::string::npos) << e.what();
  }
}

TEST(Op4Dialects, Nastran95QhhlFeedsStabLikeMatrixMarket) {
  const std::string dir = writeFiles("op4_n95stab");
  if (dir.empty()) GTEST_SKIP() << "/usr/bin/python3 with numpy is absent";
  flaps::testing::ScratchDir scratch("op4_n95stab");
  const char* rfis[3] = {"0.005555555556", "0.01111111111", "0.01666666667"};
  std::ostringstream deck;
  deck << "import { \"" << dir << "/n95.op4\" }\nextract {\n";
  for (int j = 0; j < 3; ++j)
    deck << "  \"genforce,rfi=" << rfis[j] << "\" = QHHL{col=(" << 3 * j + 1 << " to " << 3 * j + 3 << ")}\n";
  deck << "}\nparam { i=genforce, o=gaf }\n";
  for (const char* f : {"mass", "stif", "gaf0", "gaf1", "gaf2"}) deck << "import { \"" << dir << "/mm/" << f << ".mtx\" }\n";
  deck << "param { i=mmgaf, o=mmg }\n"
          "stab { id=n95, mass=MHH, stif=KHH, gaf=gaf, active=(vtas, freq, growth), alt=0, vtas[0:400],\n"
          "       freq[1:20], print=nogc, target{ growth=0 } }\n"
          "stab { id=mm, mass=mmmass, stif=mmstif, gaf=mmg, active=(vtas, freq, growth), alt=0, vtas[0:400],\n"
          "       freq[1:20], print=nogc, target{ growth=0 } }\n"
          "vector<Real> v = targetValues(\"mm\", \"growth\", \"vtas\");\n"
          "cout << \"mm flutter \" << v.size() << \" \" << v[0] << endl;\n"
          "if (v.size() == 0) exit(2);\n"
          "if (!checkTarget(\"n95\", \"growth\", \"vtas\", v, 9)) exit(3);\n"
          "if (!checkTarget(\"n95\", \"growth\", \"freq\", targetValues(\"mm\", \"growth\", \"freq\"), 9)) exit(4);\n"
          "end\n";
  auto r = flaps::testing::runApex(scratch.path(), deck.str());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("mm flutter"), std::string::npos) << r.output;
}
