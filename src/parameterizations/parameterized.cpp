#include "flaps/parameterizations/parameterized.h"

#include <algorithm>
#include <ostream>
#include <set>
#include <sstream>

#include "flaps/core/error.h"
#include "flaps/parameterizations/element_ops.h"
#include "flaps/parameterizations/user_subroutine.h"
#include "flaps/parameters/table.h"

namespace flaps::parameterizations {

using parameters::Ad;
using parameters::ParameterTable;

ParameterizedMatrix ParameterizedMatrix::constant(Eigen::MatrixXcd value, bool isComplex) {
  ParameterizedMatrix m;
  m.constant_ = std::move(value);
  m.isComplex_ = isComplex;
  return m;
}

ParameterizedMatrix ParameterizedMatrix::interpolation(TensorSpline spline) {
  ParameterizedMatrix m;
  m.base_ = Base::Spline;
  m.isComplex_ = spline.isComplex();
  m.spline_ = std::move(spline);
  return m;
}

ParameterizedMatrix ParameterizedMatrix::rationalApproximation(RationalApprox rfa) {
  ParameterizedMatrix m;
  m.base_ = Base::Rfa;
  m.isComplex_ = true;
  m.rfa_ = std::move(rfa);
  return m;
}

ParameterizedMatrix ParameterizedMatrix::controlLaw(AbcdRecipe recipe) {
  const auto& law = recipe.law;
  if (!recipe.output) throw Error("ABCD control law: no KE or E matrix");
  const Eigen::Index ne = law.ne();
  auto checkNames = [&](const std::vector<std::string>& names, int channels, const char* what) {
    if (names.size() > 1 && static_cast<int>(names.size()) != channels)
      throw Error(std::string("ABCD control law: ") + std::to_string(names.size()) + " " + what +
                  " parameters; give one for all channels or one for each of the " +
                  std::to_string(channels));
  };
  checkNames(recipe.igain, law.ni(), "igain");
  checkNames(recipe.iphase, law.ni(), "iphase");
  checkNames(recipe.ogain, law.no(), "ogain");
  checkNames(recipe.ophase, law.no(), "ophase");
  const Eigen::Index outRows = recipe.output->rows(), outCols = recipe.output->cols();
  if (recipe.stiffness) {
    const auto& k = *recipe.stiffness;
    if (k.rows() != ne || k.cols() != outRows)
      throw Error("ABCD control law: the stiffness matrix is " + std::to_string(k.rows()) + " by " +
                  std::to_string(k.cols()) + "; with psi of " + std::to_string(ne) +
                  " columns and E of " + std::to_string(outRows) + " rows it must be " +
                  std::to_string(ne) + " by " + std::to_string(outRows));
  } else if (outRows != ne) {
    throw Error("ABCD control law: KE has " + std::to_string(outRows) + " rows, psi has " +
                std::to_string(ne) + " columns (both are the number of generalized coordinates)");
  }
  if (outCols != law.no())
    throw Error("ABCD control law: the " + std::string(recipe.stiffness ? "E" : "KE") + " matrix has " +
                std::to_string(outCols) + " columns, the ABCD file " + std::to_string(law.no()) +
                " outputs");
  ParameterizedMatrix m;
  m.base_ = Base::Abcd;
  m.isComplex_ = true;
  m.abcd_ = std::move(recipe);
  return m;
}

ParameterizedMatrix ParameterizedMatrix::nested(ParameterizedPtr base) {
  if (!base) throw Error("parameterized matrix: no base matrix");
  ParameterizedMatrix m;
  m.base_ = Base::Nested;
  m.isComplex_ = base->isComplex();
  m.nested_ = std::move(base);
  return m;
}

Eigen::Index ParameterizedMatrix::rows() const {
  switch (base_) {
    case Base::Nested: return nested_->rows();
    case Base::Spline: return spline_->rows();
    case Base::Rfa: return rfa_->rows();
    case Base::Abcd: return abcd_->law.ne() + abcd_->law.ns();
    default: return constant_.rows();
  }
}
Eigen::Index ParameterizedMatrix::cols() const {
  switch (base_) {
    case Base::Nested: return nested_->cols();
    case Base::Spline: return spline_->cols();
    case Base::Rfa: return rfa_->cols();
    case Base::Abcd: return abcd_->law.ne() + abcd_->law.ns();
    default: return constant_.cols();
  }
}

std::vector<std::string> ParameterizedMatrix::dependsOn() const {
  std::vector<std::string> names;
  auto add = [&](const std::string& n) {
    if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  };
  auto addAll = [&](const std::vector<std::string>& v) {
    for (const auto& n : v) add(n);
  };
  if (spline_) addAll(spline_->names());
  if (rfa_) add("p");
  if (nested_) addAll(nested_->dependsOn());
  if (abcd_) {
    add("s");
    add(abcd_->law.data().parameter);
    addAll(abcd_->igain);
    addAll(abcd_->iphase);
    addAll(abcd_->ogain);
    addAll(abcd_->ophase);
    addAll(abcd_->output->dependsOn());
    if (abcd_->stiffness) addAll(abcd_->stiffness->dependsOn());
  }
  for (const auto& b : branch_) {
    add(b.parameter);
    addAll(b.mass->dependsOn());
  }
  for (const auto& d : damping_) add(d.parameter);
  for (const auto& e : elements_)
    for (const auto& n : e.equation.refs().parameters) add(n);
  for (const auto& [mid, m] : elementMatrices_) addAll(m->dependsOn());
  return names;
}

std::vector<std::string> ParameterizedMatrix::valueNames() const {
  auto names = dependsOn();
  if (nested_)
    for (const auto& n : nested_->valueNames())
      if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  if (rfa_)
    for (const char* n : {"rfr", "rfi"})
      if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  return names;
}

namespace {

// A parameter's value as the recipe needs it (external or internal units) with its gradient
// with respect to the actives; a value given in mid{...} is a constant.
Ad parameterValue(const ParameterTable& table, const std::string& name, const ParameterValues* values,
                  bool external) {
  const auto* p = table.find(name);
  if (values) {
    auto it = values->find(name);
    if (it != values->end()) {
      double f = p ? p->factor() : 1.0;
      return Ad(external ? it->second : it->second / f);
    }
  }
  if (!p)
    throw Error("the parameterized matrix depends on parameter '" + name + "', which is not defined");
  if (values) return Ad(external ? p->external() : p->value);
  Ad a = table.ad(name);
  if (!external) return a;
  const double f = p->factor();
  parameters::Gradient g(a.gradient().size());
  for (size_t j = 0; j < g.size(); ++j) g[j] = a.gradient()[j] * f;
  return Ad(a.value() * f, g);
}

// Element equations see parameters in internal units (5.2: computations are in
// internal units, so "freq77*freq77*AEMHH[7,7]" of 6.3.1 is omega^2 times the
// mass for freq77<HZPRS>) with their gradients with respect to the actives, and
// `[]` as the element after the earlier steps.
ActiveDerivatives evaluateNested(const ParameterizedMatrix& m, const ParameterTable& table,
                                 const ParameterValues* values) {
  if (!values) return m.evaluate(table);
  ActiveDerivatives r;
  r.value = m.evaluateAt(*values, table);
  return r;
}

class ElementContext : public parameters::EquationContext {
 public:
  ElementContext(const ParameterTable& table, const ParameterValues* values,
                 const std::map<std::string, ParameterizedPtr>& matrices)
      : table_(table), values_(values), matrices_(matrices) {}
  Ad parameter(const std::string& name) override { return parameterValue(table_, name, values_, false); }
  Ad currentElement() override { return current_; }
  Ad matrixElement(const std::string& mid, int row, int col) override {
    auto it = matrices_.find(mid);
    if (it == matrices_.end())
      throw Error("element equation: matrix \"" + mid + "\" is not part of the recipe");
    auto c = cache_.find(mid);
    if (c == cache_.end()) c = cache_.emplace(mid, evaluateNested(*it->second, table_, values_)).first;
    const ActiveDerivatives& m = c->second;
    if (row < 1 || col < 1 || row > m.value.rows() || col > m.value.cols())
      throw Error("element equation: \"" + mid + "\"[" + std::to_string(row) + "," + std::to_string(col) +
                  "] is outside the " + std::to_string(m.value.rows()) + " by " + std::to_string(m.value.cols()) +
                  " matrix");
    parameters::Gradient g(m.dActive.size());
    for (size_t j = 0; j < g.size(); ++j) g[j] = m.dActive[j](row - 1, col - 1);
    return Ad(m.value(row - 1, col - 1), g);
  }
  Ad current_;

