// ESA plot files: the project's ASCII layout for solution curves.
//
// The original ESA/ESD format is a Boeing format the manual does not describe
// (10.8, 10.12, 10.21); decisions.md ("ESA plot files") asks for a documented
// layout of our own. The layout is specified in docs/formats/esa.md. In short:
//
//   esa 1
//   curve mode_3 cut=0 mode=3          <- run id, optional cut index and mode number
//   param vtas "true airspeed" "knots" <- name, description, external units
//   param growth "growth rate" ""
//   point 100 -0.02                    <- one row per solution point ...
//   target 976 0                       <- ... "target" marks a target point
//   end
//
// Everything stab, fresp, tresp and param{plot{}} write is a list of such
// curves; vis and import read them back. The reader selects curves by run id
// and parameters by name with regular expressions (import options runid= and
// param=, 10.12.2). Values are written with 17 significant digits, so a file
// this project writes reads back bit-exactly.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flaps/core/error.h"

namespace flaps::formats {

// One column of a curve: the parameter's name (a single word, the name vis and
// import use), a free-text description (for axis labels) and the external units.
struct EsaParameter {
  std::string name;
  std::string description;
  std::string units;
};

// One curve: a run of solution points sharing a run id. Several curves may share
// a run id (the cuts of one aeroelastic mode); cut tells them apart.
struct EsaCurve {
  std::string runid;          // e.g. "mode_3"; one word, no blanks
  int mode = 0;               // aeroelastic mode number, 0 when not a mode
  int cut = 0;                // cut index within the run (0 = the only or first)
  std::vector<EsaParameter> params;
  Eigen::MatrixXd values;     // one row per point, one column per parameter
  std::vector<bool> target;   // per point: true for a target (e.g. flutter crossing)

  int rows() const { return static_cast<int>(values.rows()); }
  // Column of a parameter, or -1 when the curve does not carry it.
  int column(const std::string& name) const;
  // "mode 3", "mode 3 cut 2" or the run id: what a legend shows.
  std::string label() const;
};

// Which curves and parameters to read. Each entry is a regular expression
// (POSIX extended syntax, appendix I) that must match the whole run id or
// parameter name; an empty list selects everything. A curve left with no
// parameters after the param= selection is dropped.
struct EsaSelection {
  std::vector<std::string> runid;
  std::vector<std::string> param;
};

// Writes the curves; throws flaps::Error when a curve is inconsistent
// (names with blanks, values/params/target sizes that disagree) or the file
// cannot be written.
void writeEsa(std::ostream& out, const std::vector<EsaCurve>& curves);
void writeEsa(const std::string& path, const std::vector<EsaCurve>& curves);

// Reads an ESA file; a malformed file gives flaps::Error naming the file and
// line. sourceName is used in messages when reading from a stream.
std::vector<EsaCurve> readEsa(std::istream& in, const EsaSelection& select = {},
                              const std::string& sourceName = "<stream>");
std::vector<EsaCurve> readEsa(const std::string& path, const EsaSelection& select = {});

// True when the first non-comment line of the text looks like an ESA header
// (format detection when the extension misleads).
bool looksLikeEsa(const std::string& firstBytes);

}  // namespace flaps::formats
