// Damaged input never crashes: random mutations of an ABCD file and random byte damage of
// saved recipes give either a valid result or a flaps::Error, nothing else.
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "flaps/core/error.h"
#include "flaps/formats/abcd.h"
#include "flaps/parameterizations/control_law.h"
#include "flaps/parameterizations/rfa.h"
#include "flaps/parameterizations/spline.h"

using namespace flaps::parameterizations;

namespace {
const char* kLaw =
    "# small law\n1 1 1 2 1 0\nvtas\n100\n200\n1 1\n0.01\n0.02\n1\n-2.0\n1.0\n3.0\n0.5\n"
    "0\n0\n-0.01\n-1.0\n1\n1\n1 1\n0.003\n";

template <class F>
void expectOnlyFlapsErrors(F f, int& errors) {
  try {
    f();
  } catch (const flaps::Error&) {
    ++errors;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "non-flaps exception: " << e.what();
  }
}
}  // namespace

TEST(Robustness, MutatedAbcdFiles) {
  auto good = flaps::formats::parseAbcdText(kLaw, "law");
  ASSERT_EQ(good.internalDelays.size(), 1u);
  std::vector<std::string> lines;
  {
    std::istringstream in(kLaw);
    std::string l;
    while (std::getline(in, l)) lines.push_back(l);
  }
  std::mt19937 rng(99);
  const char* junk[] = {"", "x", "-1", "1e308", "1e999", "nan", "0 0", "999999999", "2", "#",
                        "1.5", "-0"};
  int errors = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    auto m = lines;
    int edits = 1 + trial % 3;
    for (int e = 0; e < edits; ++e) {
      size_t i = rng() % m.size();
      switch (rng() % 3) {
        case 0: m.erase(m.begin() + i); break;
        case 1: m.insert(m.begin() + i, m[i]); break;
        default: m[i] = junk[rng() % (sizeof junk / sizeof *junk)]; break;
      }
      if (m.empty()) m.push_back("1");
    }
    std::string text;
    for (auto& l : m) text += l + "\n";
    expectOnlyFlapsErrors(
        [&] {
          auto a = flaps::formats::parseAbcdText(text, "mutated");
          ControlLaw law(a, Eigen::MatrixXcd::Ones(a.ni, 2));
          ControlLawState st;
          st.s = cplx(0, 1);
          st.x = 150;
          st.igain = st.iphase = Eigen::VectorXd::Ones(1);
          st.ogain = st.ophase = Eigen::VectorXd::Ones(1);
          st.KE = Eigen::MatrixXcd::Ones(2, a.no);
          law.evaluate(st);
        },
        errors);
  }
  EXPECT_GT(errors, 1000);  // most mutations are caught
}

TEST(Robustness, DamagedRecipes) {
  std::vector<std::vector<uint8_t>> records;
  {
    auto ts = TensorSpline::fromPoints({"x", "y"}, {{0, 0}, {1, 0}, {0, 1}, {1, 1}},
                                       std::vector<Eigen::MatrixXcd>(4, Eigen::MatrixXcd::Ones(2, 2)),
                                       false, {AxisOptions{}, AxisOptions{}});
    flaps::xdr::Writer w;
    ts.write(w);
    records.push_back(w.take());
  }
  {
    std::vector<cplx> p{{0, 0.1}, {0, 0.2}, {0, 0.4}};
    auto a = RationalApprox::fit(p, std::vector<Eigen::MatrixXcd>(3, Eigen::MatrixXcd::Ones(1, 1)),
                                 {0.2});
    flaps::xdr::Writer w;
    a.write(w);
    records.push_back(w.take());
  }
  {
    ControlLaw law(flaps::formats::parseAbcdText(kLaw, "law"), Eigen::MatrixXcd::Ones(1, 2));
    flaps::xdr::Writer w;
    law.write(w);
    records.push_back(w.take());
  }
  std::mt19937 rng(5);
  int errors = 0;
  for (size_t k = 0; k < records.size(); ++k)
    for (int trial = 0; trial < 2000; ++trial) {
      auto b = records[k];
      int flips = 1 + trial % 4;
      for (int f = 0; f < flips; ++f) b[rng() % b.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
      if (trial % 7 == 0) b.resize(rng() % b.size());
      expectOnlyFlapsErrors(
          [&] {
            flaps::xdr::Reader r(b, "damaged");
            if (k == 0) TensorSpline::read(r).evaluate({0.5, 0.5});
            if (k == 1) RationalApprox::read(r).value(cplx(0, 0.3));
            if (k == 2) ControlLaw::read(r);
          },
          errors);
    }
  EXPECT_GT(errors, 100);
}
