// User-subroutine parameterization: see user_subroutine.h.
#include "flaps/parameterizations/user_subroutine.h"

#include <dirent.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csetjmp>
#include <cstring>
#include <deque>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "flaps/core/error.h"
#include "flaps/formats/esa.h"
#include "flaps/parameterizations/param_matrix.h"
#include "flaps/parameters/table.h"

namespace flaps::parameterizations {

using parameters::Ad;
using parameters::ParameterTable;
using cplx = std::complex<double>;

struct UserSubroutineMatrix::Recording {
  std::set<std::string> reads;
  const Resolver* resolve = nullptr;
  std::map<std::string, ParameterizedPtr> fetched;
};

namespace {

constexpr double kStep = 1e-3;       // relative central-difference step (Fortran derivatives)
constexpr double kNearPole = 1e-2;   // warn when |s - root| < 1% of |root|
constexpr double kZeroDenom = 1e-13; // |D(s)| below this times sum |a_k| |s|^k: the pole itself

// ------------------------------------------------------------------ diagnostics

std::ostream** gDiagnostics = nullptr;
std::ostream& diagnostics() { return gDiagnostics && *gDiagnostics ? **gDiagnostics : std::cerr; }

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(7);
  s << v;
  return s.str();
}

// The roots of a[0] x^n + ... + a[n].
std::vector<cplx> polynomialRoots(const std::vector<double>& a) {
  size_t lead = 0;
  while (lead < a.size() && a[lead] == 0.0) ++lead;
  const int n = static_cast<int>(a.size() - lead) - 1;
  if (n < 1) return {};
  if (n == 1) return {cplx(-a[lead + 1] / a[lead])};
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < n; ++k) c(0, k) = -a[lead + 1 + static_cast<size_t>(k)] / a[lead];
  for (int k = 1; k < n; ++k) c(k, k - 1) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(c, false);
  std::vector<cplx> r;
  for (int k = 0; k < n; ++k) r.push_back(es.eigenvalues()(k));
  std::sort(r.begin(), r.end(), [](cplx x, cplx y) { return x.imag() != y.imag() ? x.imag() < y.imag() : x.real() < y.real(); });
  return r;
}

// poles.esa: per subroutine and denominator (in call order), the roots of every distinct
// set of coefficients seen.
struct PoleCurve {
  std::set<std::vector<double>> seen;
  std::vector<std::array<double, 3>> rows;  // sigma, freq (external), order
};
struct PoleBook {
  std::mutex mutex;
  std::map<std::pair<std::string, int>, PoleCurve> curves;
  std::map<std::string, double> reported;  // closest approach reported per pole
  bool dirty = false;
  std::chrono::steady_clock::time_point last{};
  double sigmaFactor = 1.0 / (2.0 * M_PI), freqFactor = 1.0 / (2.0 * M_PI);
  void write() {
    if (!dirty) return;
    std::vector<formats::EsaCurve> out;
    for (const auto& [key, c] : curves) {
      formats::EsaCurve e;
      e.runid = key.first + "_denom" + std::to_string(key.second);
      e.params = {{"sigma", "real part of the pole", "Hz"}, {"freq", "frequency of the pole", "Hz"},
                  {"order", "degree of the denominator", ""}};
      e.values.resize(static_cast<Eigen::Index>(c.rows.size()), 3);
      for (size_t k = 0; k < c.rows.size(); ++k)
        for (int j = 0; j < 3; ++j) e.values(static_cast<Eigen::Index>(k), j) = c.rows[k][static_cast<size_t>(j)];
      e.target.assign(c.rows.size(), false);
      out.push_back(std::move(e));
    }
    try {
      formats::writeEsa("poles.esa", out);
    } catch (const std::exception& e) {
      diagnostics() << "warning: cannot write poles.esa: " << e.what() << '\n';
    }
    dirty = false;
    last = std::chrono::steady_clock::now();
  }
  ~PoleBook() {
    gDiagnostics = nullptr;  // the job's streams are gone by now
    write();
  }
};
PoleBook& poleBook() {
  static PoleBook b;
  return b;
}

// ------------------------------------------------------------------ crashes

thread_local const char* tCrashMessage = nullptr;  // set while user code runs
struct sigaction gPrevious[32];
char gTmpDir[4096];
constexpr int kCrashSignals[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL};

