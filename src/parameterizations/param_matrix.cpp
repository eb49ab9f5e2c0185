#include "flaps/parameterizations/param_matrix.h"

namespace flaps::parameterizations {

Eigen::MatrixXcd ParamMatrix::derivative(const std::string& name) const {
  auto it = deriv.find(name);
  if (it != deriv.end()) return it->second;
  return Eigen::MatrixXcd::Zero(value.rows(), value.cols());
}

namespace {
void putShape(xdr::Writer& w, Eigen::Index rows, Eigen::Index cols) {
  w.putInt64(rows);
  w.putInt64(cols);
}
std::pair<Eigen::Index, Eigen::Index> getShape(xdr::Reader& r, size_t bytesPerElement) {
  int64_t rows = r.getInt64();
  int64_t cols = r.getInt64();
  if (rows < 0 || cols < 0) r.fail("negative matrix dimension");
  // Guard against absurd sizes from corrupt data before allocating anything.
  if (rows > 0 && cols > 0 &&
      static_cast<uint64_t>(rows) > r.remaining() / bytesPerElement / static_cast<uint64_t>(cols))
    r.fail("matrix of " + std::to_string(rows) + "x" + std::to_string(cols) +
           " is larger than the data left");
  return {rows, cols};
}
}  // namespace

void putMatrix(xdr::Writer& w, const Eigen::MatrixXd& m) {
  putShape(w, m.rows(), m.cols());
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) w.putDouble(m(i, j));
}

void putMatrix(xdr::Writer& w, const Eigen::MatrixXcd& m) {
  putShape(w, m.rows(), m.cols());
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) w.putComplex(m(i, j));
}

Eigen::MatrixXd getMatrixReal(xdr::Reader& r) {
  auto [rows, cols] = getShape(r, 8);
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = r.getDouble();
  return m;
}

Eigen::MatrixXcd getMatrixComplex(xdr::Reader& r) {
  auto [rows, cols] = getShape(r, 16);
  Eigen::MatrixXcd m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = r.getComplex();
  return m;
}

void putTag(xdr::Writer& w, const std::string& tag, int version) {
  w.putString(tag);
  w.putInt32(version);
}

int getTag(xdr::Reader& r, const std::string& tag, int maxVersion) {
  std::string got = r.getString();
  if (got != tag) r.fail("expected a '" + tag + "' record, found '" + got + "'");
  int v = r.getInt32();
  if (v < 1 || v > maxVersion)
    r.fail("'" + tag + "' record has format version " + std::to_string(v) +
           " (this program reads up to " + std::to_string(maxVersion) + ")");
  return v;
}

}  // namespace flaps::parameterizations
