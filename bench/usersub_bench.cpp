// Cost of evaluating a control law with derivatives, three ways (manual 6.4, appendix K):
// the typical-section law of demo/typsec_usr.ax as a matrix-element equation (the baseline),
// as a Fortran subroutine (derivatives by Richardson central differences: 1 + 4 per varying
// active calls) and as a C++ subroutine on the AD type. Each evaluation is value plus the
// derivatives with respect to vtas, freq and growth, as stab asks for them. Prints the time
// to compile each subroutine once, then per-evaluation medians of 7 repeats and the ratios
// against the element equation.
//   build/bench/usersub_bench [evaluations per repeat, default 20000]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "flaps/parameterizations/parameterized.h"
#include "flaps/parameterizations/user_subroutine.h"
#include "flaps/parameters/table.h"

using namespace flaps;
using namespace flaps::parameterizations;
using cplx = std::complex<double>;
using Clock = std::chrono::steady_clock;

namespace {

UserSource source(UserLanguage l, const char* text) {
  UserSource s;
  s.language = l;
  s.text = text;
  s.origin.name = "law";
  s.origin.file = "bench";
  return s;
}

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

}  // namespace

int main(int argc, char** argv) {
  if (std::system("gfortran --version > /dev/null 2>&1") != 0 || std::system("g++ --version > /dev/null 2>&1") != 0) {
    std::printf("usersub_bench: gfortran or g++ missing, skipped\n");
    return 0;
  }
  const int n = argc > 1 ? std::max(1, std::atoi(argv[1])) : 20000;
  parameters::ParameterTable t;
  t.define("g(Feedback Gain)[0:3] = 1");
  t.define("vtas[0:400]");
  t.define("freq[1:20]");
  t.setActive({"vtas", "freq", "growth"});
  t.setInternalValue("vtas", 3400.0);
  t.setInternalValue("freq", 55.0);
  t.setInternalValue("growth", 0.01);
  t.evaluate({"s", "sigma", "freq", "g", "vtas"});

  Eigen::MatrixXcd k(2, 2);
  k << 4.0943668300032607, 0, 0, 5527.3952205044015;
  auto stif = std::make_shared<ParameterizedMatrix>(ParameterizedMatrix::constant(k, false));
  ParameterizedMatrix e = *stif;
  e.setComplex(true);
  e.addElementEquation({2, 2, parameters::Equation::parse("[] + g*2*8882.64*s/(s*s + 56.5487*s + 8882.64)")});

  auto none = [](const std::string&) -> ParameterizedPtr { return nullptr; };
  auto t0 = Clock::now();
  UserSubroutineMatrix f(source(UserLanguage::Fortran,
                                "      subroutine law(nr, nc, a)\n"
                                "      integer nr, nc\n"
                                "      complex a(nr, nc), s, denom3\n"
                                "      s = cmplx(parval('sigma'), parval('freq'))\n"
                                "      a(2,2) = a(2,2) + getpar('g')*2.0*8882.64*s/denom3(1.0, 56.5487, 8882.64, s)\n"
                                "      end\n"),
                         stif, 2, 2, std::nullopt, "K");
  f.prepare(t, none);
  auto t1 = Clock::now();
  UserSubroutineMatrix c(source(UserLanguage::Cpp,
                                "void law(int nr, int nc, Ad* a) {\n"
                                "  Ad s = parval(\"s\");\n"
                                "  a[1 + nr * 1] += getpar(\"g\") * 2.0 * 8882.64 * s / denom3(1.0, 56.5487, 8882.64, s);\n"
                                "}\n"),
                         stif, 2, 2, std::nullopt, "K");
  c.prepare(t, none);
  auto t2 = Clock::now();
  std::printf("compile and load once: Fortran %.2f s, C++ %.2f s\n", seconds(t0, t1), seconds(t1, t2));

  const std::vector<std::pair<const char*, const ParameterizedMatrix*>> kinds = {
      {"element equation", &e}, {"Fortran (central differences)", &f}, {"C++ (AD)", &c}};
  std::vector<double> median(kinds.size());
  double check = 0.0;
  for (size_t k2 = 0; k2 < kinds.size(); ++k2) {
    std::vector<double> runs;
    for (int r = 0; r < 7; ++r) {
      auto a = Clock::now();
      for (int i = 0; i < n; ++i) check += kinds[k2].second->evaluate(t).dActive[1](1, 1).real();
      runs.push_back(seconds(a, Clock::now()) / n);
    }
    std::sort(runs.begin(), runs.end());
    median[k2] = runs[3];
  }
  for (size_t k2 = 0; k2 < kinds.size(); ++k2)
    std::printf("%-32s median %8.2f us per evaluation (value + 3 derivatives), ratio %.2f\n", kinds[k2].first,
                1e6 * median[k2], median[k2] / median[0]);
  std::printf("(checksum %.6g)\n", check);
  return 0;
}
