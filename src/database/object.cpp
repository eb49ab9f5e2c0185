// The built-in object kinds: savefile encoding, catalog descriptions, printing.
//
// Encodings (inside one savefile record's payload, XDR big-endian):
//   matrix    bool complex, uint64 rows, uint64 cols, elements column by column
//             (complex: real part then imaginary part)
//   sparse    bool complex, uint64 rows, uint64 cols, uint64 nnz, column
//             pointers (cols+1 uint64), row indices (nnz uint64), values
//   intarray  int64 list                   subset  int64 list of node numbers
//   nodes     uint64 n, then per node: int64 number, x, y, z, int64 coordsys, int64 internal
//   freedoms  uint64 n, then per freedom: int64 node, int32 dof
//   coordsys  uint64 n, then per system: int64 number, origin (3), axes row by row (9)
// Doubles are IEEE bit patterns, so every value (NaN payloads and signed
// zeros included) comes back bit for bit.
#include "flaps/database/object.h"

#include <charconv>
#include <cstdio>
#include <limits>
#include <map>
#include <mutex>
#include <ostream>
#include <sstream>

#include "flaps/core/error.h"

namespace flaps::db {

// ---------------------------------------------------------------- registry

namespace {

std::map<std::string, ObjectReader>& kindTable() {
  static std::map<std::string, ObjectReader> table;
  return table;
}

std::mutex& kindMutex() {
  static std::mutex m;
  return m;
}

// Dimensions beyond this are corrupt data, not matrices (Eigen's sparse
// storage index is a 32-bit int).
constexpr uint64_t kMaxDim = static_cast<uint64_t>(std::numeric_limits<int>::max());

Eigen::Index readDim(xdr::Reader& in, const char* what) {
  uint64_t n = in.getUint64();
  if (n > kMaxDim) in.fail(std::string("implausible number of ") + what + " " + std::to_string(n));
  return static_cast<Eigen::Index>(n);
}

// rows*cols*bytesPer must fit in what is left: checked before allocating.
void needElements(xdr::Reader& in, uint64_t rows, uint64_t cols, uint64_t bytesPer) {
  if (rows == 0 || cols == 0) return;
  uint64_t left = in.remaining() / bytesPer;
  if (rows > left || cols > left / rows)
    in.fail(std::to_string(rows) + " by " + std::to_string(cols) +
            " elements announced but the record is shorter");
}

std::string shortest(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%13.6e", v);
  return buf;
}

int digits(int64_t n) {
  int d = 1;
  while (n >= 10) n /= 10, ++d;
  return d;
}

// Human-readable layout of a dense matrix: a column-number line, then one
// line per row "    i) v v v". Returns false (writing nothing) when a row is
// wider than the page.
template <class Elem>
bool printDense(std::ostream& out, const Eigen::Matrix<Elem, Eigen::Dynamic, Eigen::Dynamic>& m,
                const PrintSettings& settings) {
  constexpr bool cplx = !std::is_same_v<Elem, double>;
  const int colWidth = cplx ? 29 : 13;
  const int label = digits(std::max<int64_t>(1, m.rows())) + 2;  // "12) "
  const int64_t width = 4 + label + static_cast<int64_t>(m.cols()) * (colWidth + 1);
  if (width > settings.pageWidth) return false;
  std::ostringstream text;
  text << std::string(4 + label, ' ');
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    std::string num = std::to_string(j + 1);
    text << ' ' << std::string(colWidth - num.size(), ' ') << num;
  }
  text << '\n';
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    std::string lab = std::to_string(i + 1) + ")";
    text << "    " << std::string(label - lab.size() - 1, ' ') << lab << ' ';
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      if constexpr (cplx)
        text << ' ' << '(' << sci(m(i, j).real()) << ',' << sci(m(i, j).imag()) << ')';
      else
        text << ' ' << sci(m(i, j));
    }
    text << '\n';
  }
  out << text.str();
  return true;
}

}  // namespace

