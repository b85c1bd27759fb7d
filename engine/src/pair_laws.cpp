#include "pair_laws.hpp"

namespace lfdem::detail {

PairBlocks resistance_blocks(const PairResistance& r, const Vec3& n) {
  const Mat3 P = n * n.transpose();
  const Mat3 Q = Mat3::Identity() - P;
  const Mat3 nx = cross_matrix(n);
  PairBlocks b;
  b.ii.block<3, 3>(0, 0) = r.XA11 * P + r.YA11 * Q;
  b.ii.block<3, 3>(0, 3) = r.YB11 * nx;
  b.ii.block<3, 3>(3, 0) = -r.YB11 * nx;
  b.ii.block<3, 3>(3, 3) = r.YC11 * Q;
  b.ij.block<3, 3>(0, 0) = r.XA12 * P + r.YA12 * Q;
  b.ij.block<3, 3>(0, 3) = r.YB21 * nx;
  b.ij.block<3, 3>(3, 0) = -r.YB12 * nx;
  b.ij.block<3, 3>(3, 3) = r.YC12 * Q;
  b.jj.block<3, 3>(0, 0) = r.XA22 * P + r.YA22 * Q;
  b.jj.block<3, 3>(0, 3) = r.YB22 * nx;
  b.jj.block<3, 3>(3, 0) = -r.YB22 * nx;
  b.jj.block<3, 3>(3, 3) = r.YC22 * Q;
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
