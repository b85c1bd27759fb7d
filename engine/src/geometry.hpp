// Periodic Lees-Edwards box, pair geometry and the O(N) cell-list pair search (spec §2).
// Lengths in a_s. Pure data and functions; no ownership beyond the vectors returned.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "thread_team.hpp"

namespace lfdem::detail {

using Vec3 = Eigen::Vector3d;

inline Eigen::Matrix3d cross_matrix(const Vec3& n) {  // [n]x v = n x v
  Eigen::Matrix3d m;
  m << 0, -n.z(), n.y(), n.z(), 0, -n.x(), -n.y(), n.x(), 0;
  return m;
}

struct Box {
  double Lx = 0, Ly = 0, Lz = 0;
  double shift = 0;  // Lees-Edwards offset delta_x, in [0, Lx)

  double volume() const { return Lx * Ly * Lz; }

  // Minimum image of r = x_j - x_i in place. Returns the pair flag m (-1, 0, +1) of spec §2.3:
  // the relative total velocity of j seen from i gains m * gamma_dot * Lz e_x.
  int minimum_image(Vec3& r) const {
    int m = 0;
    if (r.z() > 0.5 * Lz) {
      r.z() -= Lz;
      r.x() -= shift;
      m = -1;
    } else if (r.z() < -0.5 * Lz) {
      r.z() += Lz;
      r.x() += shift;
      m = 1;
    }
    r.x() -= Lx * std::floor(r.x() / Lx + 0.5);
    r.y() -= Ly * std::floor(r.y() / Ly + 0.5);
    return m;
  }

  // Wraps a position into the box. Returns +1 when the particle left through the top (its
  // stored x velocity must then lose gamma_dot Lz), -1 through the bottom, else 0.
  int wrap(Vec3& x) const {
    int crossed = 0;
    if (x.z() >= Lz) {
      x.z() -= Lz;
      x.x() -= shift;
      crossed = 1;
    } else if (x.z() < 0) {
      x.z() += Lz;
      x.x() += shift;
      crossed = -1;
    }
    x.x() -= Lx * std::floor(x.x() / Lx);
    x.y() -= Ly * std::floor(x.y() / Ly);
    // Guard against x == L after rounding.
    if (x.x() >= Lx) x.x() -= Lx;
    if (x.y() >= Ly) x.y() -= Ly;
    if (x.z() >= Lz) x.z() -= Lz;
    return crossed;
  }
};

// Range of a pair (spec §2.4): pairs live while r < cutoff.
inline double pair_cutoff(double ai, double aj, double lub_max_gap) {
  const double q = ai / aj;
  if (q > 0.5 && q < 2) return (2 + lub_max_gap) * (ai + aj) / 2;
  return ai + aj + lub_max_gap * std::min(ai, aj);
}

struct FoundPair {
  int i, j;  // i < j
};

// All pairs (i < j) with minimum-image distance below pair_cutoff, sorted by (i, j). The
// particles are split by radius (one class per distinct radius, up to kMaxClasses of them; one
// class for all beyond that), each class in a cell list of its own, whose edge is the shortest
// range of a pair with one of its members. A particle scans each class's cells within its range
// of that class's radius, so that a small particle does not scan the large particles' range for
// its small neighbours. Cells across z are searched at the Lees-Edwards-shifted x position. A
// PairSearch keeps its cell lists and result between calls, so a search in the step loop
// allocates only when the system outgrows them; not thread-safe. With a team, the scan runs in
// kParts fixed ranges of particles, joined in order (the same result).
class PairSearch {
 public:
  // The result stays valid until the next find().
  const std::vector<FoundPair>& find(const std::vector<Vec3>& x, const std::vector<double>& a,
                                     const Box& box, double lub_max_gap, ThreadTeam* team = nullptr);

  static constexpr int kMaxClasses = 4;
  static constexpr int kParts = 2;

 private:
  struct Grid {
    int nx = 1, ny = 1, nz = 1;
    double wx = 0, wy = 0, wz = 0;
    std::vector<int> start, members, fill;
  };
  std::vector<Grid> grids_;
  bool mixed_ = false;  // one class of many radii: ranges bounded from above
  std::vector<int> class_of_, cell_;
  std::vector<int> found_[kParts];
  std::vector<FoundPair> out_, part_out_[kParts];
};

// The same, with a search of its own (for tests and one-off callers).
std::vector<FoundPair> find_pairs(const std::vector<Vec3>& x, const std::vector<double>& a,
                                  const Box& box, double lub_max_gap);

}  // namespace lfdem::detail
