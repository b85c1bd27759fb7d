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
                                               double lub_max_gap, ThreadTeam* team) {
  const int N = static_cast<int>(x.size());
  std::vector<FoundPair>& out = out_;
  out.clear();
  if (N < 2) return out;

  // Classes by radius.
  std::vector<double> radii;
  for (int p = 0; p < N && static_cast<int>(radii.size()) <= kMaxClasses; ++p)
    if (std::find(radii.begin(), radii.end(), a[p]) == radii.end()) radii.push_back(a[p]);
  mixed_ = static_cast<int>(radii.size()) > kMaxClasses;
  const double amin = *std::min_element(a.begin(), a.end());
  const double amax = *std::max_element(a.begin(), a.end());
  if (mixed_) radii.assign(1, amax);
  std::sort(radii.begin(), radii.end());
  const int nclass = static_cast<int>(radii.size());
  class_of_.resize(N);
  for (int p = 0; p < N; ++p)
    class_of_[p] = mixed_ ? 0 : static_cast<int>(std::lower_bound(radii.begin(), radii.end(), a[p]) - radii.begin());
  // Range of a pair of radius ai with a member of class c. Within a mixed class the range is
  // bounded by (2 + g)(ai + amax) / 2, which pair_cutoff never exceeds (its second form,
  // ai + aj + g min(ai, aj), is at most the first) and which grows with aj.
  auto reach = [&](double ai, int c) {
    return mixed_ ? (2 + lub_max_gap) * (ai + amax) / 2 : pair_cutoff(ai, radii[c], lub_max_gap);
  };

  grids_.resize(nclass);
  for (int c = 0; c < nclass; ++c) {
    Grid& G = grids_[c];
    // The edge is the shortest range into the class (small-small for a mixed one, as the cells
    // then serve every pair).
    double edge = mixed_ ? pair_cutoff(amin, amin, lub_max_gap) : reach(radii[0], c);
    if (!mixed_)
      for (int d = 1; d < nclass; ++d) edge = std::min(edge, reach(radii[d], c));
    G.nx = cell_count(box.Lx, edge);
    G.ny = cell_count(box.Ly, edge);
    G.nz = cell_count(box.Lz, edge);
    G.wx = box.Lx / G.nx;
    G.wy = box.Ly / G.ny;
    G.wz = box.Lz / G.nz;
    G.start.assign(static_cast<size_t>(G.nx) * G.ny * G.nz + 1, 0);
  }

  // Counting sort of each class's particles into its cells.
  auto cell_of = [](const Grid& G, int cx, int cy, int cz) { return (cz * G.ny + cy) * G.nx + cx; };
  cell_.resize(N);
  for (int p = 0; p < N; ++p) {
    Grid& G = grids_[class_of_[p]];
    const int cx = std::min(G.nx - 1, static_cast<int>(x[p].x() / G.wx));
    const int cy = std::min(G.ny - 1, static_cast<int>(x[p].y() / G.wy));
    const int cz = std::min(G.nz - 1, static_cast<int>(x[p].z() / G.wz));
    cell_[p] = cell_of(G, cx, cy, cz);
    ++G.start[cell_[p] + 1];
  }
  for (Grid& G : grids_) {
    const int ncell = static_cast<int>(G.start.size()) - 1;
    for (int c = 0; c < ncell; ++c) G.start[c + 1] += G.start[c];
    G.members.resize(G.start[ncell]);
    G.fill.assign(G.start.begin(), G.start.end() - 1);
  }
  for (int p = 0; p < N; ++p) {
    Grid& G = grids_[class_of_[p]];
    G.members[G.fill[cell_[p]]++] = p;
  }

  // A run of at most n consecutive cell indices visits distinct cells, so no duplicates arise.
  auto span = [](double lo, double hi, double w, int n, int* k0, int* k1) {
    *k0 = static_cast<int>(std::floor(lo / w));
    *k1 = std::min(static_cast<int>(std::floor(hi / w)), *k0 + n - 1);
  };
  // The particles' scans, in kParts ranges of i, each into a list of its own.
  auto scan = [&](int part) {
    std::vector<int>& found = found_[part];
    std::vector<FoundPair>& list = part_out_[part];
    list.clear();
    const int i0 = static_cast<int>(static_cast<long>(N) * part / kParts);
    const int i1 = static_cast<int>(static_cast<long>(N) * (part + 1) / kParts);
    for (int i = i0; i < i1; ++i) {
      found.clear();
      for (int c = 0; c < nclass; ++c) {
        const Grid& G = grids_[c];
        const double r_i = reach(a[i], c);
        int z0, z1, y0, y1;
        span(x[i].z() - r_i, x[i].z() + r_i, G.wz, G.nz, &z0, &z1);
        // When the reach exceeds half the box in z, a layer may hold both images of a particle:
        // then scan the whole x row instead of the shifted window.
        const bool z_capped = static_cast<int>(std::floor((x[i].z() + r_i) / G.wz)) > z1;
        span(x[i].y() - r_i, x[i].y() + r_i, G.wy, G.ny, &y0, &y1);
        for (int kz = z0; kz <= z1; ++kz) {
          // Across the z boundary the image layer is displaced by the Lees-Edwards shift.
          double xs = x[i].x();
          if (kz >= G.nz) xs -= box.shift;
          if (kz < 0) xs += box.shift;
          int x0 = 0, x1 = G.nx - 1;
          if (!z_capped) span(xs - r_i, xs + r_i, G.wx, G.nx, &x0, &x1);
          const int cz = wrap_index(kz, G.nz);
          for (int ky = y0; ky <= y1; ++ky) {
            const int cy = wrap_index(ky, G.ny);
            for (int kx = x0; kx <= x1; ++kx) {
              const int cell = cell_of(G, wrap_index(kx, G.nx), cy, cz);
              for (int q = G.start[cell]; q < G.start[cell + 1]; ++q) {
                const int j = G.members[q];
                if (j <= i) continue;
                Vec3 r = x[j] - x[i];
                box.minimum_image(r);
                const double cut = pair_cutoff(a[i], a[j], lub_max_gap);
                if (r.squaredNorm() < cut * cut) found.push_back(j);
              }
            }
          }
        }
      }
      std::sort(found.begin(), found.end());
      for (int j : found) list.push_back({i, j});
    }
  };
  run_tasks(team, kParts, scan);
  for (const auto& list : part_out_) out.insert(out.end(), list.begin(), list.end());
  return out;
}

}  // namespace lfdem::detail