 private:
  const ParameterTable& table_;
  const ParameterValues* values_;
  const std::map<std::string, ParameterizedPtr>& matrices_;
  std::map<std::string, ActiveDerivatives> cache_;
};

// The library's step functions carry derivatives keyed by name: actives get reserved names.
std::string activeKey(size_t j) { return "\x01" + std::to_string(j); }
ParamMatrix keyed(const Eigen::MatrixXcd& v, const std::vector<Eigen::MatrixXcd>& d) {
  ParamMatrix pm;
  pm.value = v;
  for (size_t j = 0; j < d.size(); ++j) pm.deriv[activeKey(j)] = d[j];
  return pm;
}
void unkey(const ParamMatrix& pm, const Ad& stepParameter, const std::string& stepKey, Eigen::MatrixXcd& v,
           std::vector<Eigen::MatrixXcd>& d) {
  v = pm.value;
  const Eigen::MatrixXcd dStep = pm.derivative(stepKey);
  for (size_t j = 0; j < d.size(); ++j) {
    d[j] = pm.derivative(activeKey(j));
    if (stepParameter.d(j) != 0.0) d[j] += dStep * stepParameter.d(j);
  }
}

}  // namespace

ActiveDerivatives ParameterizedMatrix::run(const ParameterTable& table, const ParameterValues* values) const {
  const size_t na = values ? 0 : table.actives().size();
  ActiveDerivatives out;
  Eigen::MatrixXcd& V = out.value;
  std::vector<Eigen::MatrixXcd>& D = out.dActive;
  auto zeros = [&] { D.assign(na, Eigen::MatrixXcd::Zero(V.rows(), V.cols())); };

  switch (base_) {
    case Base::Constant:
      V = constant_;
      zeros();
      break;
    case Base::Nested:
      out = evaluateNested(*nested_, table, values);
      if (values) zeros();
      break;
    case Base::Spline: {
      std::vector<Ad> coords;
      std::vector<double> x;
      for (const auto& n : spline_->names()) {
        coords.push_back(parameterValue(table, n, values, true));
        if (coords.back().value().imag() != 0.0)  // never silently its real part (issue 17.4)
          throw Error("interpolation is over real values of " + n + ", which has the complex value (" +
                      std::to_string(coords.back().value().real()) + "+i" +
                      std::to_string(coords.back().value().imag()) + ")");
        x.push_back(coords.back().real());
      }
      ParamMatrix pm = spline_->evaluate(x);
      V = pm.value;
      zeros();
      for (size_t k = 0; k < coords.size(); ++k) {
        auto it = pm.deriv.find(spline_->names()[k]);
        if (it == pm.deriv.end()) continue;
        for (size_t j = 0; j < na; ++j)
          if (coords[k].d(j) != 0.0) D[j] += it->second * coords[k].d(j);
      }
      break;
    }
    case Base::Rfa: {
      Ad p;
      if (values && (values->count("rfr") || values->count("rfi")) && !values->count("p")) {
        Ad rr = parameterValue(table, "rfr", values, true), ri = parameterValue(table, "rfi", values, true);
        p = Ad(cplx(rr.real(), ri.real()));
      } else {
        p = parameterValue(table, "p", values, false);
      }
      V = rfa_->value(p.value());
      zeros();
      if (na) {
        const Eigen::MatrixXcd dQ = rfa_->derivative(p.value());
        for (size_t j = 0; j < na; ++j)
          if (p.d(j) != 0.0) D[j] = dQ * p.d(j);
      }
      break;
    }
    case Base::Abcd: {
      const auto& r = *abcd_;
      const auto& law = r.law;
      ControlLawState st;
      const Ad s = parameterValue(table, "s", values, false);
      const Ad x = parameterValue(table, law.data().parameter, values, true);
      st.s = s.value();
      st.x = x.real();
      auto channels = [&](const std::vector<std::string>& names, double dflt, Eigen::VectorXd& v,
                          std::vector<Ad>& ads) {
        if (names.empty()) {
          v = Eigen::VectorXd::Constant(1, dflt);
          return;
        }
        v.resize(static_cast<Eigen::Index>(names.size()));
        for (size_t c = 0; c < names.size(); ++c) {
          ads.push_back(parameterValue(table, names[c], values, false));
          v(static_cast<Eigen::Index>(c)) = ads.back().real();
        }
      };
      std::vector<Ad> ig, ip, og, op;
      channels(r.igain, 1.0, st.igain, ig);
      channels(r.iphase, 0.0, st.iphase, ip);
      channels(r.ogain, 1.0, st.ogain, og);
      channels(r.ophase, 0.0, st.ophase, op);
      ActiveDerivatives e = evaluateNested(*r.output, table, values);
      std::vector<Eigen::MatrixXcd> dKE(na);
      if (r.stiffness) {
        ActiveDerivatives k = evaluateNested(*r.stiffness, table, values);
        st.KE = k.value * e.value;
        for (size_t j = 0; j < na; ++j) dKE[j] = k.dActive[j] * e.value + k.value * e.dActive[j];
      } else {
        st.KE = e.value;
        for (size_t j = 0; j < na; ++j) dKE[j] = e.dActive[j];
      }
      ControlLawValue t = law.evaluate(st);
      V = t.T;
      zeros();
      auto addChannels = [&](const std::vector<Ad>& ads, const std::vector<Eigen::MatrixXcd>& dT, size_t j) {
        if (ads.empty()) return;
        for (size_t c = 0; c < dT.size(); ++c) {
          const cplx g = ads.size() == 1 ? ads[0].d(j) : ads[c].d(j);
          if (g != 0.0) D[j] += dT[c] * g;
        }
      };
      for (size_t j = 0; j < na; ++j) {
        if (s.d(j) != 0.0) D[j] += t.dTds * s.d(j);
        if (x.d(j) != 0.0) D[j] += t.dTdx * x.d(j);
        addChannels(ig, t.dIgain, j);
        addChannels(ip, t.dIphase, j);
        addChannels(og, t.dOgain, j);
        addChannels(op, t.dOphase, j);
        if (dKE[j].size() && !dKE[j].isZero(0.0)) D[j] += law.dTdKE(st, dKE[j]);
      }
      break;
    }
  }

  for (const auto& b : branch_) {
    ActiveDerivatives m = evaluateNested(*b.mass, table, values);
    m.dActive.resize(na, Eigen::MatrixXcd::Zero(m.value.rows(), m.value.cols()));
    const Ad w = parameterValue(table, b.parameter, values, false);
    ParamMatrix r = branchModeFrequency(keyed(V, D), keyed(m.value, m.dActive), b.gc, w.real(), "\x02");
    unkey(r, w, "\x02", V, D);
  }
  for (const auto& d : damping_) {
    const Ad g = parameterValue(table, d.parameter, values, false);
    ParamMatrix r = structuralDampingGc(keyed(V, D), d.gcs, g.real(), "\x02");
    unkey(r, g, "\x02", V, D);
  }
  if (!elements_.empty()) {
    ElementContext ctx(table, values, elementMatrices_);
    const Eigen::MatrixXcd nominal = V;
    const std::vector<Eigen::MatrixXcd> nominalD = D;
    for (const auto& e : elements_) {
      const int i = e.row - 1, k = e.col - 1;
      parameters::Gradient g(na);
      for (size_t j = 0; j < na; ++j) g[j] = nominalD[j](i, k);
      ctx.current_ = Ad(nominal(i, k), g);
      Ad v = e.equation.evaluate(ctx);
      V(i, k) = v.value();
      for (size_t j = 0; j < na; ++j) D[j](i, k) = v.d(j);
    }
  }
  return out;
}

ActiveDerivatives ParameterizedMatrix::evaluate(const ParameterTable& table) const { return run(table, nullptr); }

Eigen::MatrixXcd ParameterizedMatrix::evaluateAt(const ParameterValues& values, const ParameterTable& table) const {
  return run(table, &values).value;
}

Eigen::MatrixXcd ParameterizedMatrix::evaluateAt(const std::map<std::string, double>& values,
                                                 const ParameterTable& table) const {
  ParameterValues v;
  for (const auto& [n, x] : values) v[n] = x;
  return evaluateAt(v, table);
}

void ParameterizedMatrix::write(xdr::Writer& out) const {
  putTag(out, "parammatrix", 2);
  out.putBool(isComplex_);
  out.putInt32(static_cast<int32_t>(base_));
  switch (base_) {
    case Base::Constant: putMatrix(out, constant_); break;
    case Base::Spline: spline_->write(out); break;
    case Base::Rfa: rfa_->write(out); break;
    case Base::Nested: writeNested(out, *nested_); break;
    case Base::Abcd:
      abcd_->law.write(out);
      writeNested(out, *abcd_->output);
      out.putBool(abcd_->stiffness != nullptr);
      if (abcd_->stiffness) writeNested(out, *abcd_->stiffness);
      out.putStrings(abcd_->igain);
      out.putStrings(abcd_->iphase);
      out.putStrings(abcd_->ogain);
      out.putStrings(abcd_->ophase);
      break;
  }
  out.putUint64(branch_.size());
  for (const auto& b : branch_) {
    out.putInt32(b.gc);
    out.putString(b.parameter);
    writeNested(out, *b.mass);
  }
  out.putUint64(damping_.size());
  for (const auto& d : damping_) {
    out.putUint64(d.gcs.size());
    for (int g : d.gcs) out.putInt32(g);
    out.putString(d.parameter);
  }
  out.putUint64(elementMatrices_.size());
  for (const auto& [mid, m] : elementMatrices_) {
    out.putString(mid);
    writeNested(out, *m);
  }
  out.putUint64(elements_.size());
  for (const auto& e : elements_) {
    out.putInt32(e.row);
    out.putInt32(e.col);
    out.putString(e.equation.text());
  }
}

std::unique_ptr<db::Object> ParameterizedMatrix::read(xdr::Reader& in) {
  const int version = getTag(in, "parammatrix", 2);
  auto m = std::make_unique<ParameterizedMatrix>();
  m->isComplex_ = in.getBool();
  if (version == 1) {
    // Version 1: a constant or a spline, then element equations.
    if (in.getBool()) {
      m->base_ = Base::Spline;
      m->spline_ = TensorSpline::read(in);
    } else {
      m->constant_ = getMatrixComplex(in);
    }
  } else {
    const int32_t base = in.getInt32();
    switch (base) {
      case 0: m->constant_ = getMatrixComplex(in); break;
      case 1: m->spline_ = TensorSpline::read(in); break;
      case 2: m->rfa_ = RationalApprox::read(in); break;
      case 4: m->nested_ = readNested(in); break;
      case 3: {
        AbcdRecipe r;
        r.law = ControlLaw::read(in);
        r.output = readNested(in);
        if (in.getBool()) r.stiffness = readNested(in);
        r.igain = in.getStrings();
        r.iphase = in.getStrings();
        r.ogain = in.getStrings();
        r.ophase = in.getStrings();
        try {
          const bool c = m->isComplex_;
          *m = controlLaw(std::move(r));  // the consistency checks of a new recipe
          m->isComplex_ = c;
        } catch (const Error& e) {
          in.fail(e.what());
        }
        break;
      }
      default: in.fail("unknown parameterization base " + std::to_string(base));
    }
    m->base_ = static_cast<Base>(base);
    size_t nb = in.getCount(12);
    for (size_t i = 0; i < nb; ++i) {
      BranchModeStep b;
      b.gc = in.getInt32();
      b.parameter = in.getString();
      b.mass = readNested(in);
      if (b.gc < 1 || b.gc > m->rows() || m->rows() != m->cols() || b.mass->rows() != m->rows() ||
          b.mass->cols() != m->cols())
        in.fail("bmfgc step inconsistent with the matrix");
      m->branch_.push_back(std::move(b));
    }
    size_t nd = in.getCount(12);
    for (size_t i = 0; i < nd; ++i) {
      DampingStep d;
      size_t ng = in.getCount(4);
      for (size_t k = 0; k < ng; ++k) {
        d.gcs.push_back(in.getInt32());
        if (d.gcs.back() < 1 || d.gcs.back() > m->rows()) in.fail("sdgc coordinate outside the matrix");
      }
      d.parameter = in.getString();
      m->damping_.push_back(std::move(d));
    }
    size_t nm = in.getCount(8);
    for (size_t i = 0; i < nm; ++i) {
      std::string mid = in.getString();
      m->elementMatrices_[mid] = readNested(in);
    }
  }
  size_t n = in.getCount(12);
  for (size_t i = 0; i < n; ++i) {
    ElementEquation e;
    e.row = in.getInt32();
    e.col = in.getInt32();
    if (e.row < 1 || e.col < 1 || e.row > m->rows() || e.col > m->cols())
      in.fail("element equation outside the matrix");
    e.equation = parameters::Equation::parse(in.getString());
    m->elements_.push_back(std::move(e));
  }
  return m;
}

namespace {
int& nestingDepth() {
  thread_local int depth = 0;
  return depth;
}
}  // namespace

void writeNested(xdr::Writer& out, const ParameterizedMatrix& m) {
  out.putString(m.kind());
  m.write(out);
}

ParameterizedPtr readNested(xdr::Reader& in) {
  // A corrupt file must not recurse without bound.
  struct Guard {
    Guard() { ++nestingDepth(); }
    ~Guard() { --nestingDepth(); }
  } guard;
  if (nestingDepth() > 32) in.fail("parameterized matrices nested too deeply");
  const std::string kind = in.getString();
  std::shared_ptr<db::Object> obj;
  if (kind == "parammatrix") {
    obj = ParameterizedMatrix::read(in);
  } else {
    // Derived kinds (alge results) register their readers with the database.
    const db::ObjectReader* reader = db::findKindReader(kind);
    if (!reader) in.fail("unknown kind '" + kind + "' of a nested parameterized matrix");
    obj = (*reader)(in);
  }
  auto pm = std::dynamic_pointer_cast<const ParameterizedMatrix>(obj);
  if (!pm) in.fail("nested object of kind '" + kind + "' is not a parameterized matrix");
  return pm;
}

ParameterizedPtr asParameterized(const db::ObjectPtr& object) {
  if (auto p = std::dynamic_pointer_cast<const ParameterizedMatrix>(object)) return p;
  if (auto m = std::dynamic_pointer_cast<const db::Matrix>(object))
    return std::make_shared<ParameterizedMatrix>(ParameterizedMatrix::constant(m->asComplex(), m->isComplex()));
  if (auto s = std::dynamic_pointer_cast<const db::SparseMatrix>(object)) {
    Eigen::MatrixXcd d = s->isComplex() ? Eigen::MatrixXcd(s->complex()) : Eigen::MatrixXcd(Eigen::MatrixXd(s->real()).cast<cplx>());
    return std::make_shared<ParameterizedMatrix>(ParameterizedMatrix::constant(std::move(d), s->isComplex()));
  }
  return nullptr;
}

std::string ParameterizedMatrix::describe() const {
  std::ostringstream s;
  s << rows() << " by " << cols() << (isComplex_ ? " complex" : " real") << " parameterized";
  auto deps = dependsOn();
  if (!deps.empty()) {
    s << " (";
    for (size_t i = 0; i < deps.size(); ++i) s << (i ? ", " : "") << deps[i];
    s << ')';
  }
  return s.str();
}

bool ParameterizedMatrix::print(std::ostream& out, const db::PrintSettings&) const {
  out << describe() << '\n';
  if (spline_) {
    for (int d = 0; d < spline_->parameters(); ++d) {
      const auto& ax = spline_->axis(d);
      out << "  interpolated in " << spline_->names()[d] << ": " << ax.size()
          << " breakpoints from " << ax.lower() << " to " << ax.upper() << ", degree "
          << ax.degree(0) << '\n';
    }
  }
  if (rfa_) {
    out << "  rational-function approximation in p, lags";
    for (double b : rfa_->beta()) out << ' ' << b;
    out << "; fit error rms " << rfa_->rmsError() << ", max " << rfa_->maxError() << '\n';
  }
  if (abcd_) {
    const auto& law = abcd_->law;
    out << "  ABCD control law from " << law.data().source << ": " << law.ns() << " states, " << law.ni()
        << " inputs, " << law.no() << " outputs, A interpolated in " << law.data().parameter << '\n';
  }
  if (nested_) out << "  based on " << nested_->describe() << '\n';
  for (const auto& b : branch_) out << "  bmfgc " << b.gc << ": " << b.parameter << '\n';
  for (const auto& d : damping_) {
    out << "  sdgc";
    for (int g : d.gcs) out << ' ' << g;
    out << ": " << d.parameter << '\n';
  }
  for (const auto& e : elements_)
    out << "  [" << e.row << ',' << e.col << "] = " << e.equation.text() << '\n';
  for (const auto& [mid, m] : elementMatrices_) out << "  element equations read " << mid << ": " << m->describe() << '\n';
  return true;
}

void registerParameterizedKinds() {
  db::registerKind("parammatrix", &ParameterizedMatrix::read);
  registerUserSubroutineKind();
}

}  // namespace flaps::parameterizations
