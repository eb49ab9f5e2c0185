// stab: see stab.h and docs/stab.md.
#include "commands/stab.h"
#include "flaps/commands/stab_matrix.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>
#include <mutex>
#include <thread>

#include "flaps/core/error.h"
#include "flaps/formats/esa.h"
#include "flaps/language/interpreter.h"
#include "flaps/parameterizations/parameterized.h"
#include "flaps/parameters/definition.h"
#include "flaps/parameters/table.h"
#include "flaps/solutions/solution.h"
#include "flaps/solvers/divergence.h"
#include "flaps/solvers/flutter_tracker.h"
#include "flaps/solvers/optimization.h"
#include "flaps/solvers/startpoints.h"

namespace flaps::commands {

namespace {

using namespace stabmodel;
using parameters::Ad;
using parameters::ParameterDefinition;
using parameters::ParameterTable;
using parameters::ParamState;
using Eigen::MatrixXcd;
using cplx = std::complex<double>;

// Divergence points (7.1.2, 7.7) as one-point curves, so that they are
// recorded, printed, plotted and checked (checkTarget with tparam freq) like
// the targets of a flutter run. Actives are (v, freq, sigma) with freq =
// sigma = 0.
std::vector<solvers::FlutterCurve> divergenceCurves(StabMatrix& dm, bool eigenMethod, double v0, double vmax,
                                                    int steps, const SourceLoc& loc, std::ostream& err) {
  auto at = [](double v) {
    Eigen::VectorXd a(3);
    a << v, 0.0, 0.0;
    return a;
  };
  std::vector<solvers::DivergencePoint> points;
  std::string method;
  if (eigenMethod) {
    method = "eigen method (7.10)";
    if (dm.has(kControls))
      throw Error("divergence=eigen solves K x = q Q(0) x, which has no control law: use divergence=sweep", loc);
    if (!dm.has(kGaf)) throw Error("divergence: there is no gaf matrix", loc);
    dm.setActives(at(v0));
    MatrixXcd K, Q;
    std::vector<MatrixXcd> dK, dQ;
    dm.term(kStif, K, dK);
    dm.term(kGaf, Q, dQ);
    if (dQ[0].norm() > 1e-10 * Q.norm())
      err << "stab: warning: gaf changes with the velocity (Mach number); divergence=eigen uses its value at the "
             "lower limit, divergence=sweep keeps them consistent\n";
    const cplx kf = 1.0 + cplx(0.0, 1.0) * dm.table().ad("sdamp").value();
    for (auto& p : solvers::divergenceEigen(kf * K, Q, 1e-3)) {
      // The velocity-like parameter where dpress equals the eigenvalue (Newton).
      double v = vmax;
      bool converged = false;
      for (int it = 0; it < 100 && !converged; ++it) {
        dm.setActives(at(v));
        const Ad dp = dm.table().ad("dpress");
        const double f = dp.value().real() - p.v, df = dp.d(0).real();
        if (!(std::fabs(df) > 0)) break;
        const double dv = f / df;
        v -= dv;
        converged = std::fabs(dv) <= 1e-14 * (1.0 + std::fabs(v));
      }
      if (!converged || v < v0 * (1 - 1e-12) || v > vmax * (1 + 1e-12)) continue;
      p.v = v;
      points.push_back(p);
    }
  } else {
    method = "sweep of the eigenvalues of D (7.11)";
    points = solvers::divergenceSweep(
        [&](double v) {
          MatrixXcd D;
          std::vector<MatrixXcd> dD;
          dm.evaluate(at(v), D, dD);
          return D;
        },
        v0, vmax, steps);
  }
  std::vector<solvers::FlutterCurve> curves;
  for (const auto& p : points) {
    solvers::FlutterCurve c;
    solvers::FlutterPoint fp;
    fp.actives = Eigen::Vector3d(p.v, 0.0, 0.0);
    fp.q = p.x;
    fp.kind = solvers::PointKind::Target;
    fp.active = 1;  // freq = 0
    c.points.push_back(fp);
    c.targets.push_back(fp);
    c.reason = solvers::Termination::Stopped;
    std::ostringstream msg;
    msg << "Divergence by the " << method << ", relative residual " << std::setprecision(2) << p.residual;
    c.message = msg.str();
    curves.push_back(std::move(c));
  }
  return curves;
}

// Generalized coordinates for output-transformation parameters (5.7): gc,
// gcdot = s gc, gcdotdot = s^2 gc, row*gc with a one-row matrix of the
// database, "mid"[i,j], and d(p)/d(q) along the curve. While curves are traced
// the values are not known and read as zero: D itself must not depend on them
// (checked before tracking), they are evaluated when each point is recorded.
class StabValues : public parameters::ValueSource {
 public:
  explicit StabValues(const db::Database& database) : db_(database) {}
  void set(const Eigen::VectorXcd& qFull, cplx s, const Eigen::VectorXd& tangent) {
    q_ = qFull;
    s_ = s;
    tangent_.assign(tangent.data(), tangent.data() + tangent.size());
    have_ = true;
  }
  void clear() { have_ = false; }

  Ad gc(parameters::GcKind kind, int index) override {
    if (!have_) return Ad(0.0);
    if (index < 1 || index > q_.size())
      throw Error("gc[" + std::to_string(index) + "]: the model has " + std::to_string(q_.size()) +
                  " generalized coordinates");
    return Ad(q_(index - 1) * factor(kind));
  }
  Ad matrixTimesGc(const std::string& mid, parameters::GcKind kind) override {
    const Eigen::MatrixXcd& m = matrix(mid);
    if (std::min(m.rows(), m.cols()) != 1 || std::max(m.rows(), m.cols()) != q_.size())
      throw Error(mid + "*gc: '" + mid + "' is " + std::to_string(m.rows()) + " by " + std::to_string(m.cols()) +
                  "; a row of " + std::to_string(q_.size()) + " is needed");
    if (!have_) return Ad(0.0);
    const Eigen::VectorXcd row = m.rows() == 1 ? Eigen::VectorXcd(m.row(0).transpose()) : Eigen::VectorXcd(m.col(0));
    return Ad(cplx(row.transpose() * q_) * factor(kind));
  }
  Ad matrixElement(const std::string& mid, int r, int c) override {
    const Eigen::MatrixXcd& m = matrix(mid);
    if (r < 1 || c < 1 || r > m.rows() || c > m.cols())
      throw Error("\"" + mid + "\"[" + std::to_string(r) + "," + std::to_string(c) + "] is outside the " +
                  std::to_string(m.rows()) + " by " + std::to_string(m.cols()) + " matrix");
    return Ad(m(r - 1, c - 1));
  }
  Ad derivative(const std::string& p, const std::string& q) override {
    if (!have_) return Ad(0.0);
    throw Error("d(" + p + ")/d(" + q + "): no curve direction at this point");
  }
  const std::vector<double>* curveTangent() const override {
    return have_ && !tangent_.empty() ? &tangent_ : nullptr;
  }

