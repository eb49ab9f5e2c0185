// Objects stored in the matrix database (manual 2.3; decisions.md "Database and files").
//
// Every kind derives from Object and can write itself to a savefile record;
// a registry maps the kind's name to its reader so that restore can rebuild
// any kind, including kinds that later libraries add (parameterized matrices,
// solutions, the parameter table). Readers must validate everything they read
// and throw flaps::Error (via xdr::Reader::fail) on bad data.
#pragma once

#include <complex>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "flaps/core/xdr.h"

namespace flaps::db {

struct PrintSettings {
  int pageWidth = 130;  // output{pagewidth=}, PAGEWIDTH
};

class Object {
 public:
  virtual ~Object() = default;
  // Stable name of the kind, used as the record tag in savefiles: "matrix",
  // "sparse", "intarray", "nodes", "freedoms", "coordsys", "subset", ...
  virtual std::string kind() const = 0;
  virtual std::unique_ptr<Object> clone() const = 0;
  virtual void write(xdr::Writer& out) const = 0;
  // One-line description for catalogs: "10 by 10 real", "14 by 1 Node".
  virtual std::string describe() const = 0;
  // Human-readable print (print command): the body lines only, one element or
  // item per line or one matrix row per line; the print command writes the
  // "<id> <describe()> {" line before and "}" after (10.16.4). Numeric kinds
  // return false WITHOUT writing anything when a row does not fit
  // settings.pageWidth, so print can write Matrix Market instead.
  virtual bool print(std::ostream& out, const PrintSettings& settings) const = 0;
};

using ObjectPtr = std::shared_ptr<Object>;
using ObjectReader = std::function<std::unique_ptr<Object>(xdr::Reader&)>;

// Kind registry for restore. Built-in kinds register themselves in
// registerBuiltinKinds(); other libraries call registerKind at start-up
// (the command registry does that in one place).
void registerKind(const std::string& kind, ObjectReader reader);
const ObjectReader* findKindReader(const std::string& kind);
void registerBuiltinKinds();

// Dense real or complex matrix. Real data stays real (half the memory and
// flops) until an operation needs complex.
class Matrix : public Object {
 public:
  Matrix() = default;
  explicit Matrix(Eigen::MatrixXd re) : real_(std::move(re)), complex_(false) {}
  explicit Matrix(Eigen::MatrixXcd cx) : cplx_(std::move(cx)), complex_(true) {}
  // Any Eigen expression (Matrix(A * B), Matrix(MatrixXd::Identity(n, n))):
  // without this, an expression converts equally well to both types above.
  template <class Derived>
  explicit Matrix(const Eigen::MatrixBase<Derived>& m) {
    if constexpr (Eigen::NumTraits<typename Derived::Scalar>::IsComplex) {
      cplx_ = m.template cast<std::complex<double>>();
      complex_ = true;
    } else {
      real_ = m.template cast<double>();
    }
  }

  bool isComplex() const { return complex_; }
  Eigen::Index rows() const { return complex_ ? cplx_.rows() : real_.rows(); }
  Eigen::Index cols() const { return complex_ ? cplx_.cols() : real_.cols(); }
  const Eigen::MatrixXd& real() const;     // throws if complex
  const Eigen::MatrixXcd& complex() const; // throws if real
  Eigen::MatrixXcd asComplex() const;      // promotes a real matrix
  Eigen::MatrixXd& realMutable();
  Eigen::MatrixXcd& complexMutable();
  // Demote to real when every imaginary part is exactly zero.
  void demoteIfReal();

  std::string kind() const override { return "matrix"; }
  std::unique_ptr<Object> clone() const override { return std::make_unique<Matrix>(*this); }
  void write(xdr::Writer& out) const override;
  static std::unique_ptr<Object> read(xdr::Reader& in);
  std::string describe() const override;
  bool print(std::ostream& out, const PrintSettings& settings) const override;

 private:
  Eigen::MatrixXd real_;
  Eigen::MatrixXcd cplx_;
  bool complex_ = false;
};

// Sparse matrix for nodal models (stiffness and mass with thousands of dof).
class SparseMatrix : public Object {
 public:
  SparseMatrix() = default;
  explicit SparseMatrix(Eigen::SparseMatrix<double> re) : real_(std::move(re)) {}
  explicit SparseMatrix(Eigen::SparseMatrix<std::complex<double>> cx)
      : cplx_(std::move(cx)), complex_(true) {}
  bool isComplex() const { return complex_; }
  const Eigen::SparseMatrix<double>& real() const { return real_; }
  const Eigen::SparseMatrix<std::complex<double>>& complex() const { return cplx_; }
  Eigen::Index rows() const { return complex_ ? cplx_.rows() : real_.rows(); }
  Eigen::Index cols() const { return complex_ ? cplx_.cols() : real_.cols(); }

