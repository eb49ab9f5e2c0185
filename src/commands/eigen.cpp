// eigen: see eigen.h and docs/eigen.md.
#include "commands/eigen.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

#include "commands/nodal_inputs.h"
#include "flaps/core/error.h"
#include "flaps/structures/eigen.h"

namespace flaps::commands {

using Eigen::Index;
using Eigen::MatrixXd;

namespace {

// Hz to (rad/s)^2 keeping the sign (a negative shift lies below zero).
double lambdaOfHz(double f) { return (f < 0 ? -1 : 1) * std::pow(2 * M_PI * f, 2); }

std::string g(double v, int prec = 8) {
  std::ostringstream s;
  s << std::setprecision(prec) << v;
  return s.str();
}

struct Outputs {
  std::optional<std::string> set;
  std::string modes, freqs, gm, gk, roots, loads;
};

Outputs outputs(lang::OptionReader& opts) {
  Outputs o;
  o.set = opts.getString("set");
  o.modes = withSet(opts.getString("o", "modes"), o.set);
  o.freqs = withSet(opts.getString("freqs", "freqs"), o.set);
  o.gm = withSet(opts.getString("gm", "gm"), o.set);
  o.gk = withSet(opts.getString("gk", "gk"), o.set);
  o.roots = withSet(opts.getString("roots", "roots"), o.set);
  o.loads = withSet(opts.getString("loads", "loads"), o.set);
  return o;
}

void put(Context& ctx, const std::string& id, db::ObjectPtr obj) {
  *ctx.out << "  " << id << ": " << obj->describe() << '\n';
  ctx.database.put(db::MatrixId::parse(id), std::move(obj));
}

// The freedoms of set=N (when stored) must match the matrices.
void checkFreedoms(const std::optional<std::string>& set, Index n, const std::string& kId, Context& ctx, const SourceLoc& loc) {
  if (!set) return;
  const auto found = ctx.database.select(db::MatrixId::parse("freedoms,set=" + *set, loc));
  if (found.empty()) return;
  // A freedoms object, or a matrix (node, component) as decks write them.
  Index count = -1;
  if (auto f = std::dynamic_pointer_cast<const db::Freedoms>(found.front().object)) count = Index(f->freedoms.size());
  else if (auto m = std::dynamic_pointer_cast<const db::Matrix>(found.front().object); m && m->cols() == 2) count = m->rows();
  if (count >= 0 && count != n)
    throw Error("eigen: the stiffness '" + kId + "' has " + std::to_string(n) + " freedoms but freedoms,set=" + *set + " lists " +
                    std::to_string(count) + ": the matrices do not belong to this nodal set",
                loc);
}

// Phi' A Phi of every matrix the pattern selects (e.g. the aerodynamic matrices
// genforce,rfi=... of alge4), stored under a new name with the same attributes.
void reduceMatrices(const lang::Value& pattern, std::string newName, const MatrixXd& phi, Context& ctx) {
  const auto found = ctx.database.fetch(lang::text(pattern), pattern.loc, true);
  const Eigen::MatrixXcd pc = phi.cast<std::complex<double>>();
  *ctx.out << "eigen: " << found.size() << " matri" << (found.size() == 1 ? "x" : "ces") << " reduced to the " << phi.cols()
           << " modes\n";
  for (const auto& e : found) {
    auto m = std::dynamic_pointer_cast<const db::Matrix>(e.object);
    if (!m) lang::fail(pattern, "eigen: reduce: '" + e.id.str() + "' is a " + e.object->kind() + ", not a dense matrix");
    if (m->rows() != phi.rows() || m->cols() != phi.rows())
      lang::fail(pattern, "eigen: reduce: '" + e.id.str() + "' is " + std::to_string(m->rows()) + " by " + std::to_string(m->cols()) +
                              " but the modes have " + std::to_string(phi.rows()) + " rows");
    db::MatrixId id(newName.empty() ? e.id.name() + "_modal" : newName);
    for (const auto& a : e.id.attributes()) id.setAttribute(a.name, a.value);
    db::ObjectPtr obj = m->isComplex() ? std::make_shared<db::Matrix>(Eigen::MatrixXcd(pc.transpose() * m->complex() * pc))
                                       : std::make_shared<db::Matrix>(MatrixXd(phi.transpose() * m->real() * phi));
    put(ctx, id.str(), obj);
  }
}

void vibration(const RealInput& K, const RealInput& M, lang::OptionReader& opts, const Outputs& out, Context& ctx) {
  structures::VibrationOptions vo;
  vo.stifName = "stiffness '" + K.id + "'";
  vo.massName = "mass '" + M.id + "'";
  vo.nmodes = int(opts.getInt("nmodes", 10));
  const auto band = opts.getRealList("freq");
  if (!band.empty()) {
    if (band.size() != 2 || !(band[1] > band[0]) || band[0] < 0)
      throw Error("eigen: freq=(fmin, fmax) needs two frequencies in Hz, 0 <= fmin < fmax", opts.call().loc);
    vo.bandLow = band[0] > 0 ? lambdaOfHz(band[0]) : -1e-300;
    vo.bandHigh = lambdaOfHz(band[1]);
    // The dense solver takes the band literally: include rigid-body round-off at fmin = 0.
    if (band[0] == 0) vo.bandLow = -1e-6 * vo.bandHigh;
  }
  if (const lang::Option* s = opts.find("shift")) {
    if (!s->value) lang::fail(*s, "eigen: shift= needs a frequency in Hz (negative below zero)");
    vo.shift = lambdaOfHz(lang::toReal(*s->value));
  }
  vo.sturmCheck = opts.getFlag("sturm");
  const int nrbm = int(opts.getInt("nrbm", -1));
  const lang::Option* reduceOpt = opts.find("reduce");
  if (reduceOpt && !reduceOpt->value) lang::fail(*reduceOpt, "eigen: reduce= needs the name of the matrices to reduce (e.g. genforce)");
  std::string method = opts.getString("method", "auto");
  const std::string oreduce = opts.getString("oreduce", "");
  opts.rejectUnused();
  const Index n = K.rows();
  if (method == "auto") method = (n > 1000 && (K.sparse || M.sparse || n > 3000)) ? "sparse" : "dense";
  if (method != "dense" && method != "sparse")
    throw Error("eigen: method=" + method + ": use dense, sparse or auto", opts.call().loc);
  // A dense n x n copy of a large nodal model would not fit in memory (50,000
  // freedoms: 20 GB per matrix); say so instead of failing in the allocator.
  if (method == "dense" && n > 20000)
    throw Error("eigen: method=dense with " + std::to_string(n) + " freedoms needs " + std::to_string(n / 1000 * n / 1000 * 8 / 1000) +
                    " GB per matrix; use method=sparse",
                opts.call().loc);
  if (band.empty() && (vo.nmodes < 1 || vo.nmodes > n))
    throw Error("eigen: nmodes=" + std::to_string(vo.nmodes) + " must be 1 to " + std::to_string(n), opts.call().loc);
  structures::VibrationResult r = method == "dense" ? structures::vibrationDense(K.asDense(), M.asDense(), vo)
                                                    : structures::vibrationSparse(K.asSparse(), M.asSparse(), vo);
  const Index m = r.lambda.size();
  // Rigid-body modes: the caller says how many; their eigenvalues must be zero to
  // the accuracy of the solution and are then set to exactly zero (like stab's nrbm).
  if (nrbm >= 0) {
    if (nrbm > m) throw Error("eigen: nrbm=" + std::to_string(nrbm) + " but only " + std::to_string(m) + " modes computed", opts.call().loc);
    const double ref = m > nrbm ? std::fabs(r.lambda(nrbm)) : 1.0;
    for (int j = 0; j < nrbm; ++j)
      if (std::fabs(r.lambda(j)) > 1e-6 * ref)
        throw Error("eigen: nrbm=" + std::to_string(nrbm) + " but mode " + std::to_string(j + 1) + " has frequency " +
                        g(std::sqrt(std::fabs(r.lambda(j))) / (2 * M_PI), 6) + " Hz, not a rigid-body mode",
                    opts.call().loc);
    if (m > nrbm && std::fabs(r.lambda(nrbm)) <= 1e-6 * (m > nrbm + 1 ? std::fabs(r.lambda(nrbm + 1)) : 1.0))
      throw Error("eigen: nrbm=" + std::to_string(nrbm) + " but mode " + std::to_string(nrbm + 1) + " is also at zero frequency",
                  opts.call().loc);
    for (int j = 0; j < nrbm; ++j) r.lambda(j) = 0;
  }

  MatrixXd gm, gk;
  if (K.sparse || M.sparse || method == "sparse") {
    gm = structures::project(M.asSparse(), r.phi);
    gk = structures::project(K.asSparse(), r.phi);
  } else {
    gm = structures::project(M.dense, r.phi);
    gk = structures::project(K.dense, r.phi);
  }
  for (int j = 0; j < std::max(nrbm, 0); ++j) {
    gk.row(j).setZero();
    gk.col(j).setZero();
  }
  Eigen::VectorXd freqs(m);
  auto& os = *ctx.out;
  os << "eigen: " << m << " vibration modes of " << K.id << " (" << n << " freedoms), " << r.method;
  if (method == "sparse") os << ", shift " << g(r.shift, 6) << " (rad/s)^2, " << r.operations << " solves";
  if (r.sturmCount >= 0) os << ", Sturm count " << r.sturmCount;
  os << '\n';
  os << "  mode   freq (Hz)          omega (rad/s)      eigenvalue         gen. mass      gen. stiffness\n";
  for (Index j = 0; j < m; ++j) {
    const double w = std::sqrt(std::max(r.lambda(j), 0.0));
    freqs(j) = w / (2 * M_PI);
    char line[200];
    std::snprintf(line, sizeof line, "  %4ld   %-17.10g  %-17.10g  %-17.10g  %-13.6g  %-13.6g\n", long(j + 1), freqs(j), w,
                  r.lambda(j), gm(j, j), gk(j, j));
    os << line;
  }
  if (m == 0) os << "  (no modes in the band)\n";
  put(ctx, out.modes, std::make_shared<db::Matrix>(r.phi));
  put(ctx, out.freqs, std::make_shared<db::Matrix>(MatrixXd(freqs)));
  put(ctx, out.gm, std::make_shared<db::Matrix>(gm));
  put(ctx, out.gk, std::make_shared<db::Matrix>(gk));
  if (reduceOpt) reduceMatrices(*reduceOpt->value, oreduce, r.phi, ctx);
}

// The m roots nearest the shift, in the solver's order (as the sparse solver selects).
structures::PolynomialResult nearest(const structures::PolynomialResult& r, std::complex<double> shift, Index m) {
  std::vector<Index> idx(static_cast<size_t>(r.s.size()));
  for (size_t k = 0; k < idx.size(); ++k) idx[k] = Index(k);
  std::stable_sort(idx.begin(), idx.end(), [&](Index a, Index b) { return std::abs(r.s(a) - shift) < std::abs(r.s(b) - shift); });
  if (Index(idx.size()) > m) idx.resize(static_cast<size_t>(m));
  std::sort(idx.begin(), idx.end());
  structures::PolynomialResult o;
  o.s.resize(Index(idx.size()));
  o.q.resize(r.q.rows(), Index(idx.size()));
  for (size_t k = 0; k < idx.size(); ++k) {
    o.s(Index(k)) = r.s(idx[k]);
    o.q.col(Index(k)) = r.q.col(idx[k]);
  }
  return o;
}

// Roots of s^2 M + s C + K: dense QZ for small models, shift-invert Arnoldi for
// large sparse ones (the roots nearest shift=f Hz, i.e. s = 2 pi f i).
void quadratic(const RealInput& K, const RealInput& M, const std::optional<RealInput>& V, const std::optional<RealInput>& G,
               lang::OptionReader& opts, const Outputs& out, Context& ctx) {
  const Index n = K.rows();
  std::string method = opts.getString("method", "auto");
  std::optional<double> shiftHz;
  if (const lang::Option* s = opts.find("shift")) {
    if (!s->value) lang::fail(*s, "eigen: shift= needs a frequency in Hz: the roots nearest s = 2 pi f i are found");
    shiftHz = lang::toReal(*s->value);
  }
  if (method == "auto") method = n > 3000 || (shiftHz && (K.sparse || M.sparse) && n > 1000) ? "sparse" : "dense";
  if (method != "dense" && method != "sparse")
    throw Error("eigen: method=" + method + ": use dense, sparse or auto", opts.call().loc);
  const int nmodes = int(opts.getInt("nmodes", method == "sparse" ? 10 : int(n)));
  opts.rejectUnused();
  for (const auto* x : {&V, &G})
    if (*x && ((*x)->rows() != n || (*x)->cols() != n))
      throw Error("eigen: '" + (*x)->id + "' is " + std::to_string((*x)->rows()) + " by " + std::to_string((*x)->cols()) +
                      " but the stiffness '" + K.id + "' is " + std::to_string(n) + " by " + std::to_string(n),
                  opts.call().loc);
  if (method == "dense" && n > 3000)
    throw Error("eigen: method=dense for the quadratic eigenproblem of " + std::to_string(n) +
                    " freedoms needs a " + std::to_string(2 * n) + "-square complex QZ; use method=sparse (the roots nearest shift=f Hz)",
                opts.call().loc);
  if (nmodes < 1) throw Error("eigen: nmodes=" + std::to_string(nmodes) + " must be at least 1", opts.call().loc);
  structures::PolynomialResult r;
  std::string how = "QZ (zggev) on the linearized pencil";
  if (method == "sparse") {
    structures::SpMat C(n, n);
    if (V) C += V->asSparse();
    if (G) C += G->asSparse();
    structures::QuadraticSparseOptions qo;
    qo.nroots = nmodes;
    if (shiftHz) qo.shift = {0.0, 2 * M_PI * *shiftHz};
    qo.massName = "mass '" + M.id + "'";
    const auto rs = structures::quadraticSparse(M.asSparse(), C, K.asSparse(), qo);
    how = "shift-invert Arnoldi on the linearized pencil, shift " + g(qo.shift.imag() / (2 * M_PI), 6) + " Hz, " +
          std::to_string(rs.operations) + " solves, largest residual " + g(rs.maxResidual, 3);
    r = rs;
  } else {
    MatrixXd C = MatrixXd::Zero(n, n);
    if (V) C += V->asDense();
    if (G) C += G->asDense();
    r = structures::quadraticDense(M.asDense().cast<std::complex<double>>(), C.cast<std::complex<double>>(),
                                   K.asDense().cast<std::complex<double>>(), false, "mass '" + M.id + "'");
    if (shiftHz) r = nearest(r, {0.0, 2 * M_PI * *shiftHz}, nmodes);
  }
  const Index m = std::min<Index>(r.s.size(), nmodes);
  auto& os = *ctx.out;
  os << "eigen: " << m << " roots of s^2 M + s (" << (V ? "V" : "") << (V && G ? " + " : "") << (G ? "G" : "")
     << ") + K, " << n << " coordinates, " << how << "\n";
  os << "  root   Re s (1/s)         Im s (rad/s)       freq (Hz)          damping ratio\n";
  Eigen::VectorXd freqs(m);
  Eigen::VectorXcd roots(m);
  for (Index j = 0; j < m; ++j) {
    roots(j) = r.s(j);
    freqs(j) = r.s(j).imag() / (2 * M_PI);
    const double zeta = std::abs(r.s(j)) > 0 ? -r.s(j).real() / std::abs(r.s(j)) : 0;
    char line[200];
    std::snprintf(line, sizeof line, "  %4ld   %-17.10g  %-17.10g  %-17.10g  %-13.6g\n", long(j + 1), r.s(j).real(),
                  r.s(j).imag(), freqs(j), zeta);
    os << line;
  }
  put(ctx, out.modes, std::make_shared<db::Matrix>(Eigen::MatrixXcd(r.q.leftCols(m))));
  put(ctx, out.freqs, std::make_shared<db::Matrix>(MatrixXd(freqs)));
  put(ctx, out.roots, std::make_shared<db::Matrix>(Eigen::MatrixXcd(roots)));
}

void buckling(const RealInput& K, const RealInput& Kg, lang::OptionReader& opts, const Outputs& out, Context& ctx) {
  const int nmodes = int(opts.getInt("nmodes", 10));
  std::string method = opts.getString("method", "auto");
  opts.rejectUnused();
  if (method == "auto") method = (K.rows() > 1000 && (K.sparse || Kg.sparse || K.rows() > 3000)) ? "sparse" : "dense";
  if (method != "dense" && method != "sparse")
    throw Error("eigen: method=" + method + ": use dense, sparse or auto", opts.call().loc);
  if (method == "dense" && K.rows() > 5000)
    throw Error("eigen: method=dense buckling of " + std::to_string(K.rows()) + " freedoms: use method=sparse",
                opts.call().loc);
  if (Kg.rows() != K.rows() || Kg.cols() != K.cols())
    throw Error("eigen: the geometric stiffness '" + Kg.id + "' is " + std::to_string(Kg.rows()) + " by " +
                    std::to_string(Kg.cols()) + " but the stiffness '" + K.id + "' is " + std::to_string(K.rows()) + " by " +
                    std::to_string(K.cols()),
                opts.call().loc);
  const std::string kName = "stiffness '" + K.id + "'", gName = "geometric stiffness '" + Kg.id + "'";
  const auto r = method == "sparse" ? structures::bucklingSparse(K.asSparse(), Kg.asSparse(), nmodes, kName, gName)
                                    : structures::bucklingDense(K.asDense(), Kg.asDense(), nmodes, kName, gName);
  auto& os = *ctx.out;
  os << "eigen: " << r.lambda.size() << " buckling load factors of (K + lambda Kg) phi = 0, K = " << K.id << ", Kg = " << Kg.id
     << (method == "sparse" ? ", sparse Lanczos" : ", dense dsygvd") << '\n';
  for (Index j = 0; j < r.lambda.size(); ++j) os << "  " << std::setw(4) << j + 1 << "   " << g(r.lambda(j), 10) << '\n';
  put(ctx, out.modes, std::make_shared<db::Matrix>(r.phi));
  put(ctx, out.loads, std::make_shared<db::Matrix>(MatrixXd(r.lambda)));
}

}  // namespace

std::vector<lang::OptionInfo> EigenCommand::options() const {
  return {{"stif", "stiffness matrix K (dense or sparse)"},
          {"mass", "mass matrix M (dense or sparse)"},
          {"vdamp", "viscous damping V: solve the quadratic s^2 M + s (V + G) + K"},
          {"gyro", "gyroscopic matrix G: solve the quadratic s^2 M + s (V + G) + K"},
          {"geom", "geometric (differential) stiffness Kg: buckling (K + lambda Kg) phi = 0"},
          {"nmodes", "number of modes (lowest first; default 10)"},
          {"freq", "frequency band (fmin, fmax) in Hz instead of nmodes"},
          {"shift", "sparse: shift in Hz of the factorization K - sigma M (negative: below zero; default -0.1); quadratic: "
                    "the roots nearest s = 2 pi f i (default 0.1)"},
          {"method", "dense (LAPACK), sparse (shift-invert Lanczos / Arnoldi) or auto (default)"},
          {"sturm", "sparse: verify by a Sturm count that no mode below the highest was missed"},
          {"nrbm", "number of rigid-body modes: checked at zero frequency and set to exactly zero"},
          {"reduce", "matrices to reduce to the modes, Phi' A Phi (e.g. reduce=genforce: every genforce,...)"},
          {"oreduce", "name of the reduced matrices, attributes kept (default <name>_modal)"},
          {"set", "nodal set N: output ids get ',set=N'; freedoms,set=N must match the matrices"},
          {"o", "name of the modes matrix (default modes)"},
          {"freqs", "name of the frequencies vector in Hz (default freqs)"},
          {"gm", "name of the generalized mass Phi' M Phi (default gm)"},
          {"gk", "name of the generalized stiffness Phi' K Phi (default gk)"},
          {"roots", "quadratic: name of the complex roots s (default roots)"},
          {"loads", "buckling: name of the load factors (default loads)"}};
}

void EigenCommand::run(const lang::CommandCall& call, Context& ctx) {
  lang::OptionReader opts(call, options());
  try {
    const RealInput K = *realInput(opts, "eigen", "stif", "stiffness", ctx, true);
    const auto geom = realInput(opts, "eigen", "geom", "geometric stiffness", ctx, false);
    const auto M = realInput(opts, "eigen", "mass", "mass", ctx, !geom);
    const auto V = realInput(opts, "eigen", "vdamp", "viscous damping", ctx, false);
    const auto G = realInput(opts, "eigen", "gyro", "gyroscopic", ctx, false);
    const Outputs out = outputs(opts);
    checkFreedoms(out.set, K.rows(), K.id, ctx, call.loc);
    if (geom) {
      if (M || V || G) throw Error("eigen: geom= (buckling) takes stif= and geom= only", call.loc);
      buckling(K, *geom, opts, out, ctx);
    } else if (V || G) {
      quadratic(K, *M, V, G, opts, out, ctx);
    } else {
      vibration(K, *M, opts, out, ctx);
    }
  } catch (Error& e) {
    // Engine errors carry no location: they belong to this command.
    if (!e.where().known()) throw Error("eigen: " + std::string(e.what()), call.loc);
    throw;
  }
}

}  // namespace flaps::commands
