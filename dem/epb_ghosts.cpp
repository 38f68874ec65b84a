#include "dem/epb_ghosts.hpp"

namespace talus::dem {
namespace {

// Adds the image of ghost/particle `from` shifted by `delta` lattice steps,
// then re-wraps the axes below `axis` (x, y are re-mapped into the box).
void add_image(const std::vector<Vec3>& x, const Mat3& Lr, std::uint32_t owner, Image image, int axis,
               Ghosts& out) {
  Vec3 p = x[owner] + image_shift(Lr, image);
  for (int a = axis - 1; a >= 0; --a) {
    const double half = 0.5 * Lr(a, a);
    // Reduced lattice: one step suffices; the loop guards against round-off only.
    for (int guard = 0; guard < 4 && p[a] >= half; ++guard) {
      image[a] -= 1;
      p = x[owner] + image_shift(Lr, image);
    }
    for (int guard = 0; guard < 4 && p[a] < -half; ++guard) {
      image[a] += 1;
      p = x[owner] + image_shift(Lr, image);
    }
  }
  out.owner.push_back(owner);
  out.image.push_back(image);
  out.x.push_back(p);
}

}  // namespace

void build_epb_ghosts(const std::vector<Vec3>& x, const Mat3& Lr, double rc, Ghosts& out) {
  out.clear();
  const auto n = static_cast<std::uint32_t>(x.size());
  for (int axis = 2; axis >= 0; --axis) {  // z, then y, then x (Table 1 steps 1-2, 3-4, 5-6)
    const double lo = -0.5 * Lr(axis, axis) + rc, hi = 0.5 * Lr(axis, axis) - rc;
    const std::size_t ghosts_so_far = out.size();
    // Real particles, then every ghost made by the earlier axes.
    for (std::uint32_t i = 0; i < n; ++i) {
      const double c = x[i][axis];
      Image e = Image::Zero();
      if (c < lo) e[axis] = 1, add_image(x, Lr, i, e, axis, out);
      if (c >= hi) e[axis] = -1, add_image(x, Lr, i, e, axis, out);
    }
    for (std::size_t g = 0; g < ghosts_so_far; ++g) {
      const double c = out.x[g][axis];
      Image e = out.image[g];
      const std::uint32_t owner = out.owner[g];
      if (c < lo) e[axis] += 1, add_image(x, Lr, owner, e, axis, out);
      e = out.image[g];
      if (c >= hi) e[axis] -= 1, add_image(x, Lr, owner, e, axis, out);
    }
  }
}

}  // namespace talus::dem
