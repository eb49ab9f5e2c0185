// Writes sparse matrices for tests/eigen/eigsh_reference.py (raw coordinate lists)
// and runs it; shared by the eigsh test and the benchmark.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <Eigen/Sparse>

namespace flaps::testing {

inline void writeRawSparse(const std::filesystem::path& dir, const std::string& name, const Eigen::SparseMatrix<double>& A) {
  std::vector<int32_t> r, c;
  std::vector<double> v;
  for (int k = 0; k < A.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, k); it; ++it) {
      r.push_back(int32_t(it.row()));
      c.push_back(int32_t(it.col()));
      v.push_back(it.value());
    }
  std::ofstream(dir / (name + ".rows"), std::ios::binary).write(reinterpret_cast<const char*>(r.data()), std::streamsize(r.size() * 4));
  std::ofstream(dir / (name + ".cols"), std::ios::binary).write(reinterpret_cast<const char*>(c.data()), std::streamsize(c.size() * 4));
  std::ofstream(dir / (name + ".vals"), std::ios::binary).write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * 8));
  std::ofstream(dir / "size.txt") << A.rows();
}

// True when Debian's python3 with scipy is there.
inline bool haveScipy() { return std::system("/usr/bin/python3 -c 'import scipy.sparse.linalg' > /dev/null 2>&1") == 0; }

// Runs the reference script; returns its output lines.
inline std::vector<std::string> runEigsh(const std::string& script, const std::filesystem::path& dir, int nev, double sigma,
                                         int repeat = 0) {
  std::string cmd = "/usr/bin/python3 '" + script + "' '" + dir.string() + "' " + std::to_string(nev) + " " +
                    std::to_string(sigma) + (repeat > 0 ? " " + std::to_string(repeat) : "") + " > '" +
                    (dir / "eigsh.txt").string() + "' 2>&1";
  std::vector<std::string> out;
  if (std::system(cmd.c_str()) != 0) return out;
  std::ifstream in(dir / "eigsh.txt");
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

}  // namespace flaps::testing
