// Byte image of a dem::Rve::State, for MaterialState::pack/unpack: the same
// bytes move an RVE between ranks and store it in an MPM checkpoint. Format
// (native endianness, one machine kind): a magic word and version, then each
// field as a uint64 element count followed by the raw doubles/integers.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "dem/rve.hpp"

namespace talus::coupling {

void pack_rve_state(const dem::Rve::State& state, std::vector<std::byte>& out);
// Reads what pack_rve_state wrote from the front of `in`, advancing it. Throws
// std::runtime_error naming the field on a short, corrupt or oversized image
// (no count is trusted beyond the bytes that remain).
dem::Rve::State unpack_rve_state(std::span<const std::byte>& in);

}  // namespace talus::coupling