void say(const char* s) {
  size_t n = std::strlen(s);
  while (n > 0) {
    ssize_t w = ::write(2, s, n);
    if (w <= 0) return;
    s += w;
    n -= static_cast<size_t>(w);
  }
}

extern "C" void onUserCrash(int sig, siginfo_t*, void*) {
  if (!tCrashMessage) {
    // Not in user code: the previous disposition handles the fault when it recurs.
    sigaction(sig, &gPrevious[sig], nullptr);
    return;
  }
  say("\napex: ");
  say(tCrashMessage);
  say(sig == SIGSEGV ? " (SIGSEGV: invalid memory access)"
      : sig == SIGBUS ? " (SIGBUS: bad memory access)"
      : sig == SIGFPE ? " (SIGFPE: arithmetic exception, e.g. an integer division by zero)"
                      : " (SIGILL: illegal instruction)");
  say(". The job ends here; savefiles written before are complete (save writes a temporary file and renames "
      "it).\n");
  // The job's directory holds flat files only (data blocks, compiled code).
  if (gTmpDir[0]) {
    if (DIR* d = opendir(gTmpDir)) {
      char path[8192];
      while (dirent* e = readdir(d)) {
        if (std::strcmp(e->d_name, ".") == 0 || std::strcmp(e->d_name, "..") == 0) continue;
        std::snprintf(path, sizeof path, "%s/%s", gTmpDir, e->d_name);
        unlink(path);
      }
      closedir(d);
    }
    rmdir(gTmpDir);
  }
  _exit(3);
}

void installCrashHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (const char* t = std::getenv("axtmp")) {
      const char* base = std::strrchr(t, '/');
      if (base && std::strncmp(base + 1, "AxTmp", 5) == 0) std::snprintf(gTmpDir, sizeof gTmpDir, "%s", t);
    }
    // An alternate stack, so that a stack overflow in user code is reported too.
    static std::vector<char> stack(1 << 16);
    stack_t ss{};
    ss.ss_sp = stack.data();
    ss.ss_size = stack.size();
    sigaltstack(&ss, nullptr);
    struct sigaction sa{};
    sa.sa_sigaction = onUserCrash;
    sa.sa_flags = SA_SIGINFO | SA_ONSTACK;
    sigemptyset(&sa.sa_mask);
    for (int s : kCrashSignals) sigaction(s, &sa, &gPrevious[s]);
  });
}

// ------------------------------------------------------------------ one call

struct Fetched {
  ActiveDerivatives m;
  bool isComplex = false;
};

struct Denominator {
  std::vector<double> a;
  cplx s;
};

struct CallState {
  const UserSubroutineMatrix* self = nullptr;
  const ParameterTable* table = nullptr;
  const ParameterValues* values = nullptr;
  UserSubroutineMatrix::Recording* record = nullptr;
  const std::map<std::string, ParameterizedPtr>* fetchable = nullptr;
  size_t na = 0;          // gradient length handed to the code
  int direction = -1;     // central differences: inputs move along d/da_direction ...
  double t = 0.0;         // ... by t
  bool nominal = true;    // the unperturbed call: setpar and denominators count
  std::map<std::string, Ad> read;          // parameters read (value and gradient)
  std::map<std::string, Fetched> fetched;  // matrices fetched, evaluated once
  std::deque<std::vector<double>> buffers; // what fetch hands out, alive until the evaluation ends
  std::vector<Denominator> denominators;
  std::string error, fetchError;
  std::jmp_buf jump;
};

std::string nameOf(const char* p, long len) {
  std::string s(p, static_cast<size_t>(std::max(0L, len)));
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  size_t b = s.find_first_not_of(' ');
  return b == std::string::npos ? std::string() : s.substr(b);
}

