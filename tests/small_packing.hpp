// The small random packing of the coupled tests: 100 spheres, d in [0.8, 1.2] mm, in a
// 5.5 mm box (seed 3), prepared in about a second. The keys of a packing table, to
// follow a "[packing]" or "[materials.rve.packing]" line of a test scene.
#pragma once

namespace talus::test {

inline constexpr const char* kSmallPackingKeys = R"(type = "random"
count = 100
diameter_min = 0.8e-3
diameter_max = 1.2e-3
box = 5.5e-3
seed = 3
)";

}  // namespace talus::test
