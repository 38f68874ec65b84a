// The one number formatter of messages and files, for every library (dem/ included,
// so it depends on nothing): %g-style significant digits (3.688e-05, never
// 0.000037), and limits rounded toward the safe side, so a printed limit can be
// used verbatim. Messages use 4 digits, files 15.
#pragma once

#include <string>

namespace talus::text {

// `value` with `digits` significant digits, %g style.
std::string number_text(double value, int digits = 6);
// The shortest text that reads back as exactly `value` (0.99, not 0.98999999999999999).
std::string exact_number_text(double value);
// An upper limit printed with `digits` significant digits, rounded down (a lower
// limit: rounded up), so that the printed figure itself satisfies the limit.
std::string upper_limit_text(double limit, int digits = 4);
std::string lower_limit_text(double limit, int digits = 4);

}  // namespace talus::text
