// Comma-separated tables (RFC 4180): a header line of column names, then one line per row.
// Numbers have 17 significant digits so they read back exactly; text cells holding a comma,
// quote or line break are quoted.
#pragma once

#include <string>
#include <vector>

namespace flaps::formats {

struct CsvColumn {
  std::string name;
  std::vector<double> numbers;    // a numeric column ...
  std::vector<std::string> text;  // ... or a text column (when not empty)
  size_t size() const { return text.empty() ? numbers.size() : text.size(); }
};

// Columns must have equal lengths. Integral values are written without a decimal point.
std::string csvText(const std::vector<CsvColumn>& columns);
void writeCsv(const std::string& path, const std::vector<CsvColumn>& columns);

}  // namespace flaps::formats
