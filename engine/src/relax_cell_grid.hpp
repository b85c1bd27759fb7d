// Candidate-pair search for the configuration tools (generator relaxation, overlap check).
//
// Private to the engine. The simulation has its own neighbour search tied to its pair objects;
// this one only needs "every pair that might be closer than reach", found in O(N), with the
// Lees-Edwards shift honoured across z. A RelaxCellGrid owns its bins and is not thread-safe.
#pragma once

#include <array>
#include <cmath>
#include <vector>

namespace lfdem::detail {

using Vec3 = std::array<double, 3>;

// Minimum-image separation x_j - x_i for a box with Lees-Edwards shift (spec §2.3).
inline Vec3 min_image(const Vec3& xi, const Vec3& xj, const Vec3& box, double shift) {
  Vec3 d{xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]};
  if (d[2] > box[2] / 2) {
    d[2] -= box[2];
    d[0] -= shift;
  } else if (d[2] < -box[2] / 2) {
    d[2] += box[2];
    d[0] += shift;
  }
  for (int k = 0; k < 2; ++k) d[k] -= box[k] * std::round(d[k] / box[k]);
  return d;
}

class RelaxCellGrid {
 public:
  // Bins positions (each in [0, L)) into cells whose edge is at least reach.
  void build(const std::vector<Vec3>& positions, const Vec3& box, double shift, double reach);

  // Calls f(i, j) exactly once for every unordered pair i < j whose minimum-image distance may
  // be below reach (a superset: callers test the distance themselves).
  template <class F>
  void for_each_candidate(F&& f) const;

  // Cells in the grid: at most 8 per particle + 64, whatever the box and reach.
  long cell_count() const { return static_cast<long>(n_[0]) * n_[1] * n_[2]; }

 private:
  int cell_of(int axis, double x) const;
  // Cells to visit along one axis around cell c; all cells when c < 0 or when there are fewer
  // than three, so that no cell is visited twice.
  void axis_range(int axis, int c, std::vector<int>& out) const;

  const std::vector<Vec3>* positions_ = nullptr;
  Vec3 box_{0, 0, 0};
  double shift_ = 0;
  std::array<int, 3> n_{1, 1, 1};
  std::vector<int> cell_start_;  // CSR layout: particles of cell c are order_[start[c]..start[c+1])
  std::vector<int> order_;
};

template <class F>
void RelaxCellGrid::for_each_candidate(F&& f) const {
  const std::vector<Vec3>& pos = *positions_;
  const int np = static_cast<int>(pos.size());
  std::vector<int> xs, ys, zs;
  zs.reserve(n_[2]);
  for (int i = 0; i < np; ++i) {
    const int cz = cell_of(2, pos[i][2]);
    axis_range(1, cell_of(1, pos[i][1]), ys);
    axis_range(2, cz, zs);
    for (int z : zs) {
      // A neighbour cell reached through the top or bottom face holds particles whose image is
      // displaced by the shift in x, so its x window is centred on x_i -/+ shift.
      double xc = pos[i][0];
      if (n_[2] >= 3) {
        if (cz == n_[2] - 1 && z == 0) xc -= shift_;
        if (cz == 0 && z == n_[2] - 1) xc += shift_;
        xc -= box_[0] * std::floor(xc / box_[0]);
        axis_range(0, cell_of(0, xc), xs);
      } else {
        // With one or two z layers a cell is both a direct and a wrapped neighbour: scan all x.
        axis_range(0, -1, xs);
      }
      for (int y : ys) {
        for (int x : xs) {
          const int c = (z * n_[1] + y) * n_[0] + x;
          for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
            const int j = order_[k];
            if (j > i) f(i, j);
          }
        }
      }
    }
  }
}

}  // namespace lfdem::detail
