// Matrix Market: hand-written files of every layout/field/symmetry, the `% mid:` line,
// round trips and malformed files.
#include "flaps/formats/matrix_market.h"
#include "helpers.h"

using namespace ft;

TEST(MatrixMarket, CoordinateRealGeneralWithMid) {
  std::string t =
      "%%MatrixMarket matrix coordinate real general\n"
      "% mid: genforce,rfr=0,rfi=0.02\n"
      "% another comment\n"
      "3 4 4\n"
      "1 1 1.5\n"
      "3 4 -2e-3\n"
      "2 2 7\n"
      "2 2 1\n";  // duplicates are summed
  NamedMatrix m = readMatrixMarketText(t, "/tmp/x.mm");
  EXPECT_EQ(m.name, "genforce,rfr=0,rfi=0.02");
  ASSERT_TRUE(m.isSparse());
  ComplexDense d = m.toComplexDense();
  ASSERT_EQ(d.rows(), 3);
  ASSERT_EQ(d.cols(), 4);
  EXPECT_EQ(d(0, 0), 1.5);
  EXPECT_EQ(d(2, 3), -2e-3);
  EXPECT_EQ(d(1, 1), 8.0);
  EXPECT_EQ(d.cwiseAbs().sum(), 1.5 + 2e-3 + 8.0);
}

TEST(MatrixMarket, SymmetryKindsAndFields) {
  // Without a mid line the id is the base name.
  NamedMatrix s = readMatrixMarketText(
      "%%MatrixMarket matrix coordinate integer symmetric\n3 3 3\n1 1 4\n3 1 -2\n2 2 5\n", "dir/stiff.mtx");
  EXPECT_EQ(s.name, "stiff");
  RealDense ws(3, 3);
  ws << 4, 0, -2, 0, 5, 0, -2, 0, 0;
  EXPECT_EQ(s.toComplexDense().real(), ws);
  EXPECT_EQ(s.form, kSymmetric);

  NamedMatrix h = readMatrixMarketText(
      "%%MatrixMarket matrix coordinate complex hermitian\n2 2 2\n1 1 3 0\n2 1 1 -2\n", "h.mm");
  ComplexDense wh(2, 2);
  wh << 3.0, std::complex<double>(1, 2), std::complex<double>(1, -2), 0.0;
  EXPECT_EQ(h.toComplexDense(), wh);

  NamedMatrix k = readMatrixMarketText(
      "%%MatrixMarket matrix array real skew-symmetric\n3 3\n1\n2\n3\n", "k.mm");
  RealDense wk(3, 3);
  wk << 0, -1, -2, 1, 0, -3, 2, 3, 0;
  EXPECT_EQ(k.toComplexDense().real(), wk);
  EXPECT_FALSE(k.isSparse());

  NamedMatrix p = readMatrixMarketText(
      "%%MatrixMarket matrix coordinate pattern general\n2 3 2\n1 3\n2 1\n", "p.mm");
  RealDense wp(2, 3);
  wp << 0, 0, 1, 1, 0, 0;
  EXPECT_EQ(p.toComplexDense().real(), wp);

  NamedMatrix a = readMatrixMarketText(
      "%%MatrixMarket matrix array complex general\n2 1\n1.5 -1\n0 2.5e10\n", "a.mm");
  EXPECT_EQ(a.toComplexDense()(0, 0), std::complex<double>(1.5, -1));
  EXPECT_EQ(a.toComplexDense()(1, 0), std::complex<double>(0, 2.5e10));

  NamedMatrix as = readMatrixMarketText(
      "%%MatrixMarket matrix array real symmetric\n2 2\n1\n2\n3\n", "as.mm");
  RealDense was(2, 2);
  was << 1, 2, 2, 3;
  EXPECT_EQ(as.toComplexDense().real(), was);
}