void registerKind(const std::string& kind, ObjectReader reader) {
  std::lock_guard<std::mutex> lock(kindMutex());
  kindTable()[kind] = std::move(reader);
}

const ObjectReader* findKindReader(const std::string& kind) {
  registerBuiltinKinds();
  std::lock_guard<std::mutex> lock(kindMutex());
  auto it = kindTable().find(kind);
  return it == kindTable().end() ? nullptr : &it->second;
}

void registerBuiltinKinds() {
  static std::once_flag once;
  std::call_once(once, [] {
    registerKind("matrix", &Matrix::read);
    registerKind("sparse", &SparseMatrix::read);
    registerKind("intarray", &IntArray::read);
    registerKind("nodes", &Nodes::read);
    registerKind("freedoms", &Freedoms::read);
    registerKind("coordsys", &CoordSystems::read);
    registerKind("subset", &Subset::read);
  });
}

// ---------------------------------------------------------------- Matrix

const Eigen::MatrixXd& Matrix::real() const {
  if (complex_) throw Error("a real matrix is needed but this matrix is complex");
  return real_;
}

const Eigen::MatrixXcd& Matrix::complex() const {
  if (!complex_) throw Error("internal: complex() called on a real matrix (use asComplex())");
  return cplx_;
}

Eigen::MatrixXcd Matrix::asComplex() const {
  return complex_ ? cplx_ : Eigen::MatrixXcd(real_.cast<std::complex<double>>());
}

Eigen::MatrixXd& Matrix::realMutable() {
  if (complex_) throw Error("a real matrix is needed but this matrix is complex");
  return real_;
}

Eigen::MatrixXcd& Matrix::complexMutable() {
  if (!complex_) {
    cplx_ = real_.cast<std::complex<double>>();
    real_.resize(0, 0);
    complex_ = true;
  }
  return cplx_;
}

void Matrix::demoteIfReal() {
  if (!complex_) return;
  if ((cplx_.array().imag() != 0.0).any()) return;
  real_ = cplx_.real();
  cplx_.resize(0, 0);
  complex_ = false;
}

void Matrix::write(xdr::Writer& out) const {
  out.putBool(complex_);
  out.putUint64(static_cast<uint64_t>(rows()));
  out.putUint64(static_cast<uint64_t>(cols()));
  if (complex_) {
    for (Eigen::Index k = 0; k < cplx_.size(); ++k) out.putComplex(cplx_.data()[k]);
  } else {
    for (Eigen::Index k = 0; k < real_.size(); ++k) out.putDouble(real_.data()[k]);
  }
}

std::unique_ptr<Object> Matrix::read(xdr::Reader& in) {
  bool cx = in.getBool();
  Eigen::Index r = readDim(in, "rows");
  Eigen::Index c = readDim(in, "columns");
  needElements(in, r, c, cx ? 16 : 8);
  if (cx) {
    Eigen::MatrixXcd m(r, c);
    for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = in.getComplex();
    return std::make_unique<Matrix>(std::move(m));
  }
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = in.getDouble();
  return std::make_unique<Matrix>(std::move(m));
}

std::string Matrix::describe() const {
  return std::to_string(rows()) + " by " + std::to_string(cols()) +
         (complex_ ? " Complex" : " Real");
}

bool Matrix::print(std::ostream& out, const PrintSettings& settings) const {
  return complex_ ? printDense(out, cplx_, settings) : printDense(out, real_, settings);
}

// ---------------------------------------------------------------- SparseMatrix

