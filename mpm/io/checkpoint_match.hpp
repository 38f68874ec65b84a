// A restart unpacks the points from /packed/bytes (the exact state, bit for bit);
// the readable /points datasets are a copy of the same values. A file whose
// copy and image disagree was edited or is corrupt: refused naming the dataset,
// with the checks the datasets alone cannot carry (det F > 0, inside the grid).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "mpm/io/checkpoint.hpp"
#include "mpm/material_points.hpp"
#include "scene/number_text.hpp"

namespace talus::mpm::io {

// Points [first, first + count) of `pts` were unpacked from the image whose
// first row in `table` is `row`. `inside(x)`: the scene's grid holds position x.
// Each point's heavy state must belong to it (Material::restored_disagreement).
// Throws std::runtime_error naming the dataset and the point.
template <int D, class Inside>
void check_points_match(const MaterialPoints<D>& pts, std::size_t first, std::size_t count,
                        const CheckpointPoints& table, std::uint64_t row, const Inside& inside,
                        const MaterialTable& materials) {
  if (row + count > table.id.size())
    throw std::runtime_error("/packed/bytes holds more points than the /points datasets");
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t p = first + k, r = row + k;
    const std::string point = "point " + std::to_string(table.id[r]) + " (row " + std::to_string(r) + ")";
    auto differ = [&](const char* dataset) {
      throw std::runtime_error(std::string("dataset ") + dataset + ": " + point +
                               " differs from its packed state in /packed/bytes (the file was edited or is corrupt)");
    };
    if (pts.id[p] != table.id[r]) differ("/points/id");
    if (pts.mass[p] != table.mass[r]) differ("/points/mass");
    if (pts.volume[p] != table.volume[r]) differ("/points/volume");
    for (int d = 0; d < D; ++d) {
      if (pts.x(p)[d] != table.position[r * D + d]) differ("/points/position");
      if (pts.v(p)[d] != table.velocity[r * D + d]) differ("/points/velocity");
    }
    for (int c = 0; c < 9; ++c)
      if (pts.stress[9 * p + c] != table.stress[9 * r + c]) differ("/points/stress");
    if (!inside(pts.x(p))) throw std::runtime_error("dataset /points/position: " + point + " lies outside the scene's grid");
    // det F is the point's volume ratio V / V0: a point turned inside out cannot continue.
    if (!pts.F(p).allFinite() || !(pts.F(p).determinant() > 0))
      throw std::runtime_error(point + ": its packed deformation gradient F has det F = " +
                               scene::number_text(pts.F(p).determinant()) + ", not > 0");
    const auto m = static_cast<std::size_t>(pts.material[p]);
    if (m >= materials.size()) continue;  // refused by the caller, naming the material
    RestoredPoint restored{.id = pts.id[p], .mass = pts.mass[p], .volume = pts.volume[p],
                           .volume0 = pts.volume0[p], .time = table.header.time, .steps = table.header.steps};
    restored.F.template topLeftCorner<D, D>() = pts.F(p);
    restored.grad_v = pts.grad_v(p);
    if (const std::string d = materials[m]->restored_disagreement(pts.state(p), restored); !d.empty())
      throw std::runtime_error(point + ": its packed material state does not belong to it: " + d +
                               " (the file was edited or is corrupt)");
  }
}

}  // namespace talus::mpm::io