// A parameter's value (internal or external units) and gradient, as the recipes see it.
Ad parameterAd(CallState& st, const std::string& name, bool external) {
  const auto* p = st.table->find(name);
  if (st.values) {
    auto it = st.values->find(name);
    if (it != st.values->end()) {
      const double f = p ? p->factor() : 1.0;
      return Ad(external ? it->second : it->second / f);
    }
  }
  if (!p) {
    std::string msg = "parameter '" + name + "' is not defined";
    const std::string near = nearestName(name, st.table->names());
    if (!near.empty()) msg += "; did you mean '" + near + "'?";
    throw Error(msg);
  }
  Ad a;
  if (st.values || st.record) {
    a = Ad(p->value);
  } else {
    if (!p->determined && !st.self->dependsOn().empty() &&
        std::find(st.self->dependsOn().begin(), st.self->dependsOn().end(), name) == st.self->dependsOn().end())
      throw Error("parameter '" + name + "' has no value here: the subroutine did not read it when the matrix was "
                  "made, so the analysis did not compute it; read every parameter on every call");
    a = st.table->ad(name);
  }
  if (!external) return a;
  const double f = p->factor();
  parameters::Gradient g(a.gradient().size());
  for (size_t j = 0; j < g.size(); ++j) g[j] = a.gradient()[j] * f;
  return Ad(a.value() * f, g);
}

extern "C" int hostParval(void* c, const char* name, long len, int external, double* value, double* grad) {
  auto& st = *static_cast<CallState*>(c);
  try {
    const std::string n = nameOf(name, len);
    // The calls for derivatives read the same parameters again: look each up once.
    const std::string key = external ? n + "@ext" : n;
    auto it = st.read.find(key);
    if (it == st.read.end()) {
      it = st.read.emplace(key, parameterAd(st, n, external != 0)).first;
      if (st.record) st.record->reads.insert(n);
    }
    const Ad& a = it->second;
    cplx v = a.value();
    if (st.direction >= 0) v += st.t * a.d(static_cast<size_t>(st.direction));
    value[0] = v.real();
    value[1] = v.imag();
    if (grad)
      for (size_t j = 0; j < st.na; ++j) {
        grad[2 * j] = a.d(j).real();
        grad[2 * j + 1] = a.d(j).imag();
      }
    return 0;
  } catch (const std::exception& e) {
    st.error = std::string(external ? "getpar" : "parval") + ": " + e.what();
    return 1;
  }
}

extern "C" int hostSetpar(void* c, const char* name, long len, double external) {
  auto& st = *static_cast<CallState*>(c);
  try {
    const std::string n = nameOf(name, len);
    const auto* p = st.table->find(n);
    if (!p) throw Error("parameter '" + n + "' is not defined; define it in the param or stab command, e.g. " + n +
                        "(description) = 0");
    if (p->state != parameters::ParamState::Fixed)
      throw Error("parameter '" + n + "' is " + parameters::stateName(p->state) +
                  "; setpar sets only fixed parameters (values computed in the subroutine, to plot)");
    if (!st.nominal) return 0;  // the perturbed calls of central differences do not count
    // The table is the caller's own (stab's private copy, the job's table in alge/print).
    const_cast<ParameterTable*>(st.table)->setValue(n, external);
    return 0;
  } catch (const std::exception& e) {
    st.error = std::string("setpar: ") + e.what();
    return 1;
  }
}

