// SPDX-License-Identifier: MIT
#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace grainflow {

/// Split `line` at `sep` (no quoting: the CSVs grainflow reads are numeric).
std::vector<std::string> split(std::string_view line, char sep);
/// Trim ASCII white space at both ends.
std::string trim(std::string_view s);
/// Parse a double; "" / "nan" / "NaN" give NaN. Returns false on garbage.
bool parse_double(std::string_view s, double& out);
/// Natural ("human") ordering: "frame2" < "frame10".
bool natural_less(const std::string& a, const std::string& b);
/// Join with ", ".
std::string join(const std::vector<std::string>& items, const std::string& sep = ", ");

}  // namespace grainflow
