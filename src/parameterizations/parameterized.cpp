#include "flaps/parameterizations/parameterized.h"

#include <algorithm>
#include <ostream>
#include <set>
#include <sstream>

#include "flaps/core/error.h"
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
  m.isComplex_ = spline.isComplex();
  m.spline_ = std::move(spline);
  return m;
}

Eigen::Index ParameterizedMatrix::rows() const { return spline_ ? spline_->rows() : constant_.rows(); }
Eigen::Index ParameterizedMatrix::cols() const { return spline_ ? spline_->cols() : constant_.cols(); }

std::vector<std::string> ParameterizedMatrix::dependsOn() const {
  std::vector<std::string> names;
  auto add = [&](const std::string& n) {
    if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  };
  if (spline_)
    for (const auto& n : spline_->names()) add(n);
  for (const auto& e : elements_)
    for (const auto& n : e.equation.refs().parameters) add(n);
  return names;
}

ParamMatrix ParameterizedMatrix::base(const std::vector<double>& coords) const {
  if (spline_) return spline_->evaluate(coords);
  ParamMatrix pm;
  pm.value = constant_;
  pm.isComplex = isComplex_;
  return pm;
}

namespace {

// Element equations see parameters in external units with their gradients
// with respect to the actives, and `[]` as the element after the base step.
class ElementContext : public parameters::EquationContext {
 public:
  ElementContext(const ParameterTable& table, const std::map<std::string, double>* overrides)
      : table_(table), overrides_(overrides) {}
  Ad parameter(const std::string& name) override {
    if (overrides_) {
      auto it = overrides_->find(name);
      if (it != overrides_->end()) return Ad(it->second);
    }
    const auto& p = table_.get(name);
    Ad a = table_.ad(name);
    double f = p.factor();
    parameters::Gradient g(a.gradient().size());
    for (size_t j = 0; j < g.size(); ++j) g[j] = a.gradient()[j] * f;
    return Ad(a.value() * f, g);
  }
  Ad currentElement() override { return current_; }
  Ad current_;

 private:
  const ParameterTable& table_;
  const std::map<std::string, double>* overrides_;
};

double externalValue(const ParameterTable& table, const std::string& name,
                     const std::map<std::string, double>* overrides) {
  if (overrides) {
    auto it = overrides->find(name);
    if (it != overrides->end()) return it->second;
  }
  const auto* p = table.find(name);
  if (!p)
    throw Error("the parameterized matrix depends on parameter '" + name +
                "', which is not defined");
  return p->external().real();
}

}  // namespace

ActiveDerivatives ParameterizedMatrix::evaluate(const ParameterTable& table) const {
  const size_t na = table.actives().size();
  std::vector<double> coords;
  if (spline_)
    for (const auto& n : spline_->names()) coords.push_back(externalValue(table, n, nullptr));
  ParamMatrix pm = base(coords);

  ActiveDerivatives out;
  out.value = pm.value;
  out.dActive.assign(na, Eigen::MatrixXcd::Zero(pm.value.rows(), pm.value.cols()));
  if (spline_) {
    for (const auto& n : spline_->names()) {
      auto it = pm.deriv.find(n);
      if (it == pm.deriv.end()) continue;
      const auto& p = table.get(n);
      Ad a = table.ad(n);
      for (size_t j = 0; j < na; ++j) {
        std::complex<double> dext = a.d(j) * p.factor();
        if (dext != 0.0) out.dActive[j] += it->second * dext;
      }
    }
  }
  if (!elements_.empty()) {
    ElementContext ctx(table, nullptr);
    const Eigen::MatrixXcd nominal = out.value;
    const std::vector<Eigen::MatrixXcd> nominalD = out.dActive;
    for (const auto& e : elements_) {
      const int i = e.row - 1, k = e.col - 1;
      parameters::Gradient g(na);
      for (size_t j = 0; j < na; ++j) g[j] = nominalD[j](i, k);
      ctx.current_ = Ad(nominal(i, k), g);
      Ad v = e.equation.evaluate(ctx);
      out.value(i, k) = v.value();
      for (size_t j = 0; j < na; ++j) out.dActive[j](i, k) = v.d(j);
    }
  }
  return out;
}

Eigen::MatrixXcd ParameterizedMatrix::evaluateAt(const std::map<std::string, double>& values,
                                                 const ParameterTable& table) const {
  std::vector<double> coords;
  if (spline_)
    for (const auto& n : spline_->names()) coords.push_back(externalValue(table, n, &values));
  Eigen::MatrixXcd value = base(coords).value;
  if (!elements_.empty()) {
    ElementContext ctx(table, &values);
    const Eigen::MatrixXcd nominal = value;
    for (const auto& e : elements_) {
      ctx.current_ = Ad(nominal(e.row - 1, e.col - 1));
      value(e.row - 1, e.col - 1) = e.equation.evaluate(ctx).value();
    }
  }
  return value;
}

void ParameterizedMatrix::write(xdr::Writer& out) const {
  putTag(out, "parammatrix", 1);
  out.putBool(isComplex_);
  out.putBool(spline_.has_value());
  if (spline_)
    spline_->write(out);
  else
    putMatrix(out, constant_);
  out.putUint64(elements_.size());
  for (const auto& e : elements_) {
    out.putInt32(e.row);
    out.putInt32(e.col);
    out.putString(e.equation.text());
  }
}

std::unique_ptr<db::Object> ParameterizedMatrix::read(xdr::Reader& in) {
  getTag(in, "parammatrix", 1);
  auto m = std::make_unique<ParameterizedMatrix>();
  m->isComplex_ = in.getBool();
  if (in.getBool())
    m->spline_ = TensorSpline::read(in);
  else
    m->constant_ = getMatrixComplex(in);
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
  for (const auto& e : elements_)
    out << "  [" << e.row << ',' << e.col << "] = " << e.equation.text() << '\n';
  return true;
}

void registerParameterizedKinds() { db::registerKind("parammatrix", &ParameterizedMatrix::read); }

}  // namespace flaps::parameterizations
