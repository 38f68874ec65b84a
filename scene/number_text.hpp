// Numbers in messages: %g-style significant digits (3.688e-05, never 0.000037), and
// limits rounded toward the safe side, so a printed limit can be used verbatim.
#pragma once

#include <string>

namespace talus::scene {

// `value` with `digits` significant digits, %g style.
std::string number_text(double value, int digits = 6);
// An upper limit printed with `digits` significant digits, rounded down (a lower
// limit: rounded up), so that the printed figure itself satisfies the limit.
std::string upper_limit_text(double limit, int digits = 4);
std::string lower_limit_text(double limit, int digits = 4);

}  // namespace talus::scene
