// Pre-defined constants and conversions (manual 2.5).
//
// A constant used as a conversion factor (<HZPRS>, manual 5.2) brings default
// unit strings: the factor multiplies a value in the internal units to give the
// external units, so HZPRS = 1/(2 pi) turns rad/sec into Hz.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace flaps::parameters {

struct Constant {
  std::string name;
  double value;
  std::string external;  // default external (presentation) units
  std::string internal;  // default internal (computational) units
};

// 1/(2 pi): Hz per rad/sec.
inline constexpr double kHzprs = 0.15915494309189533577;
// 2 pi / 60: rad/sec per rpm (the value the manual's formula in 2.5 gives).
inline constexpr double kRsrpm = 0.10471975511965977462;
// 3600 s/hr / (12 in/ft * 6076.11549 ft/nmi): knots per in/sec, manual eq. 2.1.
inline constexpr double kKpips = 3600.0 / (12.0 * 6076.11549);
inline constexpr double kDpr = 57.295779513082320877;
inline constexpr double kRpd = 0.017453292519943295769;
inline constexpr double kGravity = 386.0885826;  // in/sec^2
inline constexpr double kPi = 3.14159265358979323846;

// All constants of 2.5, in the order the manual lists them.
const std::vector<Constant>& constants();
// nullptr when `name` is not a constant (names are case sensitive).
const Constant* findConstant(std::string_view name);

}  // namespace flaps::parameters
