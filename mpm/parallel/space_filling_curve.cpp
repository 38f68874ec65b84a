#include "mpm/parallel/space_filling_curve.hpp"

#include <algorithm>
#include <stdexcept>

namespace talus::mpm::parallel {

std::uint64_t morton_key(std::span<const int> cell) {
  const std::size_t dims = cell.size();
  if (dims != 2 && dims != 3) throw std::invalid_argument("morton_key: 2 or 3 indices");
  const int bits = dims == 2 ? 32 : 21;
  const std::uint64_t max_index = (std::uint64_t{1} << bits) - 1;
  std::uint64_t key = 0;
  for (std::size_t d = 0; d < dims; ++d) {
    const std::uint64_t c = std::min<std::uint64_t>(static_cast<std::uint64_t>(std::max(cell[d], 0)), max_index);
    for (int b = 0; b < bits; ++b) key |= ((c >> b) & 1u) << (b * dims + d);
  }
  return key;
}

}  // namespace talus::mpm::parallel