 private:
  cplx factor(parameters::GcKind k) const {
    return k == parameters::GcKind::Gc ? cplx(1.0) : k == parameters::GcKind::GcDot ? s_ : s_ * s_;
  }
  const Eigen::MatrixXcd& matrix(const std::string& mid) {
    std::lock_guard<std::mutex> lock(mutex_);  // tracking threads share this source
    auto it = cache_.find(mid);
    if (it != cache_.end()) return it->second;
    auto entry = db_.fetchOne(mid, SourceLoc{});
    auto m = std::dynamic_pointer_cast<const db::Matrix>(entry.object);
    if (!m) throw Error("'" + mid + "' is a " + entry.object->kind() + ", not a matrix");
    return cache_.emplace(mid, m->asComplex()).first->second;
  }
  const db::Database& db_;
  std::mutex mutex_;
  std::map<std::string, Eigen::MatrixXcd> cache_;
  Eigen::VectorXcd q_;
  cplx s_ = 0.0;
  std::vector<double> tangent_;
  bool have_ = false;
};

// True when parameter `name` depends, through equations, on the generalized coordinates.
bool dependsOnGc(const ParameterTable& table, const std::string& name, std::set<std::string>& seen) {
  if (!seen.insert(name).second) return false;
  const auto* p = table.find(name);
  if (!p || p->state != ParamState::Derived || p->equation.empty()) return false;
  if (p->equation.refs().gc) return true;
  for (const auto& r : p->equation.refs().parameters)
    if (dependsOnGc(table, r, seen)) return true;
  return false;
}

// The targets of a source solution that start this run (7.3): those whose
// values agree with this run's fixed values of parameters the source had
// active (growth = 0 for a variation from a flutter run; vtas = 150 for a
// contour at 150 knots from an optimization path).
std::vector<const solutions::SolutionPoint*> startTargets(const solutions::Solution& source, const std::string& sourceId,
                                                          const ParameterTable& table,
                                                          const std::vector<std::string>& actives,
                                                          const SourceLoc& loc) {
  struct Condition {
    std::string name;
    int column;
    double value;  // external
  };
  std::vector<Condition> conditions;
  std::string described;
  for (const auto& name : source.settings.actives) {
    if (std::find(actives.begin(), actives.end(), name) != actives.end()) continue;
    const auto* p = table.find(name);
    if (!p || (p->state != ParamState::Fixed && p->state != ParamState::MultiFixed)) continue;
    const int col = source.column(name);
    if (col < 0) continue;
    conditions.push_back({name, col, p->external().real()});
    described += (described.empty() ? "" : ", ") + name + " = " + std::to_string(p->external().real());
  }
  std::vector<const solutions::SolutionPoint*> out;
  for (const auto* tp : source.targets("")) {
    bool ok = true;
    for (const auto& c : conditions)
      ok = ok && std::fabs(c.value - tp->values(c.column)) <= 1e-6 * std::max(1.0, std::fabs(c.value));
    if (ok) out.push_back(tp);
  }
  if (out.empty())
    throw Error("stab: source solution '" + sourceId + "' has no target points" +
                    (described.empty() ? std::string(" to start from (give target{} in that run)")
                                       : " at " + described + " (give target{} values there in that run)"),
                loc);
  return out;
}

// Continuation optimization (7.1.3): from every target of the source, the
// paths of steepest decrease and increase of the optimized active, merged
// into one curve (decreasing part reversed). Every active's limits bound the
// paths; an optimum (or the corner the bounds leave) is a target of
// "optimum" (FlutterPoint::active = -1).
std::vector<solvers::FlutterCurve> optimizationCurves(const StabMatrix& dm, const solutions::Solution& source,
                                                      const std::string& sourceId, const ParameterTable& table,
                                                      const std::vector<std::string>& actives, int objective,
                                                      const std::vector<int>& keep, int full,
                                                      const std::vector<solvers::FlutterTarget>& targets,
                                                      int maxstep, const SourceLoc& loc) {
  const int na = static_cast<int>(actives.size());
  const int n = static_cast<int>(keep.size());
  auto tpoints = startTargets(source, sourceId, table, actives, loc);
  std::vector<solvers::FlutterCurve> curves;
  for (const auto* tp : tpoints) {
    Eigen::VectorXd a(na);
    for (int j = 0; j < na; ++j) {
      const auto& p = table.get(actives[j]);
      const int col = source.column(actives[j]);
      a(j) = (col >= 0 ? tp->values(col) : p.external().real()) / p.factor();
    }
    if (tp->gc.size() != full)
      throw Error("stab: source solution '" + sourceId + "' has " + std::to_string(tp->gc.size()) +
                      " generalized coordinates; this model has " + std::to_string(full),
                  loc);
    Eigen::VectorXcd q(n);
    for (int i = 0; i < n; ++i) q(i) = tp->gc(keep[i]);
    Eigen::Index k = 0;
    q.cwiseAbs().maxCoeff(&k);
    q /= q.norm();
    q *= std::conj(q(k)) / std::abs(q(k));

    Eigen::VectorXd scales(na);
    solvers::SteepestPathOptions po;
    for (int j = 0; j < na; ++j) {
      const auto& p = table.get(actives[j]);
      const double f = p.factor();
      double sc = std::fabs(a(j));
      if (p.min && p.max) sc = std::max(sc, std::max(std::fabs(*p.min), std::fabs(*p.max)) / f);
      scales(j) = sc > 0 ? sc : 1.0;
      solvers::PathBound b;
      b.index = 2 * n + j;
      if (p.min) b.lower = *p.min / f / scales(j);
      if (p.max) b.upper = *p.max / f / scales(j);
      if (p.min || p.max) po.bounds.push_back(b);
    }
    for (const auto& t : targets) po.targets.push_back({2 * n + t.active, t.value / scales(t.active)});
    po.objective = 2 * n + objective;
    po.maxstep = maxstep;
    po.hinit = 0.02;
    po.hmax = 0.1;

    StabMatrix local(dm);
    Eigen::MatrixXcd D;
    std::vector<Eigen::MatrixXcd> dD;
    local.evaluate(a, D, dD);
    const double nd = D.norm();
    solvers::FlutterManifold fm(local, scales, static_cast<int>(k), nd > 0 && std::isfinite(nd) ? 1.0 / nd : 1.0);
    const Eigen::VectorXd x0 = fm.pack(q, a);

    solvers::FlutterCurve c;
    std::string ends[2];
    for (int dir : {-1, 1}) {
      po.direction = dir;
      auto path = solvers::traceSteepest(fm, x0, po);
      if (path.reason == solvers::PathEnd::Corner && !path.points.empty())
        path.points.back().kind = solvers::PathPointKind::Optimum;  // no free direction: the bounded optimum
      std::vector<solvers::FlutterPoint> pts;
      for (const auto& pp : path.points) {
        solvers::FlutterPoint fp;
        fp.actives = fm.actives(pp.x);
        fp.q = fm.gc(pp.x);
        switch (pp.kind) {
          case solvers::PathPointKind::Start: fp.kind = solvers::PointKind::Start; break;
          case solvers::PathPointKind::Bound:
            fp.kind = solvers::PointKind::Bound;
            fp.active = pp.index - 2 * n;
            break;
          case solvers::PathPointKind::Target:
            fp.kind = solvers::PointKind::Target;
            fp.active = pp.index - 2 * n;
            c.targets.push_back(fp);
            break;
          case solvers::PathPointKind::Optimum:
            fp.kind = solvers::PointKind::Target;
            fp.active = -1;
            c.targets.push_back(fp);
            break;
          default: fp.kind = solvers::PointKind::Regular;
        }
        pts.push_back(fp);
      }
      ends[dir > 0] = solvers::pathEndName(path.reason);
      if (dir < 0) {
        c.points.assign(pts.rbegin(), pts.rend());
      } else {
        c.points.insert(c.points.end(), pts.begin() + (pts.empty() ? 0 : 1), pts.end());
      }
    }
    c.reason = solvers::Termination::Stopped;
    c.message = "Optimization of " + actives[objective] + ": decreasing, " + ends[0] + "; increasing, " + ends[1];
    curves.push_back(std::move(c));
  }
  return curves;
}

const std::vector<std::string> kVelocityLike = {"vtas", "veas", "vcas", "dpress", "cdpress", "mach", "rho", "alt"};

int indexOf(const std::vector<std::string>& v, const std::string& s) {
  auto it = std::find(v.begin(), v.end(), s);
  return it == v.end() ? -1 : static_cast<int>(it - v.begin());
}

std::string fmt(double v, int sig = 6) {
  std::ostringstream o;
  o << std::setprecision(sig) << v;
  return o.str();
}

// A parameter definition from an option, with the option's location on error.
ParameterDefinition definitionOf(const lang::Option& o) {
  std::string text = o.rawText;
  if (text.empty()) {
    text = o.key.text;
    if (o.value) text += "=" + lang::text(*o.value);
  }
  return parameters::parseParameterDefinition(text, o.loc);
}

// Limits (internal units) from definitions such as vtas[200:300] or veas=10.
struct Window {
  std::string name;
  double lower = -1e300, upper = 1e300;
};

Window windowOf(const ParameterDefinition& d, const ParameterTable& table) {
  Window w;
  w.name = d.name;
  const double f = table.get(d.name).factor();
  if (d.hasLimits) {
    if (d.min) w.lower = *d.min / f;
    if (d.max) w.upper = *d.max / f;
  }
  if (d.rhs == ParameterDefinition::Rhs::Value && !d.values.empty()) w.lower = w.upper = d.values[0].real() / f;
  return w;
}

std::string unitsOf(const parameters::Parameter& p) {
  return p.conversion ? p.conversion->external : std::string();
}

// All combinations of the multiple-valued fixed parameters (cuts, 7.3.1).
std::vector<std::vector<int>> cutCombinations(const std::vector<std::pair<std::string, int>>& multi) {
  std::vector<std::vector<int>> out(1);
  for (const auto& [name, count] : multi) {
    std::vector<std::vector<int>> next;
    for (const auto& c : out)
      for (int k = 0; k < count; ++k) {
        auto e = c;
        e.push_back(k);
        next.push_back(std::move(e));
      }
    out = std::move(next);
  }
  return out;
}

}  // namespace

std::vector<lang::OptionInfo> StabCommand::options() const {
  return {{"id", "solution identifier"},
          {"source", "id of an earlier solution to start from"},
          {"active", "the three active parameters"},
          {"derived", "parameters to derive although the source fixed them"},
          {"optimize", "parameter to optimize (continuation optimization)"},
          {"mass", "mass matrix M"},
          {"stif", "stiffness matrix K"},
          {"gyro", "gyroscopic matrix G"},
          {"vdamp", "viscous damping matrix V"},
          {"gaf", "generalized aerodynamic matrix Q(p, mach)"},
          {"controls", "control-law matrix T"},
          {"aeromod", "aerodynamic modification: nastran or gmethod"},
          {"divergence", "static divergence instead of flutter: eigen or sweep"},
          {"steps", "intervals of the divergence sweep"},
          {"eset", "rows and columns to remove"},
          {"rset", "rows and columns to retain"},
          {"startregion", "region where start points are sought"},
          {"modes", "aeroelastic modes to track (by increasing frequency)"},
          {"print", "parameters to print; full, nogc, matrices"},
          {"target", "parameter values where results are located and printed"},
          {"goal", "parameter minima or maxima that should be reached"},
          {"plot", "parameters written to the plot file"},
          {"plotfile", "ESA plot file name"},
          {"append", "append to an existing plot file"},
          {"nosplit", "all cuts in one plot file"},
          {"continuecuts", "continue cut numbering of existing plot files"},
          {"energy", "summarize energies instead of generalized coordinates"},
          {"nrbm", "number of rigid-body modes"},
          {"minstep", "minimum number of steps per mode"},
          {"maxstep", "maximum number of steps per mode"},
          {"threads", "number of modes traced at once"},
          {"norm", "normalization of the generalized coordinates: norm{gc=i, val=p}"}};
}

void StabCommand::run(const lang::CommandCall& call, Context& ctx) {
  auto started = std::chrono::steady_clock::now();
  if (!ctx.parameters) throw Error("stab: the job has no parameter table");
  ParameterTable& jobTable = *ctx.parameters;
  std::ostream& out = *ctx.out;
  lang::OptionReader opts(call, options());

  const bool energy = opts.getFlag("energy");

  // --- parameters: definitions first, so actives can refer to new parameters.
  std::vector<ParameterDefinition> targetDefs, regionDefs;
  struct Goal {
    std::string name;
    bool max = true;
  };
  std::vector<Goal> goalDefs;
  if (const auto* o = opts.find("goal")) {
    const auto& sub = o->key.options.empty() && o->value ? o->value->options : o->key.options;
    for (const auto& g : sub) {
      std::string v = g.value ? lang::text(*g.value) : std::string();
      if (v != "max" && v != "min") lang::fail(g, "goal options have the form name=max or name=min");
      goalDefs.push_back({g.key.text, v == "max"});
    }
  }
  auto subDefinitions = [&](const char* key, std::vector<ParameterDefinition>& defs) {
    if (const auto* o = opts.find(key)) {
      const auto& sub = o->key.options.empty() && o->value ? o->value->options : o->key.options;
      for (const auto& s : sub) defs.push_back(definitionOf(s));
    }
  };
  subDefinitions("target", targetDefs);
  // norm{gc=i, val=p} (7.6): Re q_i held at p (a number or a parameter).
  int normGc = 0;
  std::string normVal;
  const lang::Option* normOpt = opts.find("norm");
  if (normOpt) {
    const auto& sub = normOpt->key.options.empty() && normOpt->value ? normOpt->value->options : normOpt->key.options;
    for (const auto& o : sub) {
      if (o.key.text == "gc") {
        if (!o.value) lang::fail(o, "norm{gc=...} is the number of a generalized coordinate");
        normGc = static_cast<int>(lang::toInt(*o.value));
      } else if (o.key.text == "val" || o.key.text == "value") {
        normVal = o.value ? lang::text(*o.value) : std::string();
      } else {
        lang::fail(o, "norm options are gc= and val=");
      }
    }
    if (normGc < 1 || normVal.empty()) lang::fail(*normOpt, "norm needs gc=i and val=value or parameter, e.g. norm{gc=33, val=gc33}");
  }
  subDefinitions("startregion", regionDefs);

  const std::string idOpt = opts.getString("id", "");
  std::vector<std::string> actives = opts.getStringList("active");
  const std::string optimizeName = opts.getString("optimize", "");
  const bool optimizing = !optimizeName.empty();
  // aeromod (3.5.1, 3.5.2): corrections of k-only aerodynamics for growing or
  // decaying motion.
  AeroMod aeromod = AeroMod::None;
  if (const auto* o = opts.find("aeromod")) {
    const std::string v = o->value ? lang::text(*o->value) : std::string();
    if (v == "nastran") aeromod = AeroMod::Nastran;
    else if (v == "gmethod") aeromod = AeroMod::GMethod;
    else lang::fail(*o, "aeromod is nastran or gmethod");
  }
  // divergence (7.1.2, 7.7): the static problem at zero frequency and growth,
  // by the generalized eigenproblem in dynamic pressure or by a sweep.
  enum class DivergenceMethod { None, Eigen, Sweep };
  DivergenceMethod divergence = DivergenceMethod::None;
  const auto* divergenceOpt = opts.find("divergence");
  if (divergenceOpt) {
    const std::string v = divergenceOpt->value ? lang::text(*divergenceOpt->value) : std::string();
    if (v == "eigen") divergence = DivergenceMethod::Eigen;
    else if (v == "sweep" || v.empty()) divergence = DivergenceMethod::Sweep;
    else lang::fail(*divergenceOpt, "divergence is eigen or sweep");
  }
  const int sweepSteps = static_cast<int>(opts.getInt("steps", 500));
  if (sweepSteps < 1) lang::fail(*opts.find("steps"), "steps must be at least 1");
  const std::vector<std::string> printList = opts.getStringList("print");
  const std::vector<std::string> plotList = opts.getStringList("plot");
  const std::string plotfileOpt = opts.getString("plotfile", "");
  const bool append = opts.getFlag("append");
  const bool nosplit = opts.getFlag("nosplit");
  const bool continuecuts = opts.getFlag("continuecuts");
  if (nosplit && continuecuts) lang::fail(*opts.find("nosplit"), "nosplit and continuecuts are mutually exclusive");
  // source=: a parameter variation from an earlier solution (7.3, 10.10.3). Its
  // equation options (matrices, rset, eset, nrbm) are used unless given here.
  const std::string sourceId = opts.getString("source", "");
  std::shared_ptr<solutions::Solution> source;
  if (!sourceId.empty()) {
    try {
      source = solutions::findSolution(ctx.database, sourceId);
    } catch (Error& e) {
      lang::fail(*opts.find("source"), e.what());
    }
  }
  const std::vector<std::string> derivedList = opts.getStringList("derived");
  const bool nrbmGiven = opts.find("nrbm") != nullptr;
  const int nrbm = static_cast<int>(
      nrbmGiven || !source ? opts.getInt("nrbm", 0) : source->settings.nrbm);
  const int minstep = static_cast<int>(opts.getInt("minstep", 50));
  const int maxstep = static_cast<int>(opts.getInt("maxstep", 1000));
  const std::vector<int64_t> modesOpt = opts.getIntList("modes");
  std::vector<int64_t> rset = opts.getIntList("rset");
  std::vector<int64_t> eset = opts.getIntList("eset");
  if (source && rset.empty() && eset.empty()) {
    rset = source->settings.rset;
    eset = source->settings.eset;
  }
  int threads = static_cast<int>(opts.getInt("threads", std::max(1u, std::thread::hardware_concurrency())));

  std::array<Term, kSlots> terms;
  std::map<std::string, std::string> matrixIds;
  for (int slot = 0; slot < kSlots; ++slot) {
    const auto* o = opts.find(kSlotOption[slot]);
    std::string idText;
    SourceLoc idLoc = call.loc;
    if (o && o->value) {
      idText = lang::text(*o->value);
      idLoc = o->value->loc;
    } else if (source && source->settings.matrices.count(kSlotOption[slot])) {
      idText = source->settings.matrices.at(kSlotOption[slot]);
    } else {
      continue;
    }
    Term& t = terms[slot];
    auto entry = ctx.database.fetchOne(idText, idLoc);
    t.id = entry.id.str();
    matrixIds[kSlotOption[slot]] = t.id;
    if (auto pm = std::dynamic_pointer_cast<const parameterizations::ParameterizedMatrix>(entry.object)) {
      t.param = pm;
    } else if (auto m = std::dynamic_pointer_cast<const db::Matrix>(entry.object)) {
      t.constant = m->asComplex();
      if (t.constant.rows() != t.constant.cols())
        throw Error("matrix '" + t.id + "' is not square (" + std::to_string(t.constant.rows()) + " by " +
                        std::to_string(t.constant.cols()) + ")",
                    idLoc);
    } else {
      throw Error("'" + t.id + "' is a " + entry.object->kind() + ", not a matrix", idLoc);
    }
  }
  if (!terms[kMass].present()) throw Error("stab: the mass option is required", call.loc);
  if (!terms[kStif].present()) throw Error("stab: the stif option is required", call.loc);

  // Every other option is a parameter definition (5.1): fixed values, limits, equations.
  const auto known = options();
  std::vector<std::string> knownNames;
  for (const auto& k : known) knownNames.push_back(k.name);
  for (const auto* o : opts.unused()) {
    if (o->form == lang::Option::Form::Element) lang::fail(*o, "element options do not apply to stab");
    std::string key = o->key.text;
    if (o->form == lang::Option::Form::Keyword && !jobTable.contains(key)) {
      std::string near = nearestName(key, knownNames);
      if (!near.empty()) lang::fail(*o, "unknown option '" + key + "' for stab; did you mean '" + near + "'?");
    }
    try {
      jobTable.define(definitionOf(*o));
    } catch (Error& e) {
      e.at(o->loc);
      throw;
    }
    opts.markUsed(o);
  }

  if (divergence != DivergenceMethod::None) {
    if (source) lang::fail(*divergenceOpt, "divergence does not combine with source=");
    if (aeromod != AeroMod::None) lang::fail(*divergenceOpt, "aeromod has no effect at zero frequency and growth");
    if (actives.size() > 1)
      lang::fail(*opts.find("active"), "a divergence run has one active: the velocity-like parameter swept");
    const std::string v = actives.empty() ? std::string("vtas") : actives.front();
    if (std::find(kVelocityLike.begin(), kVelocityLike.end(), v) == kVelocityLike.end())
      throw Error("divergence: the active must be one of vtas, veas, vcas, dpress, cdpress, mach, rho, alt; got " + v,
                  call.loc);
    // freq = sigma = 0 are held as actives so D and its parameters are evaluated
    // by the same machinery as a flutter run.
    actives = {v, "freq", "sigma"};
  }
  // optimize= (7.1.3): three or more actives, paths of steepest change of one
  // of them from the targets of a source solution.
  if (optimizing) {
    const auto* o = opts.find("optimize");
    if (divergence != DivergenceMethod::None) lang::fail(*o, "optimize does not combine with divergence");
    if (!source)
      lang::fail(*o, "optimize starts from the target points of an earlier solution: give source=ID "
                     "(e.g. a neutral-stability run with target{growth=0})");
    if (actives.size() < 3)
      throw Error("optimize needs at least three active parameters; got " + std::to_string(actives.size()), call.loc);
    if (indexOf(actives, optimizeName) < 0)
      lang::fail(*o, "the optimized parameter '" + optimizeName + "' must be one of the actives");
  }
  if (actives.size() != 3 && !optimizing)
    throw Error("stab needs exactly three active parameters (active=(vtas, freq, growth) for example); got " +
                    std::to_string(actives.size()),
                call.loc);
  for (const auto& a : actives) jobTable.get(a);
  jobTable.setActive(actives);
  for (const auto& d : derivedList) jobTable.setDerived(d);
  // The active traced in a given direction: for a parameter variation the one
  // the source did not have (e.g. cg after a vtas-freq-growth run), else the
  // velocity-like one.
  const int vi = [&] {
    if (divergence != DivergenceMethod::None) return 0;
    if (source)
      for (size_t k = 0; k < actives.size(); ++k)
        if (indexOf(source->settings.actives, actives[k]) < 0) return static_cast<int>(k);
    for (const auto& v : kVelocityLike)
      if (int k = indexOf(actives, v); k >= 0) return k;
    // A contour (7.3.2): every active was the source's; trace the first that
    // is neither the frequency nor damping-like.
    if (source)
      for (size_t k = 0; k < actives.size(); ++k)
        if (actives[k] != "freq" && actives[k] != "growth" && actives[k] != "sigma" && actives[k] != "sdamp")
          return static_cast<int>(k);
    return -1;
  }();
  const int fi = indexOf(actives, "freq");
  // The damping-like active: growth or sigma (p, p-k), or sdamp with growth
  // fixed (the V-g formulation of 7.1.1, table 7.2).
  enum class Damping { Growth, Sigma, Sdamp };
  Damping damping = Damping::Growth;
  int gi = indexOf(actives, "growth");
  if (gi < 0 && (gi = indexOf(actives, "sigma")) >= 0) damping = Damping::Sigma;
  if (gi < 0 && (gi = indexOf(actives, "sdamp")) >= 0) damping = Damping::Sdamp;
  if (!source && (vi < 0 || fi < 0 || gi < 0))
    throw Error("stab without source= traces neutral-stability curves: the actives must be a velocity-like "
                "parameter (vtas, veas, vcas, dpress, mach, alt), freq, and growth, sigma or sdamp",
                call.loc);

  const std::string id = idOpt.empty() ? actives[0] + "-" + actives[1] + "-" + actives[2] : idOpt;

  // --- rows and columns retained (full-set numbering is kept in all output).
  const int full = static_cast<int>(terms[kMass].param ? terms[kMass].param->rows() : terms[kMass].constant.rows());
  std::vector<int> keep;
  if (!rset.empty()) {
    for (auto r : rset) {
      if (r < 1 || r > full) lang::fail(*opts.find("rset"), "rset entry " + std::to_string(r) + " is outside 1.." + std::to_string(full));
      keep.push_back(static_cast<int>(r - 1));
    }
  } else {
    for (int i = 0; i < full; ++i) keep.push_back(i);
  }
  for (auto e : eset) {
    if (e < 1 || e > full) lang::fail(*opts.find("eset"), "eset entry " + std::to_string(e) + " is outside 1.." + std::to_string(full));
    keep.erase(std::remove(keep.begin(), keep.end(), static_cast<int>(e - 1)), keep.end());
  }
  if (keep.empty()) throw Error("stab: rset/eset leave no degrees of freedom", call.loc);
  // Control-law states: rows and columns of T beyond the structural order (3.6).
  int controlStates = 0;
  if (terms[kControls].present()) {
    const int nt = static_cast<int>(terms[kControls].param ? terms[kControls].param->rows()
                                                            : terms[kControls].constant.rows());
    controlStates = nt - full;
    if (controlStates < 0)
      throw Error("stab: the controls matrix '" + terms[kControls].id + "' is smaller than the mass matrix", call.loc);
    for (int i = 0; i < controlStates; ++i) keep.push_back(full + i);
  }
  const int total = full + controlStates;

  // Parameters the matrices need, besides s, dpress and sdamp.
  std::vector<std::string> required = {"s", "dpress", "sdamp"};
  for (const auto& t : terms)
    if (t.param)
      for (const auto& n : t.param->dependsOn())
        if (std::find(required.begin(), required.end(), n) == required.end()) required.push_back(n);

  // Output transformations (5.7) are evaluated after each point is found; a
  // matrix of D that depends on gc would make D nonlinear in q.
  for (const auto& n : required) {
    std::set<std::string> seen;
    if (dependsOnGc(jobTable, n, seen))
      throw Error("parameter " + n + " depends on the generalized coordinates (gc) and a matrix of the flutter "
                  "equation uses it; D must be linear in q: describe the nonlinearity with an amplitude parameter "
                  "and norm{gc=i, val=p} (7.6)",
                  call.loc);
  }
  solvers::Normalization normalization;
  if (normOpt) {
    if (optimizing || divergence != DivergenceMethod::None)
      lang::fail(*normOpt, "norm does not combine with optimize or divergence");
    auto it = std::find(keep.begin(), keep.end(), normGc - 1);
    if (it == keep.end())
      lang::fail(*normOpt, "norm: gc " + std::to_string(normGc) + " is not among the retained coordinates");
    normalization.index = static_cast<int>(it - keep.begin());
    if (const auto num = lang::parseNumber(normVal)) {
      normalization.value = num->real();
    } else if (int a = indexOf(actives, normVal); a >= 0) {
      normalization.active = a;
    } else {
      const auto& p = jobTable.get(normVal);
      if (p.state != ParamState::Fixed)
        lang::fail(*normOpt, "norm: val=" + normVal + " must be a number, an active or a fixed parameter");
      normalization.value = p.value.real();
    }
    if (normalization.active < 0 && normalization.value == 0.0) lang::fail(*normOpt, "norm: the value must not be zero");
  }
  StabValues trackingValues(ctx.database);

  // --- limits of the actives (internal units).
  auto limits = [&](const std::string& name) {
    const auto& p = jobTable.get(name);
    const double f = p.factor();
    Window w;
    w.name = name;
    if (p.min) w.lower = *p.min / f;
    if (p.max) w.upper = *p.max / f;
    return w;
  };
  Window vlim = vi >= 0 ? limits(actives[vi]) : Window{};
  if (source && vi < 0 && !optimizing)
    throw Error("stab with source=" + sourceId + ": no active to vary (the actives are those of the source)", call.loc);
  Window flim = source ? Window{} : limits(actives[fi]);
  if (!optimizing && (vlim.lower <= -1e299 || vlim.upper >= 1e299))
    throw Error("stab: give limits for " + actives[vi] + ", e.g. " + actives[vi] + "[0:500]", call.loc);
  Window region = flim;
  if (source && !regionDefs.empty()) throw Error("startregion does not apply with source=", regionDefs.front().where);
  for (const auto& d : regionDefs) {
    Window w = windowOf(d, jobTable);
    if (d.name == actives[fi]) region = w;
    else if (d.name == actives[vi]) vlim.lower = w.lower;
    else
      throw Error("startregion: only " + actives[vi] + " and " + actives[fi] + " limits are used for start points",
                  d.where);
  }

  // Targets: target{ growth=(0,0.03), vtas[200:300] }.
  std::vector<solvers::FlutterTarget> targets;
  {
    std::vector<solvers::ContinuationBound> window;
    std::vector<std::pair<int, double>> values;
    for (const auto& d : targetDefs) {
      int a = indexOf(actives, d.name);
      if (a < 0) throw Error("target parameter '" + d.name + "' must be one of the actives", d.where);
      const double f = jobTable.get(d.name).factor();
      if (d.rhs == ParameterDefinition::Rhs::Value || d.rhs == ParameterDefinition::Rhs::Values) {
        for (const auto& v : d.values) values.push_back({a, v.real() / f});
      } else {
        Window w = windowOf(d, jobTable);
        window.push_back({a, w.lower, w.upper});
      }
    }
    for (const auto& [a, v] : values) targets.push_back({a, v, window});
  }

  // --- cuts.
  std::vector<std::pair<std::string, int>> multi;
  for (const auto& n : jobTable.names()) {
    const auto& p = jobTable.get(n);
    if (p.state == ParamState::MultiFixed) multi.push_back({n, static_cast<int>(p.values.size())});
  }
  const auto cuts = cutCombinations(multi);

  auto solution = std::make_shared<solutions::Solution>();
  solution->id = id;
  solution->settings.matrices = matrixIds;
  solution->settings.rset = rset;
  solution->settings.eset = eset;
  solution->settings.actives = actives;
  solution->settings.nrbm = nrbm;

  std::vector<formats::EsaCurve> plotCurves;  // of the current plot file
  std::string plotBase = plotfileOpt.empty() ? id : plotfileOpt;
  if (plotBase.size() > 4 && plotBase.substr(plotBase.size() - 4) == ".esa") plotBase.resize(plotBase.size() - 4);
  int cutOffset = 0;
  if (continuecuts) {
    namespace fs = std::filesystem;
    for (const auto& e : fs::directory_iterator(fs::current_path())) {
      std::string f = e.path().filename().string();
      if (f.rfind(plotBase + ".", 0) == 0 && f.size() > plotBase.size() + 5 && f.substr(f.size() - 4) == ".esa") {
        std::string mid = f.substr(plotBase.size() + 1, f.size() - plotBase.size() - 5);
        if (!mid.empty() && std::all_of(mid.begin(), mid.end(), ::isdigit)) cutOffset = std::max(cutOffset, std::stoi(mid));
      }
    }
  }
  const bool split = !multi.empty() && !nosplit;
  auto plotName = [&](int cut) {
    return split ? plotBase + "." + std::to_string(cut + cutOffset) + ".esa" : plotBase + ".esa";
  };
  auto writePlot = [&](const std::string& path, std::vector<formats::EsaCurve> curves, bool appendTo) {
    if (appendTo && std::filesystem::exists(path)) {
      auto old = formats::readEsa(path);
      old.insert(old.end(), curves.begin(), curves.end());
      curves = std::move(old);
    }
    formats::writeEsa(path, curves);
  };

  const bool printFull = std::find(printList.begin(), printList.end(), "full") != printList.end();
  const bool printGc = std::find(printList.begin(), printList.end(), "nogc") == printList.end();
  const bool printMatrices = std::find(printList.begin(), printList.end(), "matrices") != printList.end();

  size_t totalTargets = 0;
  std::map<std::string, double> goalBest;

  for (size_t c = 0; c < cuts.size(); ++c) {
    const int cutNumber = multi.empty() ? 0 : static_cast<int>(c + 1);
    for (size_t m = 0; m < multi.size(); ++m) jobTable.selectValue(multi[m].first, cuts[c][m]);
    if (!multi.empty()) {
      out << "Cut " << cutNumber << ":";
      for (const auto& [name, count] : multi) out << " " << name << " = " << fmt(jobTable.get(name).external().real());
      out << '\n';
    }

    StabMatrix dm(jobTable, actives, terms, keep, full, nrbm, required, aeromod, controlStates);
    dm.table().setValueSource(&trackingValues);

    // Start points (7.3): the quadratic eigenproblem at the lower velocity limit,
    // every root inside the frequency start region, corrected on the full D(s).
    // A zero velocity makes p = s/vtas singular, so start just above it.
    std::vector<solvers::FlutterCurve> curves;
    std::vector<int> modeNumbers;
    auto trackOptions = [&](double vmin) {
      solvers::FlutterTrackOptions topt;
      topt.velocityIndex = vi;
      topt.velocityMin = vmin;
      topt.velocityMax = vlim.upper;
      topt.threads = threads;
      topt.targets = targets;
      topt.normalization = normalization;
      topt.continuation.maxstep = maxstep;
      topt.continuation.minstep = minstep;
      topt.continuation.hmax = 0.5;
      topt.continuation.hinit = 0.02;
      for (int a = 0; a < 3; ++a) {
        if (a == vi) continue;
        Window w = limits(actives[a]);
        if (w.lower > -1e299 || w.upper < 1e299) topt.activeBounds.push_back({a, w.lower, w.upper});
      }
      topt.scales = Eigen::Vector3d::Ones();
      topt.scales(vi) = std::max(std::fabs(vlim.upper), std::fabs(vlim.lower));
      return topt;
    };
    if (divergence != DivergenceMethod::None) {
      double v0 = vlim.lower;
      if (v0 <= 0.0) v0 = vlim.lower + 1e-3 * (vlim.upper - vlim.lower);
      curves = divergenceCurves(dm, divergence == DivergenceMethod::Eigen, v0, vlim.upper, sweepSteps, call.loc,
                                *ctx.err);
      for (size_t k = 0; k < curves.size(); ++k) modeNumbers.push_back(static_cast<int>(k + 1));
    } else if (optimizing) {
      curves = optimizationCurves(dm, *source, sourceId, jobTable, actives, indexOf(actives, optimizeName), keep, total,
                                  targets, maxstep, call.loc);
      for (size_t k = 0; k < curves.size(); ++k) modeNumbers.push_back(static_cast<int>(k + 1));
    } else if (source) {
      // Start points from the source's targets (7.3): every active takes the
      // target's value (a parameter the source did not carry, its current value).
      auto tpoints = startTargets(*source, sourceId, jobTable, actives, call.loc);
      std::vector<solvers::FlutterStart> starts;
      for (const auto* tp : tpoints) {
        solvers::FlutterStart st;
        for (int j = 0; j < 3; ++j) {
          const auto& p = jobTable.get(actives[j]);
          const int col = source->column(actives[j]);
          const double ext = col >= 0 ? tp->values(col) : p.external().real();
          st.actives(j) = ext / p.factor();
        }
        if (tp->gc.size() != total)
          throw Error("stab: source solution '" + sourceId + "' has " + std::to_string(tp->gc.size()) +
                          " generalized coordinates; this model has " + std::to_string(total),
                      call.loc);
        st.q.resize(static_cast<Eigen::Index>(keep.size()));
        for (size_t i = 0; i < keep.size(); ++i) st.q(static_cast<Eigen::Index>(i)) = tp->gc(keep[i]);
        starts.push_back(std::move(st));
      }
      auto topt = trackOptions(vlim.lower);
      for (int j = 0; j < 3; ++j) {
        if (j == vi) continue;
        double m = 0.0;
        for (const auto& st : starts) m = std::max(m, std::fabs(st.actives(j)));
        topt.scales(j) = m > 0.0 ? m : 1.0;
      }
      // Trace each variation both ways from its start.
      auto up = solvers::trackFlutter(dm, starts, topt);
      topt.velocityDirection = -1;
      auto down = solvers::trackFlutter(dm, starts, topt);
      for (size_t k = 0; k < starts.size(); ++k) {
        solvers::FlutterCurve merged = up[k];
        merged.points.assign(down[k].points.rbegin(), down[k].points.rend());
        merged.points.insert(merged.points.end(), up[k].points.begin() + (up[k].points.empty() ? 0 : 1),
                             up[k].points.end());
        merged.targets = down[k].targets;
        merged.targets.insert(merged.targets.end(), up[k].targets.begin(), up[k].targets.end());
        curves.push_back(std::move(merged));
        modeNumbers.push_back(static_cast<int>(k + 1));
      }
    } else {
      double v0 = vlim.lower;
      if (v0 <= 0.0) v0 = vlim.lower + 1e-3 * (vlim.upper - vlim.lower);
      auto activesAt = [&](double v, double omega, double sigma) {
        Eigen::VectorXd a(3);
        a(vi) = v;
        a(fi) = omega;
        // For V-g the second coordinate of the start-point search is sdamp itself.
        a(gi) = damping == Damping::Growth ? 2.0 * sigma / omega : sigma;
        return a;
      };
      MatrixXcd M, C, K;
      dm.quadratic(activesAt(v0, std::max(region.lower, 1e-3), 0.0), M, C, K);
      if (printMatrices) {
        out << "Mass (reduced):\n" << M << "\nDamping (reduced):\n" << C << "\nStiffness + aero (reduced):\n" << K << '\n';
      }
      auto roots = solvers::selectRoots(solvers::quadraticRoots(M, C, K), std::max(region.lower, 0.0), region.upper);
      solvers::CharacteristicColumns charFn = [&](cplx s, const Eigen::VectorXcd& q, MatrixXcd& D,
                                                  Eigen::VectorXcd& dDs, Eigen::VectorXcd& dDw) {
        const double omega = s.imag(), sigma = s.real();
        MatrixXcd G;  // (dD/da_j) q
        dm.valueAndColumns(activesAt(v0, omega, sigma), q, D, G);
        if (damping != Damping::Growth) {
          dDs = G.col(gi);
          dDw = G.col(fi);
        } else {
          dDs = G.col(gi) * (2.0 / omega);
          dDw = G.col(fi) - G.col(gi) * (2.0 * sigma / (omega * omega));
        }
      };
      // With control states (7.8 "Start points"): each open-loop structural
      // root gets the control states that satisfy the control equations at
      // its s, and the eigenvalues of the law's A (D's control block plus s I
      // near s = 0) with zero structural motion are guesses for control modes;
      // Newton on the closed-loop D then finds the roots.
      if (controlStates > 0) {
        const int ks = dm.structuralOrder(), nc = controlStates;
        std::vector<solvers::QuadraticRoot> closed;
        for (const auto& r : roots) {
          if (r.s.imag() <= 0.0) continue;
          MatrixXcd D;
          std::vector<MatrixXcd> dD;
          dm.evaluate(activesAt(v0, r.s.imag(), r.s.real()), D, dD);
          Eigen::FullPivLU<MatrixXcd> lu(D.bottomRightCorner(nc, nc));
          if (!lu.isInvertible()) continue;
          Eigen::VectorXcd q(ks + nc);
          q.head(ks) = r.q;
          q.tail(nc) = lu.solve(-D.bottomLeftCorner(nc, ks) * r.q);
          closed.push_back({r.s, q / q.norm()});
        }
        const double eps = 1e-6 * std::max(1.0, region.upper);
        MatrixXcd D;
        std::vector<MatrixXcd> dD;
        dm.evaluate(activesAt(v0, eps, 0.0), D, dD);
        const MatrixXcd A = D.bottomRightCorner(nc, nc) + cplx(0.0, eps) * MatrixXcd::Identity(nc, nc);
        Eigen::ComplexEigenSolver<MatrixXcd> es(A);
        for (int j = 0; j < nc; ++j) {
          const cplx lam = es.eigenvalues()(j);
          if (lam.imag() <= 0.0 || lam.imag() < region.lower || lam.imag() > region.upper) continue;
          Eigen::VectorXcd q = Eigen::VectorXcd::Zero(ks + nc);
          q.tail(nc) = es.eigenvectors().col(j);
          closed.push_back({lam, q / q.norm()});
        }
        roots = std::move(closed);
      }
      std::vector<solvers::FlutterStart> starts;
      std::vector<double> startFreqs;
      for (const auto& r : roots) {
        if (r.s.imag() <= 0.0) continue;
        // V-g: sdamp close to the growth rate of the root (7.1.1) starts Newton.
        const cplx guess = damping == Damping::Sdamp ? cplx(2.0 * r.s.real() / r.s.imag(), r.s.imag()) : r.s;
        auto corr = solvers::correctRoot(charFn, guess, r.q);
        if (!corr.converged) {
          *ctx.err << "stab: warning: start point near " << fmt(r.s.imag() / (2.0 * M_PI))
                   << " Hz did not converge; skipped\n";
          continue;
        }
        const double w = corr.s.imag();
        if (w < region.lower || w > region.upper) continue;
        bool dup = false;
        for (double f : startFreqs) dup = dup || std::fabs(f - w) <= 1e-6 * std::max(1.0, std::fabs(w));
        if (dup) continue;
        startFreqs.push_back(w);
        starts.push_back({activesAt(v0, w, corr.s.real()), corr.q});
      }
      // Modes are numbered by increasing frequency of their start points.
      std::vector<size_t> order(starts.size());
      for (size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return startFreqs[a] < startFreqs[b]; });
      std::vector<solvers::FlutterStart> chosen;
      for (size_t k = 0; k < order.size(); ++k) {
        const int mode = static_cast<int>(k + 1);
        if (!modesOpt.empty() && std::find(modesOpt.begin(), modesOpt.end(), mode) == modesOpt.end()) continue;
        chosen.push_back(starts[order[k]]);
        modeNumbers.push_back(mode);
      }
      if (chosen.empty()) {
        *ctx.err << "stab: warning: no start points found in the start region\n";
      }

      auto topt = trackOptions(v0);
      double fscale = 1.0;
      for (double f : startFreqs) fscale = std::max(fscale, std::fabs(f));
      topt.scales(fi) = fscale;
      // Growth rates of well-damped modes reach tens; a unit scale would spend
      // most of the arc length (and the step budget) on them.
      topt.scales(gi) = damping == Damping::Sigma ? fscale : damping == Damping::Sdamp ? 1.0 : 10.0;

      if (ctx.stderrIsTerminal)
        *ctx.err << "stab: tracking " << chosen.size() << " modes" << (multi.empty() ? "" : " in cut " + std::to_string(cutNumber))
                 << "...\r" << std::flush;
      curves = solvers::trackFlutter(dm, chosen, topt);
      if (ctx.stderrIsTerminal) *ctx.err << std::string(60, ' ') << "\r" << std::flush;
    }

    // Record every point with every parameter the table can derive.
    StabMatrix evaluator(dm);
    std::vector<std::vector<Eigen::VectorXd>> work(curves.size());  // energy: per point, full numbering
    StabValues pointValues(ctx.database);
    evaluator.table().setValueSource(&pointValues);
    for (size_t k = 0; k < curves.size(); ++k) {
      const auto& fc = curves[k];
      solutions::SolutionCurve sc;
      sc.mode = modeNumbers[k];
      sc.cut = cutNumber;
      for (const auto& fp : fc.points) {
        // Twice: s first, then the output transformations with gc, s gc, s^2 gc.
        pointValues.clear();
        evaluator.setActives(fp.actives);
        pointValues.set(evaluator.expand(fp.q), evaluator.table().value("s"), fp.tangent);
        evaluator.setActives(fp.actives);
        const auto& table = evaluator.table();
        if (solution->params.empty()) {
          for (const auto& n : table.names()) {
            const auto& p = table.get(n);
            if (!p.determined) continue;
            if (!plotList.empty() && std::find(plotList.begin(), plotList.end(), n) == plotList.end() &&
                std::find(actives.begin(), actives.end(), n) == actives.end())
              continue;
            solution->params.push_back({n, p.description, unitsOf(p)});
          }
        }
        solutions::SolutionPoint sp;
        sp.values.resize(static_cast<Eigen::Index>(solution->params.size()));
        for (size_t j = 0; j < solution->params.size(); ++j) {
          const auto* p = table.find(solution->params[j].name);
          sp.values(static_cast<Eigen::Index>(j)) = p && p->determined ? p->external().real() : std::nan("");
        }
        sp.gc = evaluator.expand(fp.q);
        if (energy) {
          MatrixXcd D;
          std::vector<MatrixXcd> dD;
          evaluator.evaluate(fp.actives, D, dD);
          const Eigen::VectorXd w = solutions::cycleWork(D, fp.q);
          Eigen::VectorXcd wc = evaluator.expand(w.cast<cplx>());
          work[k].push_back(wc.real());
        }
        switch (fp.kind) {
          case solvers::PointKind::Start: sp.kind = solutions::PointKind::Start; break;
          case solvers::PointKind::Target: sp.kind = solutions::PointKind::Target; break;
          case solvers::PointKind::LimitPoint: sp.kind = solutions::PointKind::LimitPoint; break;
          case solvers::PointKind::Bound: sp.kind = solutions::PointKind::Bound; break;
          default: sp.kind = solutions::PointKind::Regular;
        }
        if (sp.kind == solutions::PointKind::Target) {
          // Keep only targets inside their windows (the tracker lists those in fc.targets).
          bool inside = false;
          for (const auto& t : fc.targets) inside = inside || (t.actives - fp.actives).norm() <= 1e-12 * (1.0 + fp.actives.norm());
          // Optima of optimize= paths are targets of "optimum".
          if (inside) sp.targetParam = fp.active >= 0 ? actives[fp.active] : std::string("optimum");
          else sp.kind = solutions::PointKind::Regular;
        }
        sc.points.push_back(std::move(sp));
      }
      // Termination message in external units.
      {
        std::ostringstream msg;
        if (divergence != DivergenceMethod::None || optimizing) msg << fc.message;
        else switch (fc.reason) {
          case solvers::Termination::Bound: {
            int a = fc.boundActive >= 0 ? fc.boundActive : vi;
            const auto& p = jobTable.get(actives[a]);
            double lastv = fc.points.empty() ? 0.0 : fc.points.back().actives(a) * p.factor();
            bool atMax = p.max && std::fabs(lastv - *p.max) <= 1e-6 * (1.0 + std::fabs(*p.max));
            msg << "Finished tracking: " << (atMax ? "max " : "min ") << actives[a] << " (" << fmt(lastv) << ") reached";
            break;
          }
          case solvers::Termination::MaxSteps: msg << "Finished tracking: maxstep (" << maxstep << ") reached"; break;
          default: msg << "Tracking stopped: " << solvers::terminationName(fc.reason) << (fc.message.empty() ? "" : ": " + fc.message);
        }
        sc.termination = msg.str();
      }
      solution->curves.push_back(std::move(sc));
    }

    // Printed summary: first, last and target points (every point with print=full).
    std::vector<int> printCols;
    auto addCol = [&](const std::string& n) {
      int col = solution->column(n);
      if (col >= 0 && std::find(printCols.begin(), printCols.end(), col) == printCols.end()) printCols.push_back(col);
    };
    for (const auto& a : actives) addCol(a);
    for (const auto& [n, cnt] : multi) addCol(n);
    for (const auto& n : printList)
      if (n != "full" && n != "nogc" && n != "matrices") addCol(n);
    const size_t firstNew = solution->curves.size() - curves.size();
    for (size_t k = firstNew; k < solution->curves.size(); ++k) {
      const auto& sc = solution->curves[k];
      out << "Mode " << sc.mode << (cutNumber ? ", cut " + std::to_string(cutNumber) : "") << ": "
          << sc.points.size() << " points\n";
      out << "  " << std::setw(8) << "";
      for (int col : printCols) {
        const auto& pc = solution->params[col];
        out << std::setw(14) << (pc.units.empty() ? pc.name : pc.name + "(" + pc.units + ")");
      }
      out << '\n';
      for (size_t i = 0; i < sc.points.size(); ++i) {
        const auto& sp = sc.points[i];
        const bool isTarget = sp.kind == solutions::PointKind::Target;
        if (!(printFull || i == 0 || i + 1 == sc.points.size() || isTarget)) continue;
        out << "  " << std::setw(8) << (isTarget ? "target" : i == 0 ? "first" : i + 1 == sc.points.size() ? "last" : "");
        for (int col : printCols) out << std::setw(14) << fmt(sp.values(col));
        if (printGc && energy) out << "   " << solutions::energySummary(work[k - firstNew][i], ctx.output.pageWidth - 40);
        else if (printGc) out << "   " << solutions::gcSummary(sp.gc, ctx.output.pageWidth - 40);
        out << '\n';
        if (isTarget) ++totalTargets;
      }
      out << "  " << sc.termination << '\n';
      for (const auto& g : goalDefs) {
        int col = solution->column(g.name);
        if (col < 0) continue;
        for (const auto& sp : sc.points) {
          double v = sp.values(col);
          auto it = goalBest.find(g.name);
          const bool wantMax = g.max;
          if (it == goalBest.end()) goalBest[g.name] = v;
          else it->second = wantMax ? std::max(it->second, v) : std::min(it->second, v);
        }
      }
    }

    // Plot files: one per cut unless nosplit.
    std::vector<formats::EsaCurve> cutCurves = solutions::esaCurves(*solution, {}, firstNew);
    if (split) {
      writePlot(plotName(static_cast<int>(c + 1)), cutCurves, append);
      out << "Plot file " << plotName(static_cast<int>(c + 1)) << " written\n";
    } else {
      plotCurves.insert(plotCurves.end(), cutCurves.begin(), cutCurves.end());
    }
  }
  if (!split) {
    writePlot(plotName(0), plotCurves, append);
    out << "Plot file " << plotName(0) << " written\n";
  }