extern "C" int hostFetch(void* c, const char* name, long len, int* nr, int* nc, int* isComplex, const double** data,
                         const double** grad) {
  auto& st = *static_cast<CallState*>(c);
  try {
    const std::string n = nameOf(name, len);
    auto it = st.fetched.find(n);
    if (it == st.fetched.end()) {
      ParameterizedPtr m;
      if (st.record && st.record->resolve) {
        m = (*st.record->resolve)(n);
        if (m) st.record->fetched[n] = m;
      } else if (st.fetchable) {
        auto f = st.fetchable->find(n);
        if (f != st.fetchable->end()) m = f->second;
        else throw Error("matrix " + n + " was not fetched when the matrix was made, so it is not part of its recipe");
      }
      if (!m) throw Error("no matrix " + n + " in the database");
      Fetched f;
      f.isComplex = m->isComplex();
      if (st.values || st.record) f.m.value = m->evaluateAt(st.values ? *st.values : ParameterValues{}, *st.table);
      else f.m = m->evaluate(*st.table);
      it = st.fetched.emplace(n, std::move(f)).first;
    }
    const Fetched& f = it->second;
    const Eigen::Index size = f.m.value.size();
    auto& v = st.buffers.emplace_back(2 * static_cast<size_t>(size));
    for (Eigen::Index k = 0; k < size; ++k) {
      cplx x = f.m.value(k);
      if (st.direction >= 0 && static_cast<size_t>(st.direction) < f.m.dActive.size())
        x += st.t * f.m.dActive[static_cast<size_t>(st.direction)](k);
      v[2 * static_cast<size_t>(k)] = x.real();
      v[2 * static_cast<size_t>(k) + 1] = x.imag();
    }
    *nr = static_cast<int>(f.m.value.rows());
    *nc = static_cast<int>(f.m.value.cols());
    *isComplex = f.isComplex ? 1 : 0;
    *data = v.data();
    if (grad) {
      auto& g = st.buffers.emplace_back(2 * static_cast<size_t>(size) * std::max<size_t>(st.na, 1), 0.0);
      for (size_t j = 0; j < st.na && j < f.m.dActive.size(); ++j)
        for (Eigen::Index k = 0; k < size; ++k) {
          g[2 * (static_cast<size_t>(size) * j + static_cast<size_t>(k))] = f.m.dActive[j](k).real();
          g[2 * (static_cast<size_t>(size) * j + static_cast<size_t>(k)) + 1] = f.m.dActive[j](k).imag();
        }
      *grad = g.data();
    }
    return 0;
  } catch (const std::exception& e) {
    st.fetchError = std::string("fetch: ") + e.what();
    return 1;
  }
}

extern "C" const char* hostLastError(void* c) { return static_cast<CallState*>(c)->fetchError.c_str(); }

extern "C" void hostDenom(void* c, int order, const double* a, const double* s) {
  auto& st = *static_cast<CallState*>(c);
  if (!st.nominal) return;
  try {
    st.denominators.push_back({std::vector<double>(a, a + order + 1), cplx(s[0], s[1])});
  } catch (...) {
  }
}

extern "C" void hostError(void* c, const char* message) {
  auto& st = *static_cast<CallState*>(c);
  try {
    st.error = message;
  } catch (...) {
  }
}

extern "C" [[noreturn]] void hostFail(void* c) { std::longjmp(static_cast<CallState*>(c)->jump, 1); }

// Calls the code once; false (with st.error) when it failed.
bool invoke(LoadedCode& code, CallState& st, const std::string& crashMessage, int nr, int nc, double* a) {
  flaps_usersub_host h{};
  h.abi = FLAPS_USERSUB_ABI;
  h.call = &st;
  h.nactive = static_cast<int>(st.na);
  h.parval = hostParval;
  h.setpar = hostSetpar;
  h.fetch = hostFetch;
  h.lastError = hostLastError;
  h.denom = hostDenom;
  h.fail = hostFail;
  h.error = hostError;
  code.bind(&h);
  tCrashMessage = crashMessage.c_str();
  if (setjmp(st.jump) == 0) {
    code.entry(nr, nc, a);
    tCrashMessage = nullptr;
    return true;
  }
  tCrashMessage = nullptr;
  if (st.error.empty()) st.error = "the call failed";
  return false;
}

std::string pointText(const CallState& st) {
  std::ostringstream s;
  const auto& table = *st.table;
  if (st.values) {
    for (const auto& [n, v] : *st.values) s << (s.tellp() ? ", " : "") << n << " = " << fmt(v.real());
  } else {
    for (const auto& n : table.actives()) {
      const auto& p = table.get(n);
      s << (s.tellp() ? ", " : "") << n << " = " << fmt(p.external().real());
      if (p.conversion && !p.conversion->external.empty()) s << ' ' << p.conversion->external;
    }
  }
  return s.str();
}

std::string polyText(const std::vector<double>& a) {
  std::string s = "denom" + std::to_string(a.size()) + "(";
  for (size_t k = 0; k < a.size(); ++k) s += (k ? ", " : "") + fmt(a[k]);
  return s + ")";
}

