// Numbers in matrix-id attribute values (manual 2.4) and their comparison to
// AXNSIG significant figures (manual 2.3). Private to the database library:
// the database must not depend on the language library, so it carries its own
// strict reader of the 2.4 forms.
#pragma once

#include <complex>
#include <optional>
#include <string_view>

namespace flaps::db {

// A real in the forms 314, 314.0, 0.0314e+4, 31400.00D-2, .314E+3 (sign
// allowed), or a complex (u+iv), (u+vi), with j accepted for i and blanks
// allowed inside the parentheses. Words such as "inf", "nan" or "0x10" are not
// numbers here (strtod would accept them), so such values compare as strings.
std::optional<std::complex<double>> parseAttributeNumber(std::string_view s);

// Equality to `nsig` significant figures: |a-b| <= 0.5*10^(1-nsig)*max(|a|,|b|),
// i.e. the two agree when rounded to nsig figures (up to rounding-boundary
// cases, where a fixed relative tolerance is the only rule that is symmetric and
// does not depend on the decimal representation).
bool numbersEqual(std::complex<double> a, std::complex<double> b, int nsig);

}  // namespace flaps::db
