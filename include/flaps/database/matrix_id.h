// Matrix ids (manual section 2.3): a name plus any number of attribute=value
// pairs, e.g. "genforce,rfr=0,rfi=0.02,mach=0.8".
//
// Rules implemented here:
// - Names and attribute names are case sensitive (2.3.1).
// - Attribute values that parse as numbers (real or complex, any format of
//   section 2.4) compare as numbers to AXNSIG significant figures (default 6),
//   so rfi=0.01, rfi=1e-2 and rfi=0.01000001 are the same id. Other values
//   compare as strings.
// - A pattern may end in "..." (any further attributes); a pattern may consist
//   of attributes alone ("id=pk") and then matches any name.
// - Attribute order does not matter for matching; the stored order is kept for
//   printing.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "flaps/core/error.h"

namespace flaps::db {

struct Attribute {
  std::string name;
  std::string value;
};

class MatrixId {
 public:
  MatrixId() = default;
  explicit MatrixId(std::string name) : name_(std::move(name)) {}

  // Parses "name,a=1,b=2", "name,a=1,...", "a=1" (attributes only), allowing
  // blanks around commas and '='. Throws flaps::Error (at `where`) on syntax errors.
  static MatrixId parse(std::string_view text, const SourceLoc& where = {});

  const std::string& name() const { return name_; }  // empty for attribute-only patterns
  const std::vector<Attribute>& attributes() const { return attrs_; }
  bool ellipsis() const { return ellipsis_; }
  void setEllipsis(bool e) { ellipsis_ = e; }
  std::optional<std::string> attribute(const std::string& name) const;
  void setAttribute(const std::string& name, const std::string& value);  // adds or replaces
  void removeAttribute(const std::string& name);

  // Canonical text: "name,a=1,b=2" (with ",..." when ellipsis is set).
  std::string str() const;

  // True when this id, used as a pattern, selects `stored`: same name (unless
  // the pattern has none), every pattern attribute present with an equal value,
  // and no other attributes unless the pattern has an ellipsis or no name.
  bool matches(const MatrixId& stored, int nsig) const;
  // Exact identity to nsig significant figures (same attribute set).
  bool sameAs(const MatrixId& other, int nsig) const;

 private:
  std::string name_;
  std::vector<Attribute> attrs_;
  bool ellipsis_ = false;
};

// Compare two attribute values: numerically to nsig significant figures when
// both are numbers, otherwise as strings.
bool attributeValuesEqual(const std::string& a, const std::string& b, int nsig);

// The AXNSIG setting: the environment variable when set to a positive integer, else 6.
int significantFiguresFromEnvironment();

}  // namespace flaps::db
