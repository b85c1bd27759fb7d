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

namespace {

// One particle's GU stresslet from the two velocities with coefficients (X1, X2), (Y1, Y2),
// (Z1, Z2) multiplying the contributions of particle i and particle j respectively.
Mat3 gu_one(const Vec3& n, const Mat3& P, const Vec6& ui, const Vec6& uj, double X1, double X2,
            double Y1, double Y2, double Z1, double Z2) {
  const Vec3 Ui = ui.head<3>(), Uj = uj.head<3>();
  const Vec3 Wi = ui.tail<3>(), Wj = uj.tail<3>();
  const double nUi = n.dot(Ui), nUj = n.dot(Uj);
  Mat3 s = -(X1 * nUi + X2 * nUj) * P;
  s -= 2 * Y1 * (sym_outer(n, Ui) - nUi * P);
  s -= 2 * Y2 * (sym_outer(n, Uj) - nUj * P);
  s -= 2 * Z1 * sym_outer(n, Wi.cross(n));
  s -= 2 * Z2 * sym_outer(n, Wj.cross(n));
  return s;
}

}  // namespace

void gu_stresslets(const PairResistance& r, const Vec3& n, const Vec6& ui, const Vec6& uj,
                   bool use_YH, Mat3& si, Mat3& sj) {
  const Mat3 P = n * n.transpose();
  const double Z11 = use_YH ? r.YH11 : r.YM11;
  const double Z12 = use_YH ? r.YH12 : r.YM12;
  const double Z21 = use_YH ? r.YH21 : r.YM12;
  const double Z22 = use_YH ? r.YH22 : r.YM22;
  si = gu_one(n, P, ui, uj, r.XG11, r.XG12, r.YG11, r.YG12, Z11, Z12);
  sj = gu_one(n, P, ui, uj, r.XG21, r.XG22, r.YG21, r.YG22, Z21, Z22);
}

Mat3 me_stresslet(const PairResistance& r, const Vec3& n, const Mat3& E) {
  const Mat3 P = n * n.transpose();
  const Vec3 En = E * n;
  const double nEn = n.dot(En);
  const double xm = (r.XM11 + r.XM12) + (r.XM12 + r.XM22);
  const double ym = (r.YM11 + r.YM12) + (r.YM12 + r.YM22);
  return 1.5 * xm * nEn * P + 2 * ym * (sym_outer(n, En) - nEn * P);
}

}  // namespace lfdem::detail
