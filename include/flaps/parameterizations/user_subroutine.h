// User-subroutine parameterization (manual 6.4, 10.15.3 "User-Subroutine Parameterization
// Options", appendix B): a matrix made or modified by the user's own Fortran or C++ code
// each time it is evaluated.
//
// The recipe holds the subroutine's source (so a savefile is self-contained and the code is
// compiled again, once, by the job that restores it), the nominal matrix passed in (the
// single input, itself possibly parameterized, padded with `extra` zero rows and columns;
// or zeros of the size= dimensions), the parameters and matrices the code read when the
// matrix was made, and the output datatype (the Fortran declaration, or datatype=).
//
// Derivatives with respect to the actives of the running analysis (appendix K):
//  - C++ code runs on the AD type: every value read (parval, getpar, fetch, the nominal
//    matrix) carries its gradient, so derivatives are exact.
//  - Fortran code runs on doubles. Its derivative along active a_j is taken by central
//    differences of the subroutine alone: every input it reads moves along its own exact
//    gradient, x(t) = x + t dx/da_j (parameter values from the parameter engine's AD, the
//    nominal matrix and fetched matrices from their recipes), and
//        D(h) = (A(h) - A(-h)) / 2h,   dA/da_j = (4 D(h/2) - D(h)) / 3   (Richardson),
//    with h = 1e-3 max(|a_j|, 1e-2 (max - min), 0.1) in internal units. The error is
//    O(h^4) truncation plus O(eps/h) rounding; measured against exact AD on the same law it
//    is at worst 7.8e-11 relative (tests/parameterizations/test_user_subroutine.cpp). An active
//    none of whose inputs vary costs no call; the others cost four calls each.
//
// Control-law singularities (7.8.1, B.1.5): every denominator evaluated with denom2-4 is
// recorded. Its roots are written to poles.esa (one curve per denominator of each
// subroutine, sigma and freq in external units, one row per root of each distinct set of
// coefficients) to plot with the aeroelastic modes; a characteristic exponent within 1% of a
// root is reported as a warning naming the parameter values there (again each time it comes
// ten times closer), and a denominator that vanishes to rounding, or a result that is not
// finite, is an error naming the point, so a curve cannot pass a pole silently.
//
// A crash inside the user's code (SIGSEGV, SIGBUS, SIGFPE, SIGILL) ends the job with a message
// naming the subroutine and exit status 3; savefiles already written are complete, since save
// writes a temporary file and renames it. STOP, Fortran run-time errors and C++ exceptions are
// ordinary errors of the command.
#pragma once

#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "flaps/parameterizations/parameterized.h"
#include "flaps/parameterizations/user_code.h"

namespace flaps::parameterizations {

class UserSubroutineMatrix : public ParameterizedMatrix {
 public:
  UserSubroutineMatrix() = default;
  // nominal may be null (zeros of rows x cols); with a nominal, rows/cols include `extra`.
  // datatype: forced real (false) or complex (true); unset: the Fortran declaration (C++:
  // complex, since Ad numbers are).
  UserSubroutineMatrix(UserSource source, ParameterizedPtr nominal, Eigen::Index rows, Eigen::Index cols,
                       std::optional<bool> datatype, std::string outputName);

  // Compiles and loads the code and evaluates it once at the table's current values,
  // recording the parameters it reads and, through `resolve` (a database lookup), the
  // matrices it fetches. Throws a located flaps::Error.
  using Resolver = std::function<ParameterizedPtr(const std::string& name)>;
  void prepare(const parameters::ParameterTable& table, const Resolver& resolve);

  Eigen::Index rows() const override { return rows_; }
  Eigen::Index cols() const override { return cols_; }
  std::vector<std::string> dependsOn() const override;
  std::vector<std::string> valueNames() const override { return dependsOn(); }
  ActiveDerivatives evaluate(const parameters::ParameterTable& table) const override;
  Eigen::MatrixXcd evaluateAt(const ParameterValues& values, const parameters::ParameterTable& table) const override;
  using ParameterizedMatrix::evaluateAt;

  const UserSource& source() const { return src_; }
  const std::string& entry() const { return entry_; }
  const ParameterizedPtr& nominal() const { return nominal_; }
  const std::map<std::string, ParameterizedPtr>& fetched() const { return fetched_; }

  std::string kind() const override { return "usersub"; }
  std::unique_ptr<db::Object> clone() const override { return std::make_unique<UserSubroutineMatrix>(*this); }
  void write(xdr::Writer& out) const override;
  static std::unique_ptr<db::Object> read(xdr::Reader& in);
  std::string describe() const override;
  bool print(std::ostream& out, const db::PrintSettings& settings) const override;

  // Internal: one evaluation (derivatives when values is null); `record` collects what
  // the code reads at creation.
  struct Recording;
  ActiveDerivatives run(const parameters::ParameterTable& table, const ParameterValues* values,
                        Recording* record) const;

 private:
  LoadedCode& code() const;
  const std::string& crashMessage(const LoadedCode& lc) const;

  UserSource src_;
  std::string entry_;
  ParameterizedPtr nominal_;
  Eigen::Index rows_ = 0, cols_ = 0;
  std::optional<bool> datatype_;
  std::string output_;
  std::vector<std::string> reads_;
  std::map<std::string, ParameterizedPtr> fetched_;
  mutable std::shared_ptr<LoadedCode> code_;
  mutable std::string crash_;  // what the crash handler prints
};

// Where warnings about control-law poles go: *stream when set (the job's err stream, which
// output{err=} may redirect), std::cerr otherwise.
void setUserDiagnostics(std::ostream** stream);
// Writes poles.esa now when denominators were recorded since the last write (also done at
// most once a second while evaluating, and at exit).
void flushPoles();

// Registers the "usersub" kind for restore.
void registerUserSubroutineKind();

}  // namespace flaps::parameterizations
