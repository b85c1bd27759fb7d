#include "pair_laws.hpp"

namespace lfdem::detail {

PairBlocks resistance_blocks(const PairResistance& r, const Vec3& n) {
  PairBlocks b;
  b.ii = pair_terms_ii(r, n).block();
  b.ij = pair_terms_ij(r, n).block();
  b.jj = pair_terms_jj(r, n).block();
  return b;
}

void rfe_forces(const PairResistance& r, const Vec3& n, const Mat3& E, Vec6& fi, Vec6& fj) {
  const Vec3 En = E * n;
  const double nEn = n.dot(En);
  const double gi = r.XG11 + r.XG21, yi = r.YG11 + r.YG21;
  const double gj = r.XG12 + r.XG22, yj = r.YG12 + r.YG22;
  fi.head<3>() = (gi - 2 * yi) * nEn * n + 2 * yi * En;
  fj.head<3>() = (gj - 2 * yj) * nEn * n + 2 * yj * En;
  const Vec3 Enxn = En.cross(n);
  fi.tail<3>() = -2 * (r.YH11 + r.YH21) * Enxn;
  fj.tail<3>() = -2 * (r.YH12 + r.YH22) * Enxn;
}

}  // namespace lfdem::detail