namespace {

template <class Elem>
void writeSparse(xdr::Writer& out, const Eigen::SparseMatrix<Elem>& in) {
  Eigen::SparseMatrix<Elem> m = in;
  m.makeCompressed();
  out.putUint64(static_cast<uint64_t>(m.rows()));
  out.putUint64(static_cast<uint64_t>(m.cols()));
  out.putUint64(static_cast<uint64_t>(m.nonZeros()));
  for (Eigen::Index j = 0; j <= m.cols(); ++j) out.putUint64(static_cast<uint64_t>(m.outerIndexPtr()[j]));
  for (Eigen::Index k = 0; k < m.nonZeros(); ++k) out.putUint64(static_cast<uint64_t>(m.innerIndexPtr()[k]));
  for (Eigen::Index k = 0; k < m.nonZeros(); ++k) {
    if constexpr (std::is_same_v<Elem, double>) out.putDouble(m.valuePtr()[k]);
    else out.putComplex(m.valuePtr()[k]);
  }
}

template <class Elem>
Eigen::SparseMatrix<Elem> readSparse(xdr::Reader& in) {
  constexpr uint64_t valueBytes = std::is_same_v<Elem, double> ? 8 : 16;
  Eigen::Index r = readDim(in, "rows");
  Eigen::Index c = readDim(in, "columns");
  uint64_t nnz = in.getUint64();
  // Column pointers, row indices and values all have to be present.
  uint64_t left = in.remaining();
  if (static_cast<uint64_t>(c) + 1 > left / 8) in.fail("column pointers announced but the record is shorter");
  left -= (static_cast<uint64_t>(c) + 1) * 8;
  if (nnz > left / (8 + valueBytes)) in.fail(std::to_string(nnz) + " nonzeros announced but the record is shorter");
  if (r > 0 && c > 0 && nnz > static_cast<uint64_t>(r) * static_cast<uint64_t>(c))
    in.fail("more nonzeros than elements");
  if ((r == 0 || c == 0) && nnz != 0) in.fail("nonzeros in an empty matrix");
  std::vector<uint64_t> colPtr(static_cast<size_t>(c) + 1);
  for (auto& p : colPtr) p = in.getUint64();
  if (colPtr.front() != 0 || colPtr.back() != nnz) in.fail("inconsistent column pointers");
  for (size_t j = 1; j < colPtr.size(); ++j)
    if (colPtr[j] < colPtr[j - 1]) in.fail("decreasing column pointers");
  std::vector<uint64_t> rowIdx(nnz);
  for (auto& i : rowIdx) {
    i = in.getUint64();
    if (i >= static_cast<uint64_t>(r)) in.fail("row index " + std::to_string(i) + " out of range");
  }
  // Strictly increasing rows within a column: the compressed form written is
  // then rebuilt exactly, with no summing of duplicates.
  for (size_t j = 0; j + 1 < colPtr.size(); ++j)
    for (uint64_t k = colPtr[j] + 1; k < colPtr[j + 1]; ++k)
      if (rowIdx[k] <= rowIdx[k - 1]) in.fail("row indices not increasing in column " + std::to_string(j + 1));
  Eigen::SparseMatrix<Elem> m(r, c);
  m.resizeNonZeros(static_cast<Eigen::Index>(nnz));
  for (size_t j = 0; j < colPtr.size(); ++j) m.outerIndexPtr()[j] = static_cast<int>(colPtr[j]);
  for (uint64_t k = 0; k < nnz; ++k) m.innerIndexPtr()[k] = static_cast<int>(rowIdx[k]);
  for (uint64_t k = 0; k < nnz; ++k) {
    if constexpr (std::is_same_v<Elem, double>) m.valuePtr()[k] = in.getDouble();
    else m.valuePtr()[k] = in.getComplex();
  }
  return m;
}

}  // namespace

void SparseMatrix::write(xdr::Writer& out) const {
  out.putBool(complex_);
  if (complex_) writeSparse(out, cplx_);
  else writeSparse(out, real_);
}

std::unique_ptr<Object> SparseMatrix::read(xdr::Reader& in) {
  if (in.getBool()) return std::make_unique<SparseMatrix>(readSparse<std::complex<double>>(in));
  return std::make_unique<SparseMatrix>(readSparse<double>(in));
}

std::string SparseMatrix::describe() const {
  Eigen::Index nnz = complex_ ? cplx_.nonZeros() : real_.nonZeros();
  return std::to_string(rows()) + " by " + std::to_string(cols()) +
         (complex_ ? " Complex" : " Real") + " sparse, " + std::to_string(nnz) + " nonzeros";
}

