// The number formatter of scene messages: text/number_text.hpp, under the scene's
// namespace (the scene code and its many callers name it scene::number_text).
#pragma once

#include "text/number_text.hpp"

namespace talus::scene {

using text::exact_number_text;
using text::lower_limit_text;
using text::number_text;
using text::upper_limit_text;

}  // namespace talus::scene
