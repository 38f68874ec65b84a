#include "mpm/boundary.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace talus::mpm {

namespace {
constexpr std::array<const char*, 4> kKindNames = {"free", "fixed", "slip", "friction"};  // Wall::Kind order
}  // namespace

Wall::Kind wall_kind(const std::string& name) {
  for (std::size_t k = 0; k < kKindNames.size(); ++k)
    if (name == kKindNames[k]) return Wall::Kind(k);
  throw std::invalid_argument("unknown wall type '" + name + "' (known: free, fixed, slip, friction)");
}

const char* wall_kind_name(Wall::Kind kind) { return kKindNames[std::size_t(kind)]; }

const char* face_name(int face) {
  static const char* names[] = {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"};
  return (face >= 0 && face < 6) ? names[face] : "?";
}

namespace {

// Unilateral Coulomb contact of the friction wall `face` on each column of nodes through
// an active wall node: the wall node and the pairs (ghost behind it at depth k, its
// mirror in front). In contact the pairs are tied as at a slip wall (fold_ghosts'
// method of images, written on velocities with the raw masses: the same result) and the
// wall node loses its normal velocity; the normal impulse N these constraints give the
// material is summed over the column, and the wall node's tangential momentum drops by
// at most mu N. A column whose constraints would pull (N <= 0) is separating: left free.
template <int D>
void friction_contact(const Walls<D>& walls, int face, const Grid<D>& grid, std::span<double> v) {
  const double mu = walls[std::size_t(face)].friction;
  const int d = face / 2;
  const bool upper = face % 2 == 1;
  const int wall = upper ? grid.cells()[d] : 0;
  const int into = upper ? 1 : -1;  // index step from the domain into the wall
  const double s = into;            // sign of the velocity component into the wall
  const auto mass = grid.mass();
  struct Pair {
    std::size_t ghost, mirror;
    double mg, mm, ag, am;  // kg, and velocity into the wall (m/s)
  };
  for (std::uint32_t n : grid.active()) {
    auto ijk = grid.logical(n);
    if (ijk[d] != wall) continue;
    // A column of images behind a slip/fixed wall: its mass is folded into the mirror column.
    if (image_node<D>(walls, grid, n)) continue;
    const double mw = mass[n];
    double* vw = v.data() + D * std::size_t(n);
    double N = mw * s * vw[d];  // kg m/s: impulse that stops the wall node's normal motion
    std::array<Pair, Grid<D>::kGhost> pairs;
    int count = 0;
    for (int k = 1; k <= Grid<D>::kGhost; ++k) {
      auto g = ijk, m = ijk;
      g[d] = wall + into * k;
      m[d] = wall - into * k;
      if (m[d] < 0 || m[d] > grid.cells()[d]) continue;
      const std::size_t gn = grid.node(g), mn = grid.node(m);
      const double mg = mass[gn], mm = mass[mn];
      if (!(mg > 0) || !(mm > 0)) continue;
      const Pair p{gn, mn, mg, mm, s * v[D * gn + std::size_t(d)], s * v[D * mn + std::size_t(d)]};
      // Tying v_ghost = -v_mirror (normal) takes 2 mg mm / (mg + mm) (ag + am) from the pair.
      N += 2 * mg * mm / (mg + mm) * (p.ag + p.am);
      pairs[std::size_t(count++)] = p;
    }
    if (!(N > 0)) continue;  // separating, or no load: no normal constraint, no friction
    for (int k = 0; k < count; ++k) {
      const Pair& p = pairs[std::size_t(k)];
      double* vg = v.data() + D * p.ghost;
      double* vm = v.data() + D * p.mirror;
      const double an = (p.mm * p.am - p.mg * p.ag) / (p.mm + p.mg);
      vm[d] = s * an;
      vg[d] = -s * an;
      for (int e = 0; e < D; ++e) {
        if (e == d) continue;
        vm[e] = vg[e] = (p.mm * vm[e] + p.mg * vg[e]) / (p.mm + p.mg);
      }
    }
    vw[d] = 0.0;
    double vt = 0;
    for (int e = 0; e < D; ++e) vt += vw[e] * vw[e];
    vt = std::sqrt(vt);
    if (vt > 0) {
      const double scale = std::max(0.0, vt - mu * N / mw) / vt;  // Coulomb: |dp_t| <= mu N
      for (int e = 0; e < D; ++e) vw[e] *= scale;
    }
  }
}

}  // namespace

template <int D>
void apply_walls(const Walls<D>& walls, const Grid<D>& grid, std::span<double> v) {
  // Friction walls first (contact on their wall columns, ghosts included); the slip and
  // fixed walls after them act on what they leave (a corner node on both keeps v = 0
  // where the slip/fixed wall says so, and images of friction ghosts are composed).
  for (int face = 0; face < 2 * D; ++face)
    if (walls[std::size_t(face)].kind == Wall::Kind::friction) friction_contact<D>(walls, face, grid, v);
  // Slip/fixed wall node layer.
  for (std::uint32_t n : grid.active()) {
    const auto ijk = grid.logical(n);
    double* vn = v.data() + D * std::size_t(n);
    for (int face = 0; face < 2 * D; ++face) {
      const Wall& w = walls[std::size_t(face)];
      if (w.kind != Wall::Kind::fixed && w.kind != Wall::Kind::slip) continue;
      const int d = face / 2;
      const bool upper = face % 2 == 1;
      if (ijk[d] != (upper ? grid.cells()[d] : 0)) continue;
      if (w.kind == Wall::Kind::fixed)
        for (int e = 0; e < D; ++e) vn[e] = 0.0;
      else
        vn[d] = 0.0;
    }
  }
  // Ghost nodes behind a slip/fixed wall mirror the node in front of it: the normal
  // component reflected (odd), the tangential one copied (even) for slip walls and
  // reflected for fixed walls. The interpolated velocity then vanishes (fixed) or has
  // zero normal component (slip) exactly on the wall plane, which a B-spline with plain
  // zero ghosts does not give (its wall would sit ~h/3 behind the face).
  // One direction at a time, each pass over all nodes: a ghost behind two (or three)
  // walls (an edge or corner ghost) is set again by the later pass from a mirror that an
  // earlier pass already set, so it ends as the composed reflection whatever the node order.
  for (int d = 0; d < D; ++d) {
    for (int face = 2 * d; face < 2 * d + 2; ++face) {
      const Wall& w = walls[std::size_t(face)];
      if (w.kind != Wall::Kind::fixed && w.kind != Wall::Kind::slip) continue;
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
      // Only the ghost layers behind the wall (each adds to a distinct mirror: order-free).
      for (int depth = 1; depth <= Grid<D>::kGhost; ++depth) {
        const int ghost = upper ? wall + depth : wall - depth, mirror_index = upper ? wall - depth : wall + depth;
        const std::ptrdiff_t to_mirror = std::ptrdiff_t(grid.node_stride(d)) * (mirror_index - ghost);
        grid.for_each_in_layer(d, ghost, [&](std::size_t n) {
          const std::size_t m = std::size_t(std::ptrdiff_t(n) + to_mirror);
          if (!mass.empty()) mass[m] += mass[n];
          for (int e = 0; e < D; ++e) {
            const bool reflect = e == d || w.kind == Wall::Kind::fixed;
            vec[D * m + std::size_t(e)] += reflect ? -vec[D * n + std::size_t(e)] : vec[D * n + std::size_t(e)];
          }
        });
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