// Records the denominators of a nominal call and checks s against their roots.
void checkDenominators(const CallState& st, const std::string& entry, const std::string& output) {
  if (st.denominators.empty()) return;
  auto& book = poleBook();
  std::lock_guard<std::mutex> lock(book.mutex);
  if (const auto* p = st.table->find("sigma")) book.sigmaFactor = p->factor();
  if (const auto* p = st.table->find("freq")) book.freqFactor = p->factor();
  for (size_t k = 0; k < st.denominators.size(); ++k) {
    const auto& d = st.denominators[k];
    const int index = static_cast<int>(k) + 1;
    auto& curve = book.curves[{entry, index}];
    std::vector<cplx> roots = polynomialRoots(d.a);
    if (curve.seen.size() < 2000 && curve.seen.insert(d.a).second) {
      for (const auto& r : roots)
        if (r.imag() >= 0.0)
          curve.rows.push_back({r.real() * book.sigmaFactor, r.imag() * book.freqFactor, double(d.a.size() - 1)});
      book.dirty = true;
    }
    // |D(s)| against the size of its terms: zero at a root.
    cplx value = d.a[0];
    double scale = std::abs(d.a[0]) * std::pow(std::abs(d.s), double(d.a.size() - 1));
    for (size_t i = 1; i < d.a.size(); ++i) {
      value = value * d.s + d.a[i];
      scale += std::abs(d.a[i]) * std::pow(std::abs(d.s), double(d.a.size() - 1 - i));
    }
    size_t nearest = 0;
    double dist = HUGE_VAL;
    for (size_t r = 0; r < roots.size(); ++r) {
      const double rel = std::abs(d.s - roots[r]) / std::max(std::abs(roots[r]), 1e-300);
      if (rel < dist) {
        dist = rel;
        nearest = r;
      }
    }
    auto sText = [&](cplx z) {
      return "(" + fmt(z.real() * book.sigmaFactor) + ", " + fmt(z.imag() * book.freqFactor) + ") Hz";
    };
    const std::string what = "user subroutine " + entry + " (matrix " + output + "): denominator " +
                             std::to_string(index) + ", " + polyText(d.a);
    if (scale > 0.0 && std::abs(value) <= kZeroDenom * scale)
      throw Error(what + ", vanishes at s = (sigma, freq) " + sText(d.s) + ", " + pointText(st) +
                  ": s is a pole of the control law (7.8.1), where the matrix is infinite");
    if (roots.empty() || dist >= kNearPole) continue;
    const std::string key = entry + "#" + std::to_string(index) + "#" + std::to_string(nearest) + "#" + polyText(d.a);
    auto it = book.reported.find(key);
    if (it != book.reported.end() && dist > 0.1 * it->second) continue;
    book.reported[key] = dist;
    diagnostics() << "warning: " << what << ": s = (sigma, freq) " << sText(d.s) << " is within "
                  << fmt(100.0 * dist) << "% of its root " << sText(roots[nearest]) << " at " << pointText(st)
                  << ": a pole of the control law (7.8.1); near it the matrix is large and tracking may jump "
                     "between modes (poles.esa has the roots)\n";
  }
  const auto now = std::chrono::steady_clock::now();
  if (book.dirty && now - book.last > std::chrono::seconds(1)) book.write();
}

void checkFinite(const ActiveDerivatives& r, const CallState& st, const std::string& entry, const std::string& output) {
  auto bad = [](const Eigen::MatrixXcd& m, Eigen::Index& i, Eigen::Index& j) {
    for (j = 0; j < m.cols(); ++j)
      for (i = 0; i < m.rows(); ++i)
        if (!std::isfinite(m(i, j).real()) || !std::isfinite(m(i, j).imag())) return true;
    return false;
  };
  Eigen::Index i = 0, j = 0;
  std::string what;
  if (bad(r.value, i, j)) what = "element";
  for (size_t k = 0; what.empty() && k < r.dActive.size(); ++k)
    if (bad(r.dActive[k], i, j)) what = "derivative with respect to " + st.table->actives()[k] + " of element";
  if (what.empty()) return;
  throw Error("user subroutine " + entry + " (matrix " + output + "): the " + what + " (" + std::to_string(i + 1) +
              "," + std::to_string(j + 1) + ") is not finite at " + pointText(st) +
              (st.denominators.empty() ? std::string() : " (a denominator at a pole? see poles.esa)"));
}

std::mutex& loadMutex() {
  static std::mutex m;
  return m;
}

}  // namespace

void setUserDiagnostics(std::ostream** stream) { gDiagnostics = stream; }

