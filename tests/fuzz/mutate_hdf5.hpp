// Mutations of an HDF5 file through the HDF5 C API (a checkpoint that opens but
// lies): one dataset or attribute, picked at random, has an element or all its
// values set to NaN/inf/huge/negative/zero, bits of an element flipped, its rows
// cut or extended, its string (the stored scene) mutated as TOML, or is deleted.
#pragma once

#include <filesystem>
#include <string>

#include "tests/fuzz/mutate_text.hpp"

namespace talus::fuzz {

// Rewrites `file` in place; appends what it did to `log`. Throws std::runtime_error
// if the file does not open as HDF5 (the caller made it, so that is a test bug).
void mutate_hdf5(const std::filesystem::path& file, Rng& rng, std::string& log);

// Sets element `element` (row-major) of the numeric dataset `dataset` of `file` to
// `value`, converted by HDF5 to the dataset's type (a targeted mutation). Throws
// std::runtime_error if the dataset is missing or shorter.
void set_element(const std::filesystem::path& file, const std::string& dataset, std::size_t element, double value);
// The value of that element, as a double.
double get_element(const std::filesystem::path& file, const std::string& dataset, std::size_t element);

}  // namespace talus::fuzz
