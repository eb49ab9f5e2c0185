// MAT-files: a v5 file built byte by byte from the published layout, round trips through
// v5 (plain and compressed) and v7.3, and damaged files.
#include "flaps/formats/matfile.h"
#include <algorithm>

#include "helpers.h"

using namespace ft;

namespace {

// Little-endian v5 element writer: tag (type, byte count), data, padding to 8 bytes.
struct Mat5 {
  std::string b;
  void u32(uint32_t v, std::string& s) { for (int k = 0; k < 4; ++k) s += char((v >> (8 * k)) & 0xff); }
  std::string element(uint32_t type, const std::string& data) {
    std::string e;
    u32(type, e);
    u32(uint32_t(data.size()), e);
    e += data;
    while (e.size() % 8) e += '\0';
    return e;
  }
  std::string doubles(std::initializer_list<double> v) {
    std::string s;
    for (double x : v) { char c[8]; std::memcpy(c, &x, 8); s.append(c, 8); }
    return s;
  }
  // A real or complex double matrix, column major.
  std::string matrix(const std::string& name, int r, int c, std::initializer_list<double> re,
                     std::initializer_list<double> im = {}) {
    std::string flags, dims, body;
    u32(6u | (im.size() ? 0x0800u : 0u), flags);  // mxDOUBLE_CLASS, complex bit
    u32(0, flags);
    u32(uint32_t(r), dims);
    u32(uint32_t(c), dims);
    body = element(6, flags) + element(5, dims) + element(1, name) + element(9, doubles(re));
    if (im.size()) body += element(9, doubles(im));
    return element(14, body);
  }
  std::string header() {
    std::string h = "MATLAB 5.0 MAT-file, hand made for the Flaps tests";
    h.resize(116, ' ');
    h += std::string(8, '\0');
    h += char(0x00); h += char(0x01);  // version 0x0100, little endian
    h += "IM";
    return h;
  }
};

}  // namespace

TEST(MatFile, ReadsHandBuiltV5File) {
  Mat5 m;
  std::string file = m.header() + m.matrix("KHH", 2, 2, {1.0, 2.0, 3.0, -4.5}) +
                     m.matrix("QC", 1, 2, {0.5, 1e-300}, {-1.0, 7.0});
  std::string path = tempPath("hand.mat");
  writeText(path, file);
  auto ms = readMatFile(path);
  ASSERT_EQ(ms.size(), 2u);
  EXPECT_EQ(ms[0].name, "KHH");
  RealDense k(2, 2);
  k << 1.0, 3.0, 2.0, -4.5;
  EXPECT_EQ(std::get<RealDense>(ms[0].data), k);
  ASSERT_TRUE(ms[1].isComplex());
  EXPECT_EQ(ms[1].toComplexDense()(0, 0), std::complex<double>(0.5, -1.0));
  EXPECT_EQ(ms[1].toComplexDense()(0, 1), std::complex<double>(1e-300, 7.0));
}

TEST(MatFile, RoundTripsEveryKindBitExactly) {
  using V = MatWriteOptions::Version;
  for (V ver : {V::V5, V::V73})
    for (bool compress : {false, true}) {
      if (ver == V::V73 && compress) continue;
      std::vector<NamedMatrix> in{make("KHH", randomEntries(4, 3, 1.0, 1), false, false),
                                  make("QHH", randomEntries(3, 3, 1.0, 2), true, false),
                                  make("SPR", randomEntries(6, 5, 0.3, 3), false, true),
                                  make("SPC", randomEntries(5, 6, 0.3, 4), true, true),
                                  make("SGL", randomEntries(2, 2, 1.0, 5), false, false, Precision::Single),
                                  make("EMPTYSP", ComplexDense::Zero(3, 2), false, true)};
      MatWriteOptions o;
      o.version = ver;
      o.compress = compress;
      std::string path = tempPath("rt.mat");
      writeMatFile(path, in, o);
      std::string bytes = slurp(path);
      if (ver == V::V5) {
        EXPECT_EQ(bytes.substr(0, 10), "MATLAB 5.0");
        EXPECT_EQ(bytes.substr(126, 2), "IM");
        EXPECT_EQ(uint8_t(bytes[128]), compress ? 15 : 14);  // miCOMPRESSED or miMATRIX
      } else {
        EXPECT_EQ(bytes.substr(512, 4), "\x89HDF");
      }
      auto out = readMatFile(path);
      ASSERT_EQ(out.size(), in.size());
      // HDF5 (v7.3) lists variables in name order, v5 in file order.
      if (ver == V::V73) {
        auto byName = [](const NamedMatrix& a, const NamedMatrix& b) { return a.name < b.name; };
        std::sort(in.begin(), in.end(), byName);
        std::sort(out.begin(), out.end(), byName);
      }
      for (size_t k = 0; k < in.size(); ++k) {
        SCOPED_TRACE(in[k].name + (ver == V::V73 ? " v7.3" : compress ? " v5z" : " v5"));
        EXPECT_EQ(out[k].name, in[k].name);
        EXPECT_TRUE(bitEqual(out[k], in[k]));
        EXPECT_EQ(out[k].isSparse(), in[k].isSparse());
        EXPECT_EQ(out[k].precision, in[k].precision);
      }
    }
}