void flushPoles() {
  auto& book = poleBook();
  std::lock_guard<std::mutex> lock(book.mutex);
  book.write();
}

UserSubroutineMatrix::UserSubroutineMatrix(UserSource source, ParameterizedPtr nominal, Eigen::Index rows,
                                           Eigen::Index cols, std::optional<bool> datatype, std::string outputName)
    : src_(std::move(source)),
      nominal_(std::move(nominal)),
      rows_(rows),
      cols_(cols),
      datatype_(datatype),
      output_(std::move(outputName)) {
  if (rows_ < 1 || cols_ < 1)
    throw Error("user subroutine: the matrix would be " + std::to_string(rows_) + " by " + std::to_string(cols_));
  if (nominal_ && (nominal_->rows() > rows_ || nominal_->cols() > cols_))
    throw Error("user subroutine: the nominal matrix is larger than the output");
  const UserSignature sig = analyze(src_);
  entry_ = sig.entry;
  bool c = true;
  if (src_.language == UserLanguage::Fortran) c = sig.isComplex;
  if (datatype_) c = *datatype_;
  setComplex(c);
}

const std::string& UserSubroutineMatrix::crashMessage(const LoadedCode& lc) const {
  std::lock_guard<std::mutex> g(loadMutex());
  if (crash_.empty())
    crash_ = "user subroutine " + entry_ + " (" + (src_.origin.dataBlock ? "data block \"" : "file \"") +
             src_.origin.name + "\", " + (src_.origin.file.empty() ? src_.origin.name : src_.origin.file) + " line " +
             std::to_string(src_.origin.firstLine - 1 + std::max(1, lc.signature.line)) +
             ") crashed while evaluating matrix " + output_;
  return crash_;
}

LoadedCode& UserSubroutineMatrix::code() const {
  std::lock_guard<std::mutex> g(loadMutex());
  if (!code_) {
    code_ = loadUserCode(src_);
    installCrashHandlers();
  }
  return *code_;
}

void UserSubroutineMatrix::prepare(const ParameterTable& table, const Resolver& resolve) {
  code();
  Recording rec;
  rec.resolve = &resolve;
  ParameterValues none;
  run(table, &none, &rec);
  reads_.assign(rec.reads.begin(), rec.reads.end());
  fetched_ = std::move(rec.fetched);
  flushPoles();
}

std::vector<std::string> UserSubroutineMatrix::dependsOn() const {
  std::vector<std::string> names = reads_;
  auto add = [&](const std::vector<std::string>& v) {
    for (const auto& n : v)
      if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  };
  if (nominal_) add(nominal_->dependsOn());
  for (const auto& [n, m] : fetched_) add(m->dependsOn());
  return names;
}

