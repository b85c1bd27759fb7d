// Pair interaction laws as pure functions of geometry, radii and parameters (spec §3.3, §4, §5,
// §8). Internal units: 6 pi eta0 = 1, lengths a_s, forces F_R*. n points from i to j.
#pragma once

#include <Eigen/Dense>

#include "lubrication.hpp"
#include "sym_matrix.hpp"

namespace lfdem::detail {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

inline Mat3 sym_outer(const Vec3& a, const Vec3& b) {  // sym(ab)
  return 0.5 * (a * b.transpose() + b * a.transpose());
}

// The three 6x6 blocks a pair adds to R_FU (rows F;T, columns U;Omega): (i,i), (i,j), (j,j).
// The (j,i) block is the transpose of (i,j).
struct PairBlocks {
  Mat6 ii, ij, jj;
};
PairBlocks resistance_blocks(const PairResistance& r, const Vec3& n);
// The coefficients of each of those blocks, in the matrix's compact form (the (i,j) block's are
// what the split product reads).
inline SymBlockMatrix::PairTerms pair_terms_ii(const PairResistance& r, const Vec3& n) {
  return {r.XA11, r.YA11, r.YB11, r.YB11, r.YC11, {n.x(), n.y(), n.z()}};
}
inline SymBlockMatrix::PairTerms pair_terms_ij(const PairResistance& r, const Vec3& n) {
  return {r.XA12, r.YA12, r.YB12, r.YB21, r.YC12, {n.x(), n.y(), n.z()}};
}
inline SymBlockMatrix::PairTerms pair_terms_jj(const PairResistance& r, const Vec3& n) {
  return {r.XA22, r.YA22, r.YB22, r.YB22, r.YC22, {n.x(), n.y(), n.z()}};
}

// R_FE:E for a lubricated pair: forces and torques on i and j (stacked F;T).
void rfe_forces(const PairResistance& r, const Vec3& n, const Mat3& E, Vec6& fi, Vec6& fj);

// What the stress laws below produce of a symmetric tensor: the whole tensor (WholeTensor), or
// only its shear component sym(S)_xz (ShearComponent), the one number stress control's rate
// needs from each sum. The laws are written once, in terms of outer(a, b) = sym(a b^T); with the
// shear projection they evaluate the (0, 2) element of the same formula (equal to rounding),
// at a ninth of the arithmetic.
struct WholeTensor {
  using Type = Mat3;
  static Mat3 zero() { return Mat3::Zero(); }
  static Mat3 outer(const Vec3& a, const Vec3& b) { return sym_outer(a, b); }
};
struct ShearComponent {
  using Type = double;
  static double zero() { return 0; }
  static double outer(const Vec3& a, const Vec3& b) { return 0.5 * (a.x() * b.z() + b.x() * a.z()); }
  static double of(const Mat3& m) { return 0.5 * (m(0, 2) + m(2, 0)); }
};

namespace laws {
// One particle's GU stresslet from the two velocities with coefficients (X1, X2), (Y1, Y2),
// (Z1, Z2) multiplying the contributions of particle i and particle j respectively.
template <class T>
typename T::Type gu_one(const Vec3& n, const typename T::Type& P, const Vec6& ui, const Vec6& uj,
                        double X1, double X2, double Y1, double Y2, double Z1, double Z2) {
  const Vec3 Ui = ui.head<3>(), Uj = uj.head<3>();
  const Vec3 Wi = ui.tail<3>(), Wj = uj.tail<3>();
  const double nUi = n.dot(Ui), nUj = n.dot(Uj);
  typename T::Type s = -(X1 * nUi + X2 * nUj) * P;
  s -= 2 * Y1 * (T::outer(n, Ui) - nUi * P);
  s -= 2 * Y2 * (T::outer(n, Uj) - nUj * P);
  s -= 2 * Z1 * T::outer(n, Wi.cross(n));
  s -= 2 * Z2 * T::outer(n, Wj.cross(n));
  return s;
}
}  // namespace laws

// -G.U' - H.Omega' stresslets of i and j (spec §8). ui/uj are (U';Omega') of i and j.
// use_YH selects Y^H for the Omega' term instead of the reference's Y^M.
template <class T = WholeTensor>
void gu_stresslets(const PairResistance& r, const Vec3& n, const Vec6& ui, const Vec6& uj,
                   bool use_YH, typename T::Type& si, typename T::Type& sj) {
  const typename T::Type P = T::outer(n, n);
  const double Z11 = use_YH ? r.YH11 : r.YM11;
  const double Z12 = use_YH ? r.YH12 : r.YM12;
  const double Z21 = use_YH ? r.YH21 : r.YM12;
  const double Z22 = use_YH ? r.YH22 : r.YM22;
  si = laws::gu_one<T>(n, P, ui, uj, r.XG11, r.XG12, r.YG11, r.YG12, Z11, Z12);
  sj = laws::gu_one<T>(n, P, ui, uj, r.XG21, r.XG22, r.YG21, r.YG22, Z21, Z22);
}

// M:E stresslet of the pair (i and j summed), trace terms omitted as in the reference.
template <class T = WholeTensor>
typename T::Type me_stresslet(const PairResistance& r, const Vec3& n, const Mat3& E) {
  const typename T::Type P = T::outer(n, n);
  const Vec3 En = E * n;
  const double nEn = n.dot(En);
  const double xm = (r.XM11 + r.XM12) + (r.XM12 + r.XM22);
  const double ym = (r.YM11 + r.YM12) + (r.YM12 + r.YM22);
  return 1.5 * xm * nEn * P + 2 * ym * (T::outer(n, En) - nEn * P);
}

// Contact normal spring on i: k_n abar^2 xi n (xi <= 0 pushes i away from j).
inline Vec3 normal_spring_on_i(double kn, double abar, double xi, const Vec3& n) {
  return kn * abar * abar * xi * n;
}

// Coulomb friction on the tangential stretch (spec §4.3-4.4): projects the stretch onto the
// tangent plane of n, then caps |F_t| = k_t abar |stretch| at mu f_n, f_n = -k_n abar^2 xi (the
// spring load only). Returns true when the contact slides. With mu = 0 the stretch is zeroed.
inline bool coulomb_limit(Vec3& stretch, const Vec3& n, double xi, double kn, double kt, double mu,
                          double ai, double aj) {
  stretch -= stretch.dot(n) * n;
  if (mu <= 0) {
    stretch.setZero();
    return true;
  }
  const double abar = 0.5 * (ai + aj);
  const double fn = -kn * abar * abar * xi;
  const double ft = kt * abar * stretch.norm();
  const double limit = mu * fn;
  if (ft > limit) {
    stretch *= ft > 0 ? limit / ft : 0.0;
    return true;
  }
  return false;
}

// Double-layer repulsion on i (spec §5): -F (a_i a_j/(a_i+a_j)) exp(-h/lambda) n for h > 0,
// capped at the contact value for h <= 0. h is the dimensional gap r - a_i - a_j.
inline Vec3 repulsion_on_i(double amplitude, double debye, double ai, double aj, double h,
                           const Vec3& n) {
  const double f = amplitude * (ai * aj / (ai + aj)) * (h > 0 ? std::exp(-h / debye) : 1.0);
  return -f * n;
}

}  // namespace lfdem::detail
