// The per-point output fields the materials of a scene declare (Material::output_fields),
// gathered into one array per field for the .pvtu, beside the solver's fixed fields.
#pragma once

#include <vector>

#include "mpm/material.hpp"
#include "mpm/material_points.hpp"

namespace talus::mpm {

// The output fields declared by any of `materials`, in order of first declaration
// (a name two materials declare is one field). Throws std::logic_error when they
// declare it with different component counts.
std::vector<OutputField> output_fields(const MaterialTable& materials);

// Per point, the values of `fields` (from output_fields(materials)), one vector per
// field, entry-major. NaN where the point's material does not declare the field, so
// ParaView shows "no value" there rather than a false 0.
template <int D>
std::vector<std::vector<double>> output_field_values(const MaterialPoints<D>& points, const MaterialTable& materials,
                                                     const std::vector<OutputField>& fields);

}  // namespace talus::mpm