TEST(MatrixMarket, RoundTripsBitExactly) {
  using O = MatrixMarketWriteOptions;
  for (bool cplx : {false, true})
    for (bool sparse : {false, true})
      for (int kind = 0; kind < 4; ++kind) {  // general, symmetric, hermitian, skew
        if (kind == 2 && !cplx) continue;
        ComplexDense z = randomEntries(5, 5, 0.6, 21 + kind);
        if (kind == 1) z = (z + z.transpose()).eval();
        if (kind == 2) z = (z + z.adjoint()).eval();
        if (kind == 3) z = (z - z.transpose()).eval();
        NamedMatrix m = make("Q1", z, cplx, sparse);
        std::string t = writeMatrixMarketText(m);
        SCOPED_TRACE(t.substr(0, 60));
        const char* names[] = {"general", "symmetric", "hermitian", "skew-symmetric"};
        EXPECT_NE(t.find(names[kind]), std::string::npos);
        EXPECT_NE(t.find("\n% mid: Q1\n"), std::string::npos);
        NamedMatrix back = readMatrixMarketText(t, "whatever.mm");
        EXPECT_EQ(back.name, "Q1");
        EXPECT_TRUE(bitEqual(back, m));
        EXPECT_EQ(back.isSparse(), sparse);
        EXPECT_EQ(writeMatrixMarketText(back), t);
      }
  // integer and pattern fields
  NamedMatrix i = make("I", ComplexDense(RealDense::Constant(2, 3, -4.0).cast<std::complex<double>>()), false, false);
  O oi;
  oi.integer = true;
  std::string ti = writeMatrixMarketText(i, oi);
  EXPECT_NE(ti.find("array integer general"), std::string::npos);
  EXPECT_TRUE(bitEqual(readMatrixMarketText(ti, "i.mm"), i));
  O op;
  op.pattern = true;
  NamedMatrix pm = make("P", randomEntries(4, 4, 0.5, 8), false, true);
  NamedMatrix pb = readMatrixMarketText(writeMatrixMarketText(pm, op), "p.mm");
  EXPECT_EQ(pb.nonZeros(), pm.nonZeros());
  NamedMatrix frac = make("F", ComplexDense::Constant(1, 1, 0.5), false, false);
  EXPECT_THROW(writeMatrixMarketText(frac, oi), flaps::Error);
}

TEST(MatrixMarket, MalformedFilesNameTheLine) {
  auto msg = [](const std::string& t) {
    try { readMatrixMarketText(t, "bad.mm"); } catch (const flaps::Error& e) { return std::string(e.what()); }
    return std::string("no error");
  };
  EXPECT_NE(msg("%%MatrixMarket matrix coordinate real general\n2 2 1\n3 1 1.0\n").find("bad.mm:3"), std::string::npos);
  EXPECT_NE(msg("%%MatrixMarket matrix coordinate real general\n2 2 2\n1 1 1.0\n").find("ends"), std::string::npos);
  EXPECT_NE(msg("%%MatrixMarket matrix coordinate real general\n2 2 999999999\n").find("more than the file"), std::string::npos);
  EXPECT_NE(msg("%%MatrixMarket matrix cube real general\n").find("bad.mm:1"), std::string::npos);
  EXPECT_NE(msg("%%MatrixMarket matrix array real symmetric\n2 3\n").find("square"), std::string::npos);
  EXPECT_NE(msg("%%MatrixMarket matrix coordinate real skew-symmetric\n2 2 1\n1 1 1\n").find("diagonal"), std::string::npos);
  EXPECT_NE(msg("%%MatrixMarket matrix array real general\n1 1\n1 2\n").find("after the last"), std::string::npos);
  EXPECT_NE(msg("%%MatrixMarket matrix coordinate real general\n2 2 1\n1 1 zz\n").find("bad.mm:3"), std::string::npos);
}

TEST(MatrixMarket, MutatedFilesNeverCrash) {
  ReadLimits lim;
  lim.maxDimension = 1 << 14;
  lim.maxDenseEntries = 1 << 14;
  for (bool sparse : {false, true}) {
    std::string good = writeMatrixMarketText(make("M", randomEntries(5, 4, 0.5, 1), true, sparse));
    mutations(good, [&](const std::string& s) { readMatrixMarketText(s, "m.mm", lim); });
  }
}
