#include "flaps/formats/matrix.h"

#include "util.h"

namespace flaps::formats {

int64_t NamedMatrix::rows() const {
  return std::visit([](const auto& m) { return static_cast<int64_t>(m.rows()); }, data);
}
int64_t NamedMatrix::cols() const {
  return std::visit([](const auto& m) { return static_cast<int64_t>(m.cols()); }, data);
}
int64_t NamedMatrix::nonZeros() const {
  return std::visit([](const auto& m) { return static_cast<int64_t>(m.nonZeros()); }, data);
}

ComplexDense NamedMatrix::toComplexDense() const {
  ComplexDense r = ComplexDense::Zero(rows(), cols());
  detail::forEachNonzero(data, [&](Eigen::Index i, Eigen::Index j, std::complex<double> v) { r(i, j) = v; });
  return r;
}

ComplexSparse NamedMatrix::toComplexSparse() const {
  std::vector<Eigen::Triplet<std::complex<double>>> t;
  detail::forEachNonzero(data, [&](Eigen::Index i, Eigen::Index j, std::complex<double> v) {
    t.emplace_back(static_cast<int>(i), static_cast<int>(j), v);
  });
  ComplexSparse r(rows(), cols());
  r.setFromTriplets(t.begin(), t.end());
  return r;
}

MatrixInfo describe(const NamedMatrix& m, std::string detail) {
  MatrixInfo i;
  i.name = m.name;
  i.rows = m.rows();
  i.cols = m.cols();
  i.complex = m.isComplex();
  i.sparse = m.isSparse();
  i.form = m.form;
  i.detail = std::move(detail);
  return i;
}

}  // namespace flaps::formats
