// The matrices listed in the manual's examples (2.3, 10.17, 10.20), shared by
// the id-matching and command tests.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "flaps/database/database.h"

namespace flaps::db::testing {

// 10.17.3 (and 2.3): ten genforce matrices, aerocase 3-7, rfi 0.02 and 0.04.
inline std::vector<std::string> purgeExampleIds() {
  std::vector<std::string> ids;
  for (int c = 3; c <= 7; ++c)
    for (const char* rfi : {"0.02", "0.04"})
      ids.push_back("genforce, aerocase=" + std::to_string(c) + ", aerocond=2,rfr=0,rfi=" + rfi +
                    ",mach=0.8");
  return ids;
}

// 10.20.3: the database listed in the save examples, in the manual's order.
inline std::vector<std::string> saveExampleIds() {
  std::vector<std::string> ids = {
      "nodes,iset=1", "freedoms,iset=1", "modes,iset=1", "freqs,iset=1", "subset,iset=1,id=on1",
      "gm1", "gm2", "gm3", "gm4", "gmass001", "gstif001", "modes001", "freqs001", "nodes,set=1",
      "freedoms,set=1,stage=1", "coordsys,set=1", "subset,set=1,id=n1", "subset,set=1,id=on2",
      "gaf,rfi=0", "gaf,rfi=0.001", "gaf,rfi=0.002", "gaf,rfi=0.005", "gaf,rfi=0.01"};
  for (const char* rfi : {"0.001", "0.002", "0.005"})
    for (const char* rfr : {"-0.01", "0", "0.01"})
      ids.push_back(std::string("genforce, aerocase=1, aerocond=2,rfr=") + rfr + ",rfi=" + rfi +
                    ",mach=0");
  for (const char* rfi : {"0.001", "0.002", "0.005"})
    for (const char* rfr : {"-0.01", "0", "0.01"})
      ids.push_back(std::string("genforce, aerocase=2, aerocond=2,rfr=") + rfr + ",rfi=" + rfi +
                    ",mach=0.51");
  return ids;
}

// A small distinct matrix for each id (value k identifies the k-th id).
inline void fill(Database& db, const std::vector<std::string>& ids) {
  double k = 1;
  for (const auto& s : ids) {
    Eigen::MatrixXd m = Eigen::MatrixXd::Constant(2, 2, k++);
    db.put(MatrixId::parse(s), std::make_shared<Matrix>(m));
  }
}

inline std::vector<std::string> idsOf(const std::vector<Entry>& entries) {
  std::vector<std::string> out;
  for (const auto& e : entries) out.push_back(e.id.str());
  return out;
}

// Canonical text of manual ids (blanks after commas removed).
inline std::vector<std::string> canonical(const std::vector<std::string>& ids) {
  std::vector<std::string> out;
  for (const auto& s : ids) out.push_back(MatrixId::parse(s).str());
  return out;
}

}  // namespace flaps::db::testing
