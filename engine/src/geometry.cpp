#include "geometry.hpp"

#include <algorithm>

namespace lfdem::detail {
namespace {

int cell_count(double L, double edge) { return std::max(1, static_cast<int>(std::floor(L / edge))); }

int wrap_index(int k, int n) { return ((k % n) + n) % n; }

}  // namespace

std::vector<FoundPair> find_pairs(const std::vector<Vec3>& x, const std::vector<double>& a,
                                  const Box& box, double lub_max_gap) {
  PairSearch search;
  return search.find(x, a, box, lub_max_gap);
}

const std::vector<FoundPair>& PairSearch::find(const std::vector<Vec3>& x,
                                               const std::vector<double>& a, const Box& box,
                                               double lub_max_gap) {
  const int N = static_cast<int>(x.size());
  std::vector<FoundPair>& out = out_;
  out.clear();
  if (N < 2) return out;
  const double amin = *std::min_element(a.begin(), a.end());
  const double amax = *std::max_element(a.begin(), a.end());
  // Cells sized on the small-small range; each particle scans as many cells as its own largest
  // range needs. With a large size ratio this keeps the scan local instead of degenerating to
  // all pairs when the large-large range approaches a third of the box.
  const double edge = pair_cutoff(amin, amin, lub_max_gap);
  const int nx = cell_count(box.Lx, edge), ny = cell_count(box.Ly, edge), nz = cell_count(box.Lz, edge);
  const double wx = box.Lx / nx, wy = box.Ly / ny, wz = box.Lz / nz;
  const int ncell = nx * ny * nz;
  auto cell_of = [&](int cx, int cy, int cz) { return (cz * ny + cy) * nx + cx; };

  // Counting sort of particles into cells.
  std::vector<int>& cell = cell_;
  std::vector<int>& start = start_;
  std::vector<int>& members = members_;
  cell.resize(N);
  members.resize(N);
  start.assign(ncell + 1, 0);
  for (int p = 0; p < N; ++p) {
    const int cx = std::min(nx - 1, static_cast<int>(x[p].x() / wx));
    const int cy = std::min(ny - 1, static_cast<int>(x[p].y() / wy));
    const int cz = std::min(nz - 1, static_cast<int>(x[p].z() / wz));
    cell[p] = cell_of(cx, cy, cz);
    ++start[cell[p] + 1];
  }
  for (int c = 0; c < ncell; ++c) start[c + 1] += start[c];
  fill_.assign(start.begin(), start.end() - 1);
  for (int p = 0; p < N; ++p) members[fill_[cell[p]]++] = p;

  // A run of at most n consecutive cell indices visits distinct cells, so no duplicates arise.
  auto span = [](double lo, double hi, double w, int n, int* k0, int* k1) {
    *k0 = static_cast<int>(std::floor(lo / w));
    *k1 = std::min(static_cast<int>(std::floor(hi / w)), *k0 + n - 1);
  };
  std::vector<int>& found = found_;
  for (int i = 0; i < N; ++i) {
    const double reach = pair_cutoff(a[i], amax, lub_max_gap);
    found.clear();
    int z0, z1, y0, y1;
    span(x[i].z() - reach, x[i].z() + reach, wz, nz, &z0, &z1);
    // When the reach exceeds half the box in z, a layer may hold both images of a particle:
    // then scan the whole x row instead of the shifted window.
    const bool z_capped = static_cast<int>(std::floor((x[i].z() + reach) / wz)) > z1;
    span(x[i].y() - reach, x[i].y() + reach, wy, ny, &y0, &y1);
    for (int kz = z0; kz <= z1; ++kz) {
      // Across the z boundary the image layer is displaced by the Lees-Edwards shift.
      double xs = x[i].x();
      if (kz >= nz) xs -= box.shift;
      if (kz < 0) xs += box.shift;
      int x0 = 0, x1 = nx - 1;
      if (!z_capped) span(xs - reach, xs + reach, wx, nx, &x0, &x1);
      const int cz = wrap_index(kz, nz);
      for (int ky = y0; ky <= y1; ++ky) {
        const int cy = wrap_index(ky, ny);
        for (int kx = x0; kx <= x1; ++kx) {
          const int c = cell_of(wrap_index(kx, nx), cy, cz);
          for (int q = start[c]; q < start[c + 1]; ++q) {
            const int j = members[q];
            if (j <= i) continue;
            Vec3 r = x[j] - x[i];
            box.minimum_image(r);
            const double cut = pair_cutoff(a[i], a[j], lub_max_gap);
            if (r.squaredNorm() < cut * cut) found.push_back(j);
          }
        }
      }
    }
    std::sort(found.begin(), found.end());
    for (int j : found) out.push_back({i, j});
  }
  return out;
}

}  // namespace lfdem::detail