ActiveDerivatives UserSubroutineMatrix::run(const ParameterTable& table, const ParameterValues* values,
                                            Recording* record) const {
  LoadedCode& lc = code();
  const size_t na = values ? 0 : table.actives().size();
  const bool cpp = src_.language == UserLanguage::Cpp;
  const bool fortranComplex = lc.signature.isComplex;
  const Eigen::Index nr = rows_, nc = cols_, n = nr * nc;

  // The nominal matrix, padded to the output's size.
  Eigen::MatrixXcd V0 = Eigen::MatrixXcd::Zero(nr, nc);
  std::vector<Eigen::MatrixXcd> D0(na, Eigen::MatrixXcd::Zero(nr, nc));
  if (nominal_) {
    if (values) {
      const Eigen::MatrixXcd v = nominal_->evaluateAt(*values, table);
      V0.topLeftCorner(v.rows(), v.cols()) = v;
    } else {
      ActiveDerivatives r = nominal_->evaluate(table);
      V0.topLeftCorner(r.value.rows(), r.value.cols()) = r.value;
      for (size_t j = 0; j < na && j < r.dActive.size(); ++j)
        D0[j].topLeftCorner(r.value.rows(), r.value.cols()) = r.dActive[j];
    }
  }

  const std::string& crash = crashMessage(lc);
  auto failed = [&](const CallState& st) {
    return Error("user subroutine " + entry_ + " (matrix " + output_ + "): " + st.error + " (at " + pointText(st) + ")");
  };

  // A subroutine that fetches a matrix made by itself would wait for its own lock.
  thread_local std::set<const LoadedCode*> running;
  if (running.count(&lc))
    throw Error("user subroutine " + entry_ + " (matrix " + output_ + ") is called again while it runs (it "
                "fetches a matrix made by the same code); that recursion is not supported");
  std::lock_guard<std::mutex> guard(lc.lock);
  struct Running {
    const LoadedCode* lc;
    ~Running() { running.erase(lc); }
  } mark{*running.insert(&lc).first};
  CallState st;
  st.self = this;
  st.table = &table;
  st.values = values;
  st.record = record;
  st.fetchable = &fetched_;
  ActiveDerivatives out;

  if (cpp) {
    st.na = na;
    std::vector<double> a(2 * static_cast<size_t>(n) * (1 + na));
    for (Eigen::Index k = 0; k < n; ++k) {
      a[2 * k] = V0(k).real();
      a[2 * k + 1] = V0(k).imag();
      for (size_t j = 0; j < na; ++j) {
        a[2 * (n * (j + 1) + k)] = D0[j](k).real();
        a[2 * (n * (j + 1) + k) + 1] = D0[j](k).imag();
      }
    }
    if (!invoke(lc, st, crash, static_cast<int>(nr), static_cast<int>(nc), a.data())) throw failed(st);
    out.value.resize(nr, nc);
    out.dActive.assign(na, Eigen::MatrixXcd(nr, nc));
    for (Eigen::Index k = 0; k < n; ++k) {
      out.value(k) = cplx(a[2 * k], a[2 * k + 1]);
      for (size_t j = 0; j < na; ++j) out.dActive[j](k) = cplx(a[2 * (n * (j + 1) + k)], a[2 * (n * (j + 1) + k) + 1]);
    }
  } else {
    // One call of the Fortran code with every input moved by t along d/da_direction.
    std::vector<double> a(static_cast<size_t>(n) * (fortranComplex ? 2 : 1));
    auto call = [&](int direction, double t) -> Eigen::MatrixXcd {
      st.direction = direction;
      st.t = t;
      st.nominal = direction < 0;
      for (Eigen::Index k = 0; k < n; ++k) {
        cplx x = V0(k);
        if (direction >= 0) x += t * D0[static_cast<size_t>(direction)](k);
        if (fortranComplex) {
          a[2 * k] = x.real();
          a[2 * k + 1] = x.imag();
        } else {
          a[k] = x.real();
        }
      }
      if (!invoke(lc, st, crash, static_cast<int>(nr), static_cast<int>(nc), a.data())) throw failed(st);
      Eigen::MatrixXcd r(nr, nc);
      for (Eigen::Index k = 0; k < n; ++k) r(k) = fortranComplex ? cplx(a[2 * k], a[2 * k + 1]) : cplx(a[k], 0.0);
      return r;
    };
    out.value = call(-1, 0.0);
    const std::vector<Denominator> denominators = st.denominators;
    out.dActive.assign(na, Eigen::MatrixXcd::Zero(nr, nc));
    for (size_t j = 0; j < na; ++j) {
      bool varies = !D0[j].isZero(0.0);
      for (const auto& [name, ad] : st.read) varies = varies || ad.d(j) != 0.0;
      for (const auto& [name, f] : st.fetched) varies = varies || (j < f.m.dActive.size() && !f.m.dActive[j].isZero(0.0));
      if (!varies) continue;
      const std::string& an = table.actives()[j];
      const auto& p = table.get(an);
      double scale = std::max(std::abs(p.value.real()), 0.1);
      if (p.min && p.max) scale = std::max(scale, 1e-2 * std::abs(*p.max - *p.min) / p.factor());
      const double h = kStep * scale;
      const Eigen::MatrixXcd d1 = (call(int(j), h) - call(int(j), -h)) / (2.0 * h);
      const Eigen::MatrixXcd d2 = (call(int(j), 0.5 * h) - call(int(j), -0.5 * h)) / h;
      out.dActive[j] = d2 + (d2 - d1) / 3.0;
    }
    st.denominators = denominators;
    st.direction = -1;
  }
  if (!isComplex()) {
    out.value = out.value.real().cast<cplx>();
    for (auto& d : out.dActive) d = d.real().cast<cplx>();
  }
  checkDenominators(st, entry_, output_);
  checkFinite(out, st, entry_, output_);
  return out;
}

