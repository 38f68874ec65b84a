#include "dem/neighbour_list.hpp"

#include <algorithm>
#include <cmath>

namespace talus::dem {

void NeighbourSearch::build(const std::vector<Vec3>& x, const std::vector<double>& radius, const Mat3& Lr,
                            double rc, double skin, PairList& out) {
  build_epb_ghosts(x, Lr, rc, ghosts);
  const std::size_t n = x.size(), total = n + ghosts.size();
  auto position = [&](std::size_t k) -> const Vec3& { return k < n ? x[k] : ghosts.x[k - n]; };

  // Cell grid over the box widened by rc (where every ghost lies); cells >= rc wide.
  int cells[3];
  double lo[3], width[3];
  for (int a = 0; a < 3; ++a) {
    const double extent = Lr(a, a) + 2.0 * rc;
    cells[a] = std::max(1, static_cast<int>(std::floor(extent / rc)));
    lo[a] = -0.5 * Lr(a, a) - rc;
  }
  // Cap the cell count near the item count (a huge box of small spheres).
  const double cap = 2.0 * static_cast<double>(total) + 64.0;
  while (static_cast<double>(cells[0]) * cells[1] * cells[2] > cap) {
    int& big = cells[0] >= cells[1] ? (cells[0] >= cells[2] ? cells[0] : cells[2]) : (cells[1] >= cells[2] ? cells[1] : cells[2]);
    big = std::max(1, big / 2);
  }
  for (int a = 0; a < 3; ++a) width[a] = (Lr(a, a) + 2.0 * rc) / cells[a];
  auto coord = [&](double c, int a) {
    return std::clamp(static_cast<int>(std::floor((c - lo[a]) / width[a])), 0, cells[a] - 1);
  };
  const std::size_t ncell = static_cast<std::size_t>(cells[0]) * cells[1] * cells[2];

  // Counting sort of items by cell, in index order (deterministic).
  cell_start.assign(ncell + 1, 0);
  item_cell.resize(total);
  for (std::size_t k = 0; k < total; ++k) {
    const Vec3& p = position(k);
    const auto c = static_cast<std::uint32_t>(
        (static_cast<std::size_t>(coord(p[0], 0)) * cells[1] + coord(p[1], 1)) * cells[2] + coord(p[2], 2));
    item_cell[k] = c;
    ++cell_start[c + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) cell_start[c + 1] += cell_start[c];
  cell_items.resize(total);
  {
    // Reuse item_cell as the fill cursor after reading each item's cell.
    std::vector<std::uint32_t>& cursor = out.first;  // borrowed scratch, rewritten below
    cursor.assign(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t k = 0; k < total; ++k) cell_items[cursor[item_cell[k]]++] = static_cast<std::uint32_t>(k);
  }

  // Any image may slide into reach, not only listed pairs: bound over all ghosts (>= 1).
  out.largest_image = Image::Ones();
  for (const Image& img : ghosts.image) out.largest_image = out.largest_image.cwiseMax(img.cwiseAbs());
  const ImageCode code(out.largest_image);
  out.j.clear();
  out.image.clear();
  out.spring.clear();
  out.first.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    out.first[i] = static_cast<std::uint32_t>(out.j.size());
    const Vec3& xi = x[i];
    const int ci[3] = {coord(xi[0], 0), coord(xi[1], 1), coord(xi[2], 2)};
    for (int a = std::max(0, ci[0] - 1); a <= std::min(cells[0] - 1, ci[0] + 1); ++a)
      for (int b = std::max(0, ci[1] - 1); b <= std::min(cells[1] - 1, ci[1] + 1); ++b)
        for (int c = std::max(0, ci[2] - 1); c <= std::min(cells[2] - 1, ci[2] + 1); ++c) {
          const std::size_t cell = (static_cast<std::size_t>(a) * cells[1] + b) * cells[2] + c;
          for (std::uint32_t q = cell_start[cell]; q < cell_start[cell + 1]; ++q) {
            const std::uint32_t k = cell_items[q];
            const std::uint32_t owner = k < n ? k : ghosts.owner[k - n];
            if (owner <= i) continue;  // each pair once, from its lower index
            const double reach = radius[i] + radius[owner] + skin;
            if ((position(k) - xi).squaredNorm() >= reach * reach) continue;
            const Image img = k < n ? Image::Zero() : ghosts.image[k - n];
            out.j.push_back(owner);
            out.image.push_back(static_cast<PairImage>(code(img)));
            out.spring.push_back(Vec3::Zero());
          }
        }
  }
  out.first[n] = static_cast<std::uint32_t>(out.j.size());
}

}  // namespace talus::dem
