#include "flaps/parameters/constants.h"

namespace flaps::parameters {

const std::vector<Constant>& constants() {
  static const std::vector<Constant> all = {
      {"HZPRS", kHzprs, "Hz", "rad/sec"},
      {"RSRPM", kRsrpm, "rad/sec", "rpm"},
      {"KPIPS", kKpips, "knots", "in/sec"},
      {"DPR", kDpr, "deg", "rad"},
      {"RPD", kRpd, "rad", "deg"},
      {"G", kGravity, "lbm-in/sec^2", "lbf"},
      {"PI", kPi, "", ""},
  };
  return all;
}

const Constant* findConstant(std::string_view name) {
  for (const auto& c : constants())
    if (c.name == name) return &c;
  return nullptr;
}

}  // namespace flaps::parameters