ActiveDerivatives UserSubroutineMatrix::evaluate(const ParameterTable& table) const { return run(table, nullptr, nullptr); }

Eigen::MatrixXcd UserSubroutineMatrix::evaluateAt(const ParameterValues& values, const ParameterTable& table) const {
  return run(table, &values, nullptr).value;
}

void UserSubroutineMatrix::write(xdr::Writer& out) const {
  putTag(out, "usersub", 1);
  out.putInt32(static_cast<int32_t>(src_.language));
  out.putString(src_.entry);
  out.putString(src_.text);
  out.putString(src_.origin.name);
  out.putString(src_.origin.file);
  out.putInt32(src_.origin.firstLine);
  out.putBool(src_.origin.dataBlock);
  out.putInt64(rows_);
  out.putInt64(cols_);
  out.putInt32(datatype_ ? (*datatype_ ? 2 : 1) : 0);
  out.putBool(isComplex());
  out.putString(output_);
  out.putStrings(reads_);
  out.putBool(nominal_ != nullptr);
  if (nominal_) writeNested(out, *nominal_);
  out.putUint64(fetched_.size());
  for (const auto& [n, m] : fetched_) {
    out.putString(n);
    writeNested(out, *m);
  }
}

std::unique_ptr<db::Object> UserSubroutineMatrix::read(xdr::Reader& in) {
  getTag(in, "usersub", 1);
  auto m = std::make_unique<UserSubroutineMatrix>();
  const int32_t lang = in.getInt32();
  if (lang != 0 && lang != 1) in.fail("unknown user-subroutine language " + std::to_string(lang));
  m->src_.language = static_cast<UserLanguage>(lang);
  m->src_.entry = in.getString();
  m->src_.text = in.getString();
  m->src_.origin.name = in.getString();
  m->src_.origin.file = in.getString();
  m->src_.origin.firstLine = in.getInt32();
  m->src_.origin.dataBlock = in.getBool();
  m->rows_ = in.getInt64();
  m->cols_ = in.getInt64();
  if (m->rows_ < 1 || m->cols_ < 1 || m->rows_ > 1000000 || m->cols_ > 1000000 || m->rows_ * m->cols_ > 100000000)
    in.fail("user-subroutine matrix of impossible size");
  const int32_t dt = in.getInt32();
  if (dt == 1) m->datatype_ = false;
  if (dt == 2) m->datatype_ = true;
  m->setComplex(in.getBool());
  m->output_ = in.getString();
  m->reads_ = in.getStrings();
  if (in.getBool()) {
    m->nominal_ = readNested(in);
    if (m->nominal_->rows() > m->rows_ || m->nominal_->cols() > m->cols_) in.fail("user-subroutine nominal matrix too large");
  }
  const size_t nf = in.getCount(8);
  for (size_t k = 0; k < nf; ++k) {
    std::string n = in.getString();
    m->fetched_[n] = readNested(in);
  }
  try {
    m->entry_ = analyze(m->src_).entry;
  } catch (const Error& e) {
    in.fail(std::string("user subroutine: ") + e.what());
  }
  return m;
}

std::string UserSubroutineMatrix::describe() const {
  return ParameterizedMatrix::describe() + " by " + languageName(src_.language) + " subroutine " + entry_;
}

bool UserSubroutineMatrix::print(std::ostream& out, const db::PrintSettings&) const {
  out << describe() << '\n';
  out << "  code: " << (src_.origin.dataBlock ? "data block " : "file ") << src_.origin.name << ", "
      << languageName(src_.language) << (src_.language == UserLanguage::Fortran ? ", derivatives by central differences"
                                                                                : ", derivatives by AD")
      << '\n';
  if (nominal_) out << "  nominal matrix: " << nominal_->describe() << '\n';
  else out << "  nominal matrix: zeros\n";
  for (const auto& [n, m] : fetched_) out << "  fetches " << n << ": " << m->describe() << '\n';
  return true;
}

void registerUserSubroutineKind() { db::registerKind("usersub", &UserSubroutineMatrix::read); }

}  // namespace flaps::parameterizations
