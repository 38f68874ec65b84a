// Mutations of a scene file (TOML text) and of any file's bytes, for the fuzz
// tests. Each returns the mutated text and appends what it did to `log` (one
// line per mutation), so a finding can be read and reproduced.
#pragma once

#include <random>
#include <string>

namespace talus::fuzz {

using Rng = std::mt19937_64;

// One to three of: truncation, bit flips, a value replaced by NaN/inf/huge/
// negative/zero/another type, an array resized, a line deleted or duplicated, a
// table header turned into an array of tables, a key misspelt.
std::string mutate_toml(const std::string& text, Rng& rng, std::string& log);

// Truncation or bit flips of raw bytes (binary files: HDF5 checkpoints).
std::string mutate_bytes(const std::string& bytes, Rng& rng, std::string& log);

// Uniform integer in [0, n) (n > 0).
std::size_t pick(Rng& rng, std::size_t n);

}  // namespace talus::fuzz