TEST(MatFile, NamesBecomeIdentifiers) {
  EXPECT_EQ(matlabName("genforce,rfr=0"), "genforce_rfr_0");
  EXPECT_EQ(matlabName("2x"), "m_2x");
  std::string path = tempPath("names.mat");
  writeMatFile(path, {make("gaf,rfi=0.1", ComplexDense::Ones(1, 1), false, false)});
  EXPECT_EQ(readMatFile(path)[0].name, "gaf_rfi_0_1");
  EXPECT_THROW(writeMatFile(path, {make("a,b", ComplexDense::Ones(1, 1), false, false),
                                   make("a=b", ComplexDense::Ones(1, 1), false, false)}),
               flaps::Error);
}

TEST(MatFile, DamagedFilesGiveErrors) {
  std::string path = tempPath("bad.mat");
  writeText(path, "this is not a mat file at all, just some text that is long enough to fill a header "
                  "of one hundred and twenty-eight bytes.............................................");
  EXPECT_THROW(readMatFile(path), flaps::Error);
  EXPECT_THROW(readMatFile(tempPath("missing.mat")), flaps::Error);
  // Truncations of a valid file: an error or fewer matrices, never a crash.
  std::string good = tempPath("good.mat");
  writeMatFile(good, {make("A", randomEntries(5, 5, 1.0, 1), true, false)}, MatWriteOptions{MatWriteOptions::Version::V5, false});
  std::string bytes = slurp(good);
  for (size_t n : {0ul, 100ul, 128ul, 140ul, 200ul, bytes.size() - 8}) {
    writeText(path, bytes.substr(0, n));
    try {
      auto ms = readMatFile(path);
      EXPECT_TRUE(ms.empty()) << n;
    } catch (const flaps::Error&) {
    }
  }
}

namespace {
std::string v4Record(int32_t mopt, int32_t rows, int32_t cols, const std::string& name, const std::vector<double>& v) {
  std::string b;
  auto put = [&](int32_t x) { b.append(reinterpret_cast<const char*>(&x), 4); };  // little-endian host
  put(mopt); put(rows); put(cols); put(0); put(int32_t(name.size() + 1));
  b += name;
  b += '\0';
  b.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
  return b;
}
}  // namespace

TEST(MatFile, LevelFourFilesAreCheckedBeforeLibmatio) {
  // A valid level 4 file reads.
  std::string path = tempPath("v4.mat");
  writeText(path, v4Record(0, 2, 1, "A", {1.5, -2.0}));
  auto ms = readMatFile(path);
  ASSERT_EQ(ms.size(), 1u);
  EXPECT_EQ(ms[0].name, "A");
  EXPECT_EQ(ms[0].toComplexDense()(1, 0), -2.0);
  // fuzz_matfile's timeout: 28 bytes whose level 4 header announces a ~1.9 GB name; libmatio
  // allocated and cleared it. Now an error naming the counts, at once.
  const unsigned char fuzz[28] = {0x0a, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
                                  0, 0, 'r', 'r', 'r', 'r', 'r', 'r', 'r', 'r', 'r', 0};
  writeText(path, std::string(reinterpret_cast<const char*>(fuzz), sizeof fuzz));
  try {
    readMatFile(path);
    FAIL() << "no error";
  } catch (const flaps::Error& e) {
    EXPECT_NE(std::string(e.what()).find("bytes follow"), std::string::npos) << e.what();
  }
  // Data running past the end, and a second record's garbage header.
  writeText(path, v4Record(0, 3, 1, "A", {1.5, -2.0}));
  EXPECT_THROW(readMatFile(path), flaps::Error);
  writeText(path, v4Record(0, 2, 1, "A", {1.5, -2.0}) + std::string(24, '\x7f'));
  EXPECT_THROW(readMatFile(path), flaps::Error);
}
