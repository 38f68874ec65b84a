#include "mpm/point_output.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace talus::mpm {

std::vector<OutputField> output_fields(const MaterialTable& materials) {
  std::vector<OutputField> out;
  for (const auto& m : materials)
    for (const OutputField& f : m->output_fields()) {
      const auto same = std::find_if(out.begin(), out.end(), [&](const OutputField& o) { return o.name == f.name; });
      if (same == out.end()) out.push_back(f);
      else if (same->components != f.components)
        throw std::logic_error("output field '" + f.name + "' declared with " + std::to_string(same->components) +
                               " and " + std::to_string(f.components) + " components");
    }
  return out;
}

template <int D>
std::vector<std::vector<double>> output_field_values(const MaterialPoints<D>& points, const MaterialTable& materials,
                                                     const std::vector<OutputField>& fields) {
  std::vector<std::vector<double>> values(fields.size());
  for (std::size_t k = 0; k < fields.size(); ++k)
    values[k].assign(points.size() * std::size_t(fields[k].components), std::numeric_limits<double>::quiet_NaN());
  // For each material, the index in `fields` of each field it declares, in its order.
  std::vector<std::vector<std::size_t>> slot(materials.size());
  std::vector<std::size_t> width(materials.size(), 0);
  for (std::size_t m = 0; m < materials.size(); ++m)
    for (const OutputField& f : materials[m]->output_fields()) {
      const auto k = std::find_if(fields.begin(), fields.end(), [&](const OutputField& o) { return o.name == f.name; });
      if (k == fields.end()) throw std::logic_error("output field '" + f.name + "' is not in the field list");
      slot[m].push_back(std::size_t(k - fields.begin()));
      width[m] += std::size_t(f.components);
    }
  std::vector<double> buffer;
  for (std::size_t p = 0; p < points.size(); ++p) {
    const auto m = std::size_t(points.material[p]);
    if (slot[m].empty()) continue;
    buffer.assign(width[m], 0.0);
    materials[m]->output_values(points.state(p), buffer);
    std::size_t at = 0;
    for (std::size_t k : slot[m]) {
      const auto c = std::size_t(fields[k].components);
      std::copy_n(buffer.begin() + std::ptrdiff_t(at), c, values[k].begin() + std::ptrdiff_t(p * c));
      at += c;
    }
  }
  return values;
}

template std::vector<std::vector<double>> output_field_values<2>(const MaterialPoints<2>&, const MaterialTable&,
                                                                 const std::vector<OutputField>&);
template std::vector<std::vector<double>> output_field_values<3>(const MaterialPoints<3>&, const MaterialTable&,
                                                                 const std::vector<OutputField>&);

}  // namespace talus::mpm
