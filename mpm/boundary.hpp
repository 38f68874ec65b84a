// Grid boundary conditions on the faces of the domain: free, fixed (no-slip),
// free-slip, and Coulomb-frictional walls. They act on the wall node layer and the
// ghost layer behind it (see grid.hpp).
#pragma once

#include <array>
#include <string>

#include "mpm/grid.hpp"

namespace talus::mpm {

struct Wall {
  enum class Kind { free, fixed, slip, friction };
  Kind kind = Kind::slip;
  double friction = 0.0;  // Coulomb coefficient (friction walls only), -
};

// Faces in the order x_min, x_max, y_min, y_max[, z_min, z_max].
template <int D>
using Walls = std::array<Wall, 2 * D>;

Wall::Kind wall_kind(const std::string& name);  // "free" | "fixed" | "slip" | "friction"
const char* wall_kind_name(Wall::Kind kind);     // the inverse of wall_kind
const char* face_name(int face);                // "x_min", "x_max", ...

// Applies the walls to the node velocities `v` (D per node, m/s) of `grid`'s active
// nodes (grid.mass() must hold the masses the velocities were computed with).
// Slip walls zero the normal component v_n on the wall nodes, fixed walls all of v; the
// ghosts behind them mirror the nodes in front (see fold_ghosts).
// Friction walls are unilateral Coulomb contacts, decided per wall column (the wall node,
// the ghosts behind it and their mirrors): the normal impulse N the wall would give the
// column's material is the wall node's m v_n plus what tying each ghost to its mirror as
// at a slip wall takes (the method of images, the same as fold_ghosts, here on velocities
// with raw masses: the ghosts' share of the normal support counts). N > 0 (contact): the
// ties and v_n = 0 are applied and the wall node's tangential momentum drops by at most
// mu N (Bardenhagen et al. 2001 with the whole normal impulse). N <= 0 (the column is
// separating): no normal constraint and no friction, the nodes move freely.
template <int D>
void apply_walls(const Walls<D>& walls, const Grid<D>& grid, std::span<double> v);

// Method of images for slip and fixed walls: the ghost nodes' velocities are tied to
// their mirrors (v_ghost = R v_mirror, R the reflection apply_walls uses), so what the
// points send to a ghost belongs to the mirror's equation: adds the ghosts' `mass` (may
// be empty) and R times their vector field `vec` (momentum or force, D per node) to the
// mirror nodes, one direction at a time (edge/corner ghosts compose). The ghosts keep
// their values (they stay active and get their velocity from apply_walls). Power stays
// work-conjugate: sum_I v_I . f_I over the tied nodes equals the sum over all nodes.
// Friction walls are unilateral contacts (tied only while pressed, decided after the
// update): nothing is folded there; apply_walls ties their ghosts' velocities instead.
template <int D>
void fold_ghosts(const Walls<D>& walls, const Grid<D>& grid, std::span<double> mass, std::span<double> vec);

// True for a ghost node behind a slip or fixed wall: it holds the image of material that
// fold_ghosts already added to its mirror (outputs leave its mass out of sums).
template <int D>
bool image_node(const Walls<D>& walls, const Grid<D>& grid, std::size_t node);

}  // namespace talus::mpm