  std::string kind() const override { return "sparse"; }
  std::unique_ptr<Object> clone() const override { return std::make_unique<SparseMatrix>(*this); }
  void write(xdr::Writer& out) const override;
  static std::unique_ptr<Object> read(xdr::Reader& in);
  std::string describe() const override;
  bool print(std::ostream& out, const PrintSettings& settings) const override;

 private:
  Eigen::SparseMatrix<double> real_;
  Eigen::SparseMatrix<std::complex<double>> cplx_;
  bool complex_ = false;
};

class IntArray : public Object {
 public:
  IntArray() = default;
  explicit IntArray(std::vector<int64_t> v) : values(std::move(v)) {}
  std::vector<int64_t> values;

  std::string kind() const override { return "intarray"; }
  std::unique_ptr<Object> clone() const override { return std::make_unique<IntArray>(*this); }
  void write(xdr::Writer& out) const override;
  static std::unique_ptr<Object> read(xdr::Reader& in);
  std::string describe() const override;
  bool print(std::ostream& out, const PrintSettings& settings) const override;
};

// Grid points of a nodal model: external number, coordinates in the basic
// system, and the coordinate system the point's freedoms are expressed in.
struct Node {
  int64_t number = 0;
  double x = 0, y = 0, z = 0;
  int64_t coordSystem = 0;  // 0 = basic
  // Internal node number (the order of the solver's numbering, printed as
  // "number/internal" in 10.16.4); 0 means "not set" and prints as index+1.
  int64_t internal = 0;
};

class Nodes : public Object {
 public:
  std::vector<Node> nodes;
  // Index (0-based) of the node with external number `number`, or -1.
  int64_t indexOf(int64_t number) const;
  // The internal number of node `index` (its `internal` field, or index+1 when unset).
  int64_t internalNumber(size_t index) const;

  std::string kind() const override { return "nodes"; }
  std::unique_ptr<Object> clone() const override { return std::make_unique<Nodes>(*this); }
  void write(xdr::Writer& out) const override;
  static std::unique_ptr<Object> read(xdr::Reader& in);
  std::string describe() const override;  // "14 by 1 Node"
  bool print(std::ostream& out, const PrintSettings& settings) const override;
};

// A freedom is one dof of one node: "621010/ty". Dof codes 1-6 are tx ty tz rx ry rz.
struct Freedom {
  int64_t node = 0;
  int dof = 0;  // 1..6
  static std::string dofName(int dof);           // 1 -> "tx"
  static int dofFromName(const std::string& s);  // "ty" or "2" -> 2; 0 if unknown
  std::string str() const;                       // "621010/ty"
};

class Freedoms : public Object {
 public:
  std::vector<Freedom> freedoms;
  int64_t indexOf(const Freedom& f) const;  // 0-based, -1 if absent
  // The 10.16.4 layout "1) 2/tz internal node 3" needs the nodes of the same
  // set; print() without them omits the "internal node" part.
  void printWithNodes(std::ostream& out, const Nodes* nodes) const;

  std::string kind() const override { return "freedoms"; }
  std::unique_ptr<Object> clone() const override { return std::make_unique<Freedoms>(*this); }
  void write(xdr::Writer& out) const override;
  static std::unique_ptr<Object> read(xdr::Reader& in);
  std::string describe() const override;
  bool print(std::ostream& out, const PrintSettings& settings) const override;
};

// Coordinate systems: origin and 3x3 rotation (rows are the local axes in basic).
struct CoordSystem {
  int64_t number = 0;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
};

class CoordSystems : public Object {
 public:
  std::vector<CoordSystem> systems;
  std::string kind() const override { return "coordsys"; }
  std::unique_ptr<Object> clone() const override { return std::make_unique<CoordSystems>(*this); }
  void write(xdr::Writer& out) const override;
  static std::unique_ptr<Object> read(xdr::Reader& in);
  std::string describe() const override;
  bool print(std::ostream& out, const PrintSettings& settings) const override;
};

// A subset of a nodal set's nodes (for amv/vis displays of part of a model).
class Subset : public Object {
 public:
  std::vector<int64_t> nodeNumbers;
  std::string kind() const override { return "subset"; }
  std::unique_ptr<Object> clone() const override { return std::make_unique<Subset>(*this); }
  void write(xdr::Writer& out) const override;
  static std::unique_ptr<Object> read(xdr::Reader& in);
  std::string describe() const override;
  bool print(std::ostream& out, const PrintSettings& settings) const override;
};

}  // namespace flaps::db