  for (const auto& g : goalDefs) {
    const auto& p = jobTable.get(g.name);
    const bool wantMax = g.max;
    double limit = wantMax ? (p.max ? *p.max : 0.0) : (p.min ? *p.min : 0.0);
    auto it = goalBest.find(g.name);
    if (it == goalBest.end() || std::fabs(it->second - limit) > 1e-6 * (1.0 + std::fabs(limit)))
      *ctx.err << "stab: warning: goal " << g.name << "=" << (wantMax ? "max" : "min") << " (" << fmt(limit)
               << ") was not reached" << (it == goalBest.end() ? "" : "; the extreme reached is " + fmt(it->second))
               << '\n';
  }

  out << totalTargets << " target points found\n";
  ctx.database.put(solutions::solutionId(id), solution);
  ctx.database.put(solutions::targetId(id), std::make_shared<db::Matrix>(solution->targetMatrix()));
  if (ctx.output.timer > 0) {
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    *ctx.err << "stab timing: " << solution->curves.size() << " curves in " << fmt(secs, 4) << " s\n";
  }
}

namespace {

const solutions::Solution& solutionFor(const lang::FunctionCall& c) {
  auto* const* ctx = std::any_cast<Context*>(&c.host);
  if (!ctx || !*ctx) throw Error(c.name + ": no job database is available here", c.loc);
  try {
    static thread_local std::shared_ptr<solutions::Solution> keep;
    keep = solutions::findSolution((*ctx)->database, c.string(0));
    return *keep;
  } catch (Error& e) {
    throw Error(c.name + ": " + e.what(), c.loc);
  }
}

// Values agree to nsig significant figures when they differ by at most half a
// unit in the nsig-th figure of the larger: |a - b| <= 5 10^-nsig max(|a|, |b|).
bool agree(double a, double b, int64_t nsig) {
  return std::fabs(a - b) <= 5.0 * std::pow(10.0, -static_cast<double>(nsig)) * std::max(std::fabs(a), std::fabs(b));
}

}  // namespace