bool SparseMatrix::print(std::ostream& out, const PrintSettings& settings) const {
  // Dense rows when they fit: decide on the width before building the dense copy.
  const int colWidth = complex_ ? 29 : 13;
  const int label = digits(std::max<int64_t>(1, rows())) + 2;
  if (4 + label + static_cast<int64_t>(cols()) * (colWidth + 1) > settings.pageWidth) return false;
  if (complex_) return printDense(out, Eigen::MatrixXcd(cplx_), settings);
  return printDense(out, Eigen::MatrixXd(real_), settings);
}

// ---------------------------------------------------------------- IntArray, Subset

namespace {
void printInts(std::ostream& out, const std::vector<int64_t>& v) {
  for (size_t i = 0; i < v.size(); ++i) out << "    " << (i + 1) << ") " << v[i] << '\n';
}
}  // namespace

void IntArray::write(xdr::Writer& out) const { out.putInts(values); }
std::unique_ptr<Object> IntArray::read(xdr::Reader& in) {
  return std::make_unique<IntArray>(in.getInts());
}
std::string IntArray::describe() const { return std::to_string(values.size()) + " by 1 int"; }
bool IntArray::print(std::ostream& out, const PrintSettings&) const {
  printInts(out, values);
  return true;
}

void Subset::write(xdr::Writer& out) const { out.putInts(nodeNumbers); }
std::unique_ptr<Object> Subset::read(xdr::Reader& in) {
  auto s = std::make_unique<Subset>();
  s->nodeNumbers = in.getInts();
  return s;
}
std::string Subset::describe() const { return std::to_string(nodeNumbers.size()) + " by 1 int"; }
bool Subset::print(std::ostream& out, const PrintSettings&) const {
  printInts(out, nodeNumbers);
  return true;
}

// ---------------------------------------------------------------- Nodes

int64_t Nodes::indexOf(int64_t number) const {
  for (size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].number == number) return static_cast<int64_t>(i);
  return -1;
}

int64_t Nodes::internalNumber(size_t index) const {
  if (index >= nodes.size()) return 0;
  return nodes[index].internal != 0 ? nodes[index].internal : static_cast<int64_t>(index) + 1;
}

void Nodes::write(xdr::Writer& out) const {
  out.putUint64(nodes.size());
  for (const auto& n : nodes) {
    out.putInt64(n.number);
    out.putDouble(n.x);
    out.putDouble(n.y);
    out.putDouble(n.z);
    out.putInt64(n.coordSystem);
    out.putInt64(n.internal);
  }
}

std::unique_ptr<Object> Nodes::read(xdr::Reader& in) {
  auto n = std::make_unique<Nodes>();
  size_t count = in.getCount(48);
  n->nodes.resize(count);
  for (auto& p : n->nodes) {
    p.number = in.getInt64();
    p.x = in.getDouble();
    p.y = in.getDouble();
    p.z = in.getDouble();
    p.coordSystem = in.getInt64();
    p.internal = in.getInt64();
  }
  return n;
}

std::string Nodes::describe() const { return std::to_string(nodes.size()) + " by 1 Node"; }

bool Nodes::print(std::ostream& out, const PrintSettings&) const {
  // 10.16.4: "    5) 5/9 (0,400,0)" = index) number/internal (x,y,z)
  for (size_t i = 0; i < nodes.size(); ++i) {
    const Node& n = nodes[i];
    out << "    " << (i + 1) << ") " << n.number << '/' << internalNumber(i) << " ("
        << shortest(n.x) << ',' << shortest(n.y) << ',' << shortest(n.z) << ')';
    if (n.coordSystem != 0) out << " cs " << n.coordSystem;
    out << '\n';
  }
  return true;
}

// ---------------------------------------------------------------- Freedoms

std::string Freedom::dofName(int dof) {
  static const char* names[] = {"tx", "ty", "tz", "rx", "ry", "rz"};
  if (dof >= 1 && dof <= 6) return names[dof - 1];
  return std::to_string(dof);
}

