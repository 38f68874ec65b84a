// What a scene may claim: memory and work, estimated during validation, so a scene
// that cannot fit or cannot finish is refused naming the key, instead of ending in
// std::bad_alloc half-way or running 0 steps (an overflowed count) or forever.
#pragma once

#include <cstdint>
#include <string>

#include "scene/scene.hpp"

namespace talus::scene {

// Bytes this process can still allocate: MemAvailable of /proc/meminfo (the free and
// reclaimable memory of the machine), capped by RLIMIT_AS; 0 when unknown.
std::uint64_t available_memory_bytes();

// Throws SceneError at `key` when `bytes` (an estimate of what `what` needs) exceeds the
// available memory; the message gives both figures.
void check_memory(const Scene& scene, const std::string& key, double bytes, const std::string& what);

// The most steps a run may take: past 2^48, t + dt at t = duration rounds by more
// than 1/16 of dt (a double has 52 bits), so the clock no longer adds up to the duration.
inline constexpr double kMaxSteps = 281474976710656.0;  // 2^48

// Checks a run of `steps` steps (duration / dt, not rounded) of `items` of `item_name`
// ("particle", "point") each: throws SceneError at `key` when the count is not finite, below one step
// or above kMaxSteps, or items x steps overflows a 64-bit counter; `why` says where
// the step comes from. Returns the projection "N steps x M points = K point-steps".
std::string check_work(const Scene& scene, const std::string& key, double steps, double items,
                       const std::string& item_name, const std::string& why);

// "38.2 GB", "512 kB": a byte count for messages.
std::string bytes_text(double bytes);

}  // namespace talus::scene