void registerStabFunctions() {
  auto& reg = lang::FunctionRegistry::instance();
  // targetValues(id, tparam, param): the param values (external units, ascending)
  // of the targets of tparam in solution id (decisions.md).
  reg.add("targetValues", [](const lang::FunctionCall& c) -> lang::RtValue {
    c.arity(3);
    const auto& sol = solutionFor(c);
    try {
      return sol.targetValues(c.string(1), c.string(2));
    } catch (Error& e) {
      throw Error(c.name + ": " + e.what(), c.loc);
    }
  });
  // checkTarget(id, tparam, param, values, nsig): true when the sorted target
  // values match `values` one for one to nsig significant figures; prints each
  // comparison (decisions.md).
  reg.add("checkTarget", [](const lang::FunctionCall& c) -> lang::RtValue {
    c.arity(5);
    const auto& sol = solutionFor(c);
    std::vector<double> got;
    try {
      got = sol.targetValues(c.string(1), c.string(2));
    } catch (Error& e) {
      throw Error(c.name + ": " + e.what(), c.loc);
    }
    std::vector<double> want = c.realVector(3);
    std::sort(want.begin(), want.end());
    const int64_t nsig = c.integer(4);
    std::ostream& out = c.out ? *c.out : std::cout;
    bool ok = got.size() == want.size();
    out << "checkTarget " << c.string(0) << ": " << c.string(2) << " at " << c.string(1) << " targets, "
        << got.size() << " found, " << want.size() << " expected (" << nsig << " significant figures)\n";
    for (size_t i = 0; i < std::max(got.size(), want.size()); ++i) {
      std::string g = i < got.size() ? fmt(got[i], 10) : "-";
      std::string w = i < want.size() ? fmt(want[i], 10) : "-";
      bool match = i < got.size() && i < want.size() && agree(got[i], want[i], nsig);
      ok = ok && match;
      out << "  " << g << " vs " << w << (match ? "  ok" : "  MISMATCH") << '\n';
    }
    return ok;
  });
}

}  // namespace flaps::commands
