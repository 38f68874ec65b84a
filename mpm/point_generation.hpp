// Material points from scene geometry: a regular lattice of n points per grid cell
// per direction (cell-centred sub-cells), kept where the body contains them.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "mpm/grid.hpp"

namespace talus::mpm {

// Even-odd rule; vertices x0, y0, x1, y1, ... (m).
bool inside_polygon(const std::vector<double>& vertices, double x, double y);

// What makes `vertices` (x0, y0, x1, y1, ...) no simple polygon with an area: "" when
// it is one; else e.g. "edges 1 and 3 cross" or "zero area (collinear vertices)".
std::string polygon_defect(const std::vector<double>& vertices);

// Lattice points (m) of `grid` with ppc points per cell per direction inside the box
// [lo, hi] for which `inside` is true. Each point stands for a sub-cell of volume
// prod(h_d / ppc).
template <int D>
std::vector<Eigen::Matrix<double, D, 1>> lattice_points(
    const Grid<D>& grid, const Eigen::Matrix<double, D, 1>& lo, const Eigen::Matrix<double, D, 1>& hi, int ppc,
    const std::function<bool(const Eigen::Matrix<double, D, 1>&)>& inside);

}  // namespace talus::mpm
