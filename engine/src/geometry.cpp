#include "geometry.hpp"

#include <algorithm>

namespace lfdem::detail {
namespace {

int cell_count(double L, double edge) { return std::max(1, static_cast<int>(std::floor(L / edge))); }

int wrap_index(int k, int n) { return ((k % n) + n) % n; }

}  // namespace

std::vector<FoundPair> find_pairs(const std::vector<Vec3>& x, const std::vector<double>& a,
                                  const Box& box, double lub_max_gap) {
  const int N = static_cast<int>(x.size());
  std::vector<FoundPair> out;
  if (N < 2) return out;
  const double amax = *std::max_element(a.begin(), a.end());
  const double rc = pair_cutoff(amax, amax, lub_max_gap);
  const int nx = cell_count(box.Lx, rc), ny = cell_count(box.Ly, rc), nz = cell_count(box.Lz, rc);
  const double wx = box.Lx / nx, wy = box.Ly / ny, wz = box.Lz / nz;
  const int ncell = nx * ny * nz;
  auto cell_of = [&](int cx, int cy, int cz) { return (cz * ny + cy) * nx + cx; };

  // Counting sort of particles into cells.
  std::vector<int> cell(N), start(ncell + 1, 0), members(N);
  for (int p = 0; p < N; ++p) {
    const int cx = std::min(nx - 1, static_cast<int>(x[p].x() / wx));
    const int cy = std::min(ny - 1, static_cast<int>(x[p].y() / wy));
    const int cz = std::min(nz - 1, static_cast<int>(x[p].z() / wz));
    cell[p] = cell_of(cx, cy, cz);
    ++start[cell[p] + 1];
  }
  for (int c = 0; c < ncell; ++c) start[c + 1] += start[c];
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int p = 0; p < N; ++p) members[fill[cell[p]]++] = p;
  }

  std::vector<int> cells;
  std::vector<int> candidates;
  for (int i = 0; i < N; ++i) {
    cells.clear();
    const int cz = std::min(nz - 1, static_cast<int>(x[i].z() / wz));
    const int cy = std::min(ny - 1, static_cast<int>(x[i].y() / wy));
    for (int dz = -1; dz <= 1; ++dz) {
      const int kz = cz + dz;
      // Across the z boundary the image layer is displaced by the Lees-Edwards shift.
      double xs = x[i].x();
      if (kz >= nz) xs -= box.shift;
      if (kz < 0) xs += box.shift;
      const int x_lo = static_cast<int>(std::floor((xs - rc) / wx));
      const int x_hi = static_cast<int>(std::floor((xs + rc) / wx));
      for (int dy = -1; dy <= 1; ++dy)
        for (int kx = x_lo; kx <= std::min(x_hi, x_lo + nx - 1); ++kx)
          cells.push_back(cell_of(wrap_index(kx, nx), wrap_index(cy + dy, ny), wrap_index(kz, nz)));
    }
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    candidates.clear();
    for (int c : cells)
      for (int q = start[c]; q < start[c + 1]; ++q)
        if (members[q] > i) candidates.push_back(members[q]);
    std::sort(candidates.begin(), candidates.end());
    for (int j : candidates) {
      Vec3 r = x[j] - x[i];
      box.minimum_image(r);
      const double cut = pair_cutoff(a[i], a[j], lub_max_gap);
      if (r.squaredNorm() < cut * cut) out.push_back({i, j});
    }
  }
  return out;
}

}  // namespace lfdem::detail
