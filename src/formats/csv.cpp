// CSV tables; see csv.h.
#include "flaps/formats/csv.h"

#include <cmath>
#include <cstdio>

#include "flaps/core/error.h"
#include "util.h"

namespace flaps::formats {
namespace {

std::string cell(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + '"';
}

std::string number(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Inf" : "-Inf";
  char buf[40];
  if (v == std::floor(v) && std::fabs(v) < 1e15) std::snprintf(buf, sizeof buf, "%.0f", v);
  else std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

std::string csvText(const std::vector<CsvColumn>& columns) {
  std::string out;
  const size_t rows = columns.empty() ? 0 : columns[0].size();
  for (size_t j = 0; j < columns.size(); ++j) {
    if (columns[j].size() != rows)
      throw Error("CSV column '" + columns[j].name + "' has " + std::to_string(columns[j].size()) + " rows, not " +
                  std::to_string(rows));
    out += (j ? "," : "") + cell(columns[j].name);
  }
  out += '\n';
  for (size_t i = 0; i < rows; ++i) {
    for (size_t j = 0; j < columns.size(); ++j) {
      if (j) out += ',';
      out += columns[j].text.empty() ? number(columns[j].numbers[i]) : cell(columns[j].text[i]);
    }
    out += '\n';
  }
  return out;
}

void writeCsv(const std::string& path, const std::vector<CsvColumn>& columns) {
  detail::writeWholeFile(path, csvText(columns));
}

}  // namespace flaps::formats
