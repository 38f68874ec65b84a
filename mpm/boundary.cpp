#include "mpm/boundary.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace talus::mpm {

Wall::Kind wall_kind(const std::string& name) {
  if (name == "free") return Wall::Kind::free;
  if (name == "fixed") return Wall::Kind::fixed;
  if (name == "slip") return Wall::Kind::slip;
  if (name == "friction") return Wall::Kind::friction;
  throw std::invalid_argument("unknown wall type '" + name + "' (known: free, fixed, slip, friction)");
}

const char* face_name(int face) {
  static const char* names[] = {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"};
  return (face >= 0 && face < 6) ? names[face] : "?";
}

template <int D>
void apply_walls(const Walls<D>& walls, const Grid<D>& grid, std::span<double> v) {
  // Wall node layer first.
  for (std::uint32_t n : grid.active()) {
    const auto ijk = grid.logical(n);
    double* vn = v.data() + D * std::size_t(n);
    for (int face = 0; face < 2 * D; ++face) {
      const Wall& w = walls[std::size_t(face)];
      if (w.kind == Wall::Kind::free) continue;
      const int d = face / 2;
      const bool upper = face % 2 == 1;
      if (ijk[d] != (upper ? grid.cells()[d] : 0)) continue;
      const double outward = upper ? vn[d] : -vn[d];  // normal velocity into the wall
      switch (w.kind) {
        case Wall::Kind::fixed:
          for (int e = 0; e < D; ++e) vn[e] = 0.0;
          break;
        case Wall::Kind::slip:
          vn[d] = 0.0;
          break;
        case Wall::Kind::friction: {
          if (outward <= 0) break;  // separating: the wall does not pull
          vn[d] = 0.0;
          double vt = 0;
          for (int e = 0; e < D; ++e) vt += vn[e] * vn[e];
          vt = std::sqrt(vt);
          if (vt > 0) {
            const double scale = std::max(0.0, vt - w.friction * outward) / vt;
            for (int e = 0; e < D; ++e) vn[e] *= scale;
          }
          break;
        }
        case Wall::Kind::free:
          break;
      }
    }
  }
  // Ghost nodes behind a wall mirror the node in front of it: the normal component
  // reflected (odd), the tangential one copied (even) for slip/friction walls and
  // reflected for fixed walls. The interpolated velocity then vanishes (fixed) or has
  // zero normal component (slip) exactly on the wall plane, which a B-spline with plain
  // zero ghosts does not give (its wall would sit ~h/3 behind the face).
  // One direction at a time, each pass over all nodes: a ghost behind two (or three)
  // walls (an edge or corner ghost) is set again by the later pass from a mirror that an
  // earlier pass already set, so it ends as the composed reflection whatever the node order.
  for (int d = 0; d < D; ++d) {
    for (int face = 2 * d; face < 2 * d + 2; ++face) {
      const Wall& w = walls[std::size_t(face)];
      if (w.kind == Wall::Kind::free) continue;
      const bool upper = face % 2 == 1;
      const int wall = upper ? grid.cells()[d] : 0;
      for (std::uint32_t n : grid.active()) {
        const auto ijk = grid.logical(n);
        const int depth = upper ? ijk[d] - wall : wall - ijk[d];
        if (depth <= 0) continue;
        double* vg = v.data() + D * std::size_t(n);
        auto mirror = ijk;
        mirror[d] = upper ? wall - depth : wall + depth;
        const double* vm = v.data() + D * grid.node(mirror);
        for (int e = 0; e < D; ++e) {
          const bool reflect = e == d || w.kind == Wall::Kind::fixed;
          vg[e] = reflect ? -vm[e] : vm[e];
        }
        if (w.kind == Wall::Kind::friction) {
          // Tangential motion of the ghost follows the wall node (friction acted there).
          auto at_wall = ijk;
          at_wall[d] = wall;
          const double* vw = v.data() + D * grid.node(at_wall);
          for (int e = 0; e < D; ++e)
            if (e != d) vg[e] = vw[e];
        }
      }
    }
  }
}

template <int D>
void fold_ghosts(const Walls<D>& walls, const Grid<D>& grid, std::span<double> mass, std::span<double> vec) {
  for (int d = 0; d < D; ++d) {
    for (int face = 2 * d; face < 2 * d + 2; ++face) {
      const Wall& w = walls[std::size_t(face)];
      if (w.kind != Wall::Kind::slip && w.kind != Wall::Kind::fixed) continue;
      const bool upper = face % 2 == 1;
      const int wall = upper ? grid.cells()[d] : 0;
      for (std::size_t n = 0; n < grid.num_nodes(); ++n) {
        const auto ijk = grid.logical(n);
        const int depth = upper ? ijk[d] - wall : wall - ijk[d];
        if (depth <= 0) continue;
        auto mirror = ijk;
        mirror[d] = upper ? wall - depth : wall + depth;
        const std::size_t m = grid.node(mirror);
        if (!mass.empty()) mass[m] += mass[n];
        for (int e = 0; e < D; ++e) {
          const bool reflect = e == d || w.kind == Wall::Kind::fixed;
          vec[D * m + std::size_t(e)] += reflect ? -vec[D * n + std::size_t(e)] : vec[D * n + std::size_t(e)];
        }
      }
    }
  }
}

template <int D>
bool image_node(const Walls<D>& walls, const Grid<D>& grid, std::size_t node) {
  const auto ijk = grid.logical(node);
  for (int face = 0; face < 2 * D; ++face) {
    const Wall::Kind k = walls[std::size_t(face)].kind;
    if (k != Wall::Kind::slip && k != Wall::Kind::fixed) continue;
    const int d = face / 2;
    if (face % 2 == 1 ? ijk[d] > grid.cells()[d] : ijk[d] < 0) return true;
  }
  return false;
}

template bool image_node<2>(const Walls<2>&, const Grid<2>&, std::size_t);
template bool image_node<3>(const Walls<3>&, const Grid<3>&, std::size_t);
template void fold_ghosts<2>(const Walls<2>&, const Grid<2>&, std::span<double>, std::span<double>);
template void fold_ghosts<3>(const Walls<3>&, const Grid<3>&, std::span<double>, std::span<double>);
template void apply_walls<2>(const Walls<2>&, const Grid<2>&, std::span<double>);
template void apply_walls<3>(const Walls<3>&, const Grid<3>&, std::span<double>);

}  // namespace talus::mpm
