// The one JSON writer of the summaries (summary.json of talus rve and talus run):
// strings escaped as RFC 8259 requires (a path with a quote, a backslash or a
// newline stays valid JSON), numbers that read back, non-finite numbers as null.
#pragma once

#include <string>
#include <string_view>

#include <Eigen/Core>

namespace talus::app {

// `text` as a JSON string literal, quotes included.
std::string json_string(std::string_view text);
// `value` with `digits` significant digits; null when not finite (JSON has no NaN, inf).
std::string json_number(double value, int digits = 15);
// A 3x3 matrix as [[row 0], [row 1], [row 2]].
std::string json_matrix(const Eigen::Matrix3d& m);

}  // namespace talus::app
