#include "relax_cell_grid.hpp"

#include <algorithm>
#include <cmath>

namespace lfdem::detail {

void RelaxCellGrid::build(const std::vector<Vec3>& positions, const Vec3& box, double shift,
                          double reach) {
  positions_ = &positions;
  box_ = box;
  shift_ = shift;
  for (int k = 0; k < 3; ++k) {
    // Cap the cell count so a tiny reach in a huge box cannot allocate without bound. A reach
    // of 0 (no particles: radius 0) or NaN gives one cell.
    const double cells = reach > 0 ? std::floor(box[k] / reach) : 1.0;
    n_[k] = static_cast<int>(std::clamp(std::isfinite(cells) ? cells : 1.0, 1.0, 1024.0));
  }
  // And in total: more cells than a few per particle only costs memory (the fuzzer found 2^30
  // cells, 4 GB, for an empty configuration). Halving an axis keeps each edge >= reach.
  const long limit = 8 * static_cast<long>(positions.size()) + 64;
  while (static_cast<long>(n_[0]) * n_[1] * n_[2] > limit) {
    int* widest = &*std::max_element(n_.begin(), n_.end());
    *widest = std::max(1, *widest / 2);
  }
  const int ncell = n_[0] * n_[1] * n_[2];
  cell_start_.assign(ncell + 1, 0);
  const int np = static_cast<int>(positions.size());
  std::vector<int> cell(np);
  for (int i = 0; i < np; ++i) {
    const Vec3& p = positions[i];
    cell[i] = (cell_of(2, p[2]) * n_[1] + cell_of(1, p[1])) * n_[0] + cell_of(0, p[0]);
    ++cell_start_[cell[i] + 1];
  }
  for (int c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  order_.assign(np, 0);
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (int i = 0; i < np; ++i) order_[fill[cell[i]]++] = i;
}

int RelaxCellGrid::cell_of(int axis, double x) const {
  // Positions are in [0, L); the clamp only guards the x == L rounding edge.
  const int c = static_cast<int>(x / box_[axis] * n_[axis]);
  return std::clamp(c, 0, n_[axis] - 1);
}

void RelaxCellGrid::axis_range(int axis, int c, std::vector<int>& out) const {
  out.clear();
  const int n = n_[axis];
  if (n < 3 || c < 0) {
    for (int k = 0; k < n; ++k) out.push_back(k);
    return;
  }
  out.push_back((c + n - 1) % n);
  out.push_back(c);
  out.push_back((c + 1) % n);
}

}  // namespace lfdem::detail