int Freedom::dofFromName(const std::string& s) {
  if (s.size() == 1 && s[0] >= '1' && s[0] <= '6') return s[0] - '0';
  if (s.size() != 2) return 0;
  char a = static_cast<char>(std::tolower(static_cast<unsigned char>(s[0])));
  char b = static_cast<char>(std::tolower(static_cast<unsigned char>(s[1])));
  int base = a == 't' ? 0 : a == 'r' ? 3 : -1;
  int axis = b == 'x' ? 1 : b == 'y' ? 2 : b == 'z' ? 3 : 0;
  if (base < 0 || axis == 0) return 0;
  return base + axis;
}

std::string Freedom::str() const { return std::to_string(node) + "/" + dofName(dof); }

int64_t Freedoms::indexOf(const Freedom& f) const {
  for (size_t i = 0; i < freedoms.size(); ++i)
    if (freedoms[i].node == f.node && freedoms[i].dof == f.dof) return static_cast<int64_t>(i);
  return -1;
}

void Freedoms::write(xdr::Writer& out) const {
  out.putUint64(freedoms.size());
  for (const auto& f : freedoms) {
    out.putInt64(f.node);
    out.putInt32(f.dof);
  }
}

std::unique_ptr<Object> Freedoms::read(xdr::Reader& in) {
  auto f = std::make_unique<Freedoms>();
  size_t count = in.getCount(12);
  f->freedoms.resize(count);
  for (auto& d : f->freedoms) {
    d.node = in.getInt64();
    d.dof = in.getInt32();
    if (d.dof < 1 || d.dof > 6) in.fail("freedom component " + std::to_string(d.dof) + " is not 1-6");
  }
  return f;
}

std::string Freedoms::describe() const { return std::to_string(freedoms.size()) + " by 1 Freedom"; }

void Freedoms::printWithNodes(std::ostream& out, const Nodes* nodes) const {
  // 10.16.4: "    1) 2/tz internal node 3"
  for (size_t i = 0; i < freedoms.size(); ++i) {
    out << "    " << (i + 1) << ") " << freedoms[i].str();
    if (nodes) {
      int64_t k = nodes->indexOf(freedoms[i].node);
      if (k >= 0) out << " internal node " << nodes->internalNumber(static_cast<size_t>(k));
      else out << " (node not in the nodal set)";
    }
    out << '\n';
  }
}

bool Freedoms::print(std::ostream& out, const PrintSettings&) const {
  printWithNodes(out, nullptr);
  return true;
}

// ---------------------------------------------------------------- CoordSystems

void CoordSystems::write(xdr::Writer& out) const {
  out.putUint64(systems.size());
  for (const auto& s : systems) {
    out.putInt64(s.number);
    for (int i = 0; i < 3; ++i) out.putDouble(s.origin(i));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) out.putDouble(s.axes(i, j));
  }
}

std::unique_ptr<Object> CoordSystems::read(xdr::Reader& in) {
  auto c = std::make_unique<CoordSystems>();
  size_t count = in.getCount(8 + 12 * 8);
  c->systems.resize(count);
  for (auto& s : c->systems) {
    s.number = in.getInt64();
    for (int i = 0; i < 3; ++i) s.origin(i) = in.getDouble();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) s.axes(i, j) = in.getDouble();
  }
  return c;
}

std::string CoordSystems::describe() const {
  return std::to_string(systems.size()) + " by 1 CoordSys";
}

bool CoordSystems::print(std::ostream& out, const PrintSettings&) const {
  for (size_t i = 0; i < systems.size(); ++i) {
    const auto& s = systems[i];
    out << "    " << (i + 1) << ") " << s.number << " origin (" << shortest(s.origin(0)) << ','
        << shortest(s.origin(1)) << ',' << shortest(s.origin(2)) << ") axes";
    for (int r = 0; r < 3; ++r)
      out << " (" << shortest(s.axes(r, 0)) << ',' << shortest(s.axes(r, 1)) << ','
          << shortest(s.axes(r, 2)) << ')';
    out << '\n';
  }
  return true;
}

}  // namespace flaps::db
