// Each pair law against its analytic limit (spec §3-§5, §13).
#include <gtest/gtest.h>

#include <cmath>

#include "lubrication.hpp"
#include "pair_laws.hpp"

using namespace lfdem::detail;

namespace {

const double kRatios[] = {1.0, 1.4, 3.0, 4.0, 0.25};

TEST(Lubrication, SqueezeTermIsReynoldsDrag) {
  // X^A_11 with L = 1/xi equals (a_i a_j/(a_i+a_j))^2 / h, h the dimensional gap.
  for (double lam : kRatios) {
    const double ai = 1.3, aj = 1.3 * lam, xi = 1e-3;
    const PairResistance r = lubrication_resistance(ai, aj, {1 / xi, std::log(1 / xi)}, true);
    const double h = xi * (ai + aj) / 2;
    const double reynolds = std::pow(ai * aj / (ai + aj), 2) / h;
    EXPECT_NEAR(r.XA11, reynolds, 1e-12 * reynolds) << "lambda " << lam;
    EXPECT_DOUBLE_EQ(r.XA12, -r.XA11);
    EXPECT_NEAR(r.XA22, r.XA11, 1e-12 * r.XA11);
  }
}

TEST(Lubrication, SwappingSpheresGivesTheSymmetriesOfJeffreyOnishi) {
  for (double lam : kRatios) {
    const double ai = 1.0, aj = lam;
    const GapFactors g{37.0, std::log(37.0)};
    const PairResistance f = lubrication_resistance(ai, aj, g, true);
    const PairResistance b = lubrication_resistance(aj, ai, g, true);
    // A, C, M: X_22(lambda) = X_11(1/lambda); 21 = 12.
    EXPECT_NEAR(f.XA22, b.XA11, 1e-12);
    EXPECT_NEAR(f.YA22, b.YA11, 1e-12);
    EXPECT_NEAR(f.YC22, b.YC11, 1e-12);
    EXPECT_NEAR(f.YC12, b.YC12, 1e-12);
    EXPECT_NEAR(f.XM22, b.XM11, 1e-12);
    EXPECT_NEAR(f.YM22, b.YM11, 1e-12);
    EXPECT_NEAR(f.XM12, b.XM12, 1e-12 * std::abs(f.XM12) + 1e-14);
    // B, G: Y_21(lambda) = -Y_12(1/lambda), Y_22(lambda) = -Y_11(1/lambda).
    EXPECT_NEAR(f.YB21, -b.YB12, 1e-12);
    EXPECT_NEAR(f.YB22, -b.YB11, 1e-12);
    EXPECT_NEAR(f.XG21, -b.XG12, 1e-12);
    EXPECT_NEAR(f.XG22, -b.XG11, 1e-12);
    EXPECT_NEAR(f.YG21, -b.YG12, 1e-12);
    // H: Y_21(lambda) = +Y_12(1/lambda).
    EXPECT_NEAR(f.YH21, b.YH12, 1e-12);
    EXPECT_NEAR(f.YH22, b.YH11, 1e-12);
  }
}

TEST(Lubrication, EqualSpheresMatchTheClosedForms) {
  const GapFactors g{100.0, std::log(100.0)};
  const PairResistance r = lubrication_resistance(1, 1, g, true);
  EXPECT_NEAR(r.XA11, g.L / 4, 1e-12);
  EXPECT_NEAR(r.XG11, g.L / 4, 1e-12);
  EXPECT_NEAR(r.XM11, g.L / 6, 1e-12);
  EXPECT_NEAR(r.XM12, g.L / 6, 1e-12);
  // Spec §8: for a = 1, Y^H_11 = ell/30, Y^H_12 = 2 ell/15, Y^M_11 = 2 ell/15, Y^M_12 = ell/30,
  // so the sums coincide while the separate coefficients are swapped.
  EXPECT_NEAR(r.YH11, g.ell / 30, 1e-12);
  EXPECT_NEAR(r.YH12, 2 * g.ell / 15, 1e-12);
  EXPECT_NEAR(r.YM11, 2 * g.ell / 15, 1e-12);
  EXPECT_NEAR(r.YM12, g.ell / 30, 1e-12);
}

TEST(Lubrication, GapFactorsAreRegularised) {
  const GapFactors at_contact = lubrication_gap_factors(0.0, 1e-3);
  EXPECT_NEAR(at_contact.L, 1000, 1e-9);
  EXPECT_NEAR(at_contact.ell, std::log(1000.0), 1e-12);
  EXPECT_EQ(lubrication_gap_factors(2.0, 1e-3).ell, 0.0);  // L < 1: no log term
}

TEST(Lubrication, SqueezeOnlyModelDropsTheTangentialFunctions) {
  const PairResistance r = lubrication_resistance(1, 3, {50, std::log(50.0)}, false);
  EXPECT_GT(r.XA11, 0);
  EXPECT_EQ(r.YA11, 0);
  EXPECT_EQ(r.YB11, 0);
  EXPECT_EQ(r.YC12, 0);
  EXPECT_EQ(r.YG11, 0);
  EXPECT_EQ(r.YH11, 0);
  EXPECT_EQ(r.YM11, 0);
}

TEST(Dashpot, EqualUnitSpheresGiveKnTauN) {
  const double kn = 2000, tau = 1e-3;
  const PairResistance r = dashpot_resistance(1, 1, 4 * kn * tau, std::log(1e3));
  EXPECT_NEAR(r.XA11, kn * tau, 1e-12);
  EXPECT_EQ(r.XG11, 0);
  EXPECT_EQ(r.XM11, 0);
}

Vec3 unit(double x, double y, double z) { return Vec3(x, y, z).normalized(); }

TEST(PairBlocks, RigidRotationGivesNoPairForce) {
  // Lubrication (at contact, with eps) and dashpot blocks both resist only relative motion.
  for (double lam : kRatios) {
    const double ai = 1.0, aj = lam;
    const Vec3 n = unit(0.3, -0.5, 0.8);
    const Vec3 xi = Vec3(0.1, 0.2, -0.3), xj = xi + (ai + aj) * n;
    const Vec3 W(0.7, -1.1, 0.4);
    Vec6 ui, uj;
    ui << W.cross(xi), W;
    uj << W.cross(xj), W;
    for (const PairResistance& r :
         {lubrication_resistance(ai, aj, lubrication_gap_factors(0, 1e-3), true),
          dashpot_resistance(ai, aj, 8.0, std::log(1e3))}) {
      const PairBlocks b = resistance_blocks(r, n);
      const Vec6 fi = b.ii * ui + b.ij * uj;
      const Vec6 fj = b.ij.transpose() * ui + b.jj * uj;
      EXPECT_LT(fi.head<3>().norm(), 1e-9) << "lambda " << lam;
      EXPECT_LT(fj.head<3>().norm(), 1e-9) << "lambda " << lam;
    }
  }
}

TEST(PairBlocks, ActionEqualsReaction) {
  for (double lam : kRatios) {
    const PairResistance r = lubrication_resistance(1, lam, {20, std::log(20.0)}, true);
    const Vec3 n = unit(-0.2, 0.9, 0.4);
    const PairBlocks b = resistance_blocks(r, n);
    Vec6 ui, uj;
    ui << 0.3, -1.2, 0.5, 0.8, 0.1, -0.6;
    uj << -0.7, 0.4, 1.5, -0.3, 0.9, 0.2;
    const Vec6 fi = b.ii * ui + b.ij * uj;
    const Vec6 fj = b.ij.transpose() * ui + b.jj * uj;
    EXPECT_LT((fi.head<3>() + fj.head<3>()).norm(), 1e-12 * fi.head<3>().norm());
    Mat3 E;
    E << 0.1, 0.3, 0.5, 0.3, -0.4, 0.2, 0.5, 0.2, 0.3;
    Vec6 ei, ej;
    rfe_forces(r, n, E, ei, ej);
    EXPECT_LT((ei.head<3>() + ej.head<3>()).norm(), 1e-12 * ei.head<3>().norm());
  }
}

TEST(PairBlocks, FreePairInStrainingFlowStopsApproaching) {
  // Spec §13.1: without drag, at contact, U' = R_FU^-1 R_FE:E cancels the normal approach
  // velocity of the affine flow, for any size ratio.
  for (double lam : kRatios) {
    const double ai = 1.0, aj = lam;
    const Vec3 n = unit(0.6, 0.1, -0.8);
    const Mat3 E = (Mat3() << 0, 0, 0.5, 0, 0, 0, 0.5, 0, 0).finished();
    const PairResistance r = lubrication_resistance(ai, aj, lubrication_gap_factors(0, 1e-3), true);
    const PairBlocks b = resistance_blocks(r, n);
    Eigen::Matrix<double, 12, 12> R;
    R << b.ii, b.ij, b.ij.transpose(), b.jj;
    R += 1e-10 * Eigen::Matrix<double, 12, 12>::Identity();
    Vec6 fi, fj;
    rfe_forces(r, n, E, fi, fj);
    Eigen::Matrix<double, 12, 1> f;
    f << fi, fj;
    const Eigen::Matrix<double, 12, 1> u = R.ldlt().solve(f);
    const Vec3 affine = E * ((ai + aj) * n);
    const double approach = (u.segment<3>(6) - u.head<3>() + affine).dot(n);
    EXPECT_NEAR(approach, 0, 1e-6) << "lambda " << lam;
    if (lam == 1.0) {
      // The singular normal stresslets cancel: -X^G.U' + X^M:E has no n n component.
      Mat3 si, sj;
      gu_stresslets(r, n, u.head<6>(), u.tail<6>(), false, si, sj);
      const Mat3 total = si + sj + me_stresslet(r, n, E);
      EXPECT_NEAR(n.dot(total * n), 0, 1e-6 * r.XM11);
    }
  }
}

TEST(StressLaws, TheShearProjectionIsTheWholeTensorsShearComponent) {
  // Stress control's rate reads only sym(S)_xz of each sum (ShearComponent); it must be the
  // element of the whole tensor, for every velocity component and orientation.
  const Mat3 E = (Mat3() << 0, 0, 0.5, 0, 0, 0, 0.5, 0, 0).finished();
  for (double lam : kRatios) {
    for (const Vec3& n : {unit(0.6, 0.1, -0.8), unit(-0.2, 0.9, 0.4), unit(0, 0, 1)}) {
      const PairResistance r = lubrication_resistance(1.0, lam, lubrication_gap_factors(0.02, 1e-3), true);
      for (int k = 0; k < 12; ++k) {
        Vec6 ui = Vec6::Zero(), uj = Vec6::Zero();
        (k < 6 ? ui : uj)(k % 6) = 1.0 + 0.1 * k;
        for (bool yh : {false, true}) {
          Mat3 si, sj;
          double shi, shj;
          gu_stresslets(r, n, ui, uj, yh, si, sj);
          gu_stresslets<ShearComponent>(r, n, ui, uj, yh, shi, shj);
          const double scale = si.norm() + sj.norm() + 1e-300;
          EXPECT_NEAR(shi, 0.5 * (si(0, 2) + si(2, 0)), 1e-14 * scale) << "lambda " << lam << " k " << k;
          EXPECT_NEAR(shj, 0.5 * (sj(0, 2) + sj(2, 0)), 1e-14 * scale) << "lambda " << lam << " k " << k;
        }
      }
      const Mat3 me = me_stresslet(r, n, E);
      EXPECT_NEAR(me_stresslet<ShearComponent>(r, n, E), 0.5 * (me(0, 2) + me(2, 0)), 1e-14 * me.norm());
      const Vec3 f(0.3, -1.2, 0.7);
      EXPECT_NEAR(ShearComponent::outer(n, f), sym_outer(n, f)(0, 2), 1e-15);
    }
  }
}

TEST(Repulsion, ExponentialWithTheContactCap) {
  const Vec3 n = unit(1, 2, 3);
  const double F = 1.0, debye = 0.05, ai = 1, aj = 3;
  const double amp = ai * aj / (ai + aj);
  EXPECT_NEAR(repulsion_on_i(F, debye, ai, aj, 0.0, n).dot(n), -amp, 1e-15);
  EXPECT_NEAR(repulsion_on_i(F, debye, ai, aj, -0.01, n).dot(n), -amp, 1e-15);  // capped
  EXPECT_NEAR(repulsion_on_i(F, debye, ai, aj, debye, n).dot(n), -amp * std::exp(-1.0), 1e-15);
  const double ratio = repulsion_on_i(F, debye, ai, aj, 0.3, n).norm() /
                       repulsion_on_i(F, debye, ai, aj, 0.2, n).norm();
  EXPECT_NEAR(ratio, std::exp(-0.1 / debye), 1e-12);
  EXPECT_NEAR(repulsion_on_i(F, debye, 1, 1, 0, n).norm(), 0.5, 1e-15);  // small-small peak F/2
}

TEST(Contact, NormalSpringIsLinearInTheOverlap) {
  const Vec3 n = unit(0, 0, 1);
  const double kn = 2000, abar = 2.0;
  const Vec3 f = normal_spring_on_i(kn, abar, -0.01, n);
  // k_n abar^2 xi = -k_n abar delta with delta = -xi abar the dimensional overlap.
  EXPECT_NEAR(f.z(), -kn * abar * (0.01 * abar), 1e-12);
  EXPECT_NEAR(normal_spring_on_i(kn, abar, -0.02, n).z(), 2 * f.z(), 1e-12);
}

TEST(Contact, CoulombCapsTheTangentialForce) {
  const Vec3 n = unit(0, 0, 1);
  const double kn = 1000, kt = 500, mu = 1, xi = -0.01, ai = 1, aj = 1;
  const double fn = -kn * 1 * xi;  // abar = 1
  Vec3 small(1e-3 * fn / kt, 0, 0.3);  // normal part is projected away
  EXPECT_FALSE(coulomb_limit(small, n, xi, kn, kt, mu, ai, aj));
  EXPECT_NEAR(small.z(), 0, 1e-15);
  Vec3 big(10 * fn / kt, 5 * fn / kt, 0);
  EXPECT_TRUE(coulomb_limit(big, n, xi, kn, kt, mu, ai, aj));
  EXPECT_NEAR(kt * big.norm(), mu * fn, 1e-9);
  EXPECT_NEAR(big.y() / big.x(), 0.5, 1e-12);  // direction kept
  Vec3 frictionless(1, 1, 0);
  EXPECT_TRUE(coulomb_limit(frictionless, n, xi, kn, kt, 0.0, ai, aj));
  EXPECT_EQ(frictionless.norm(), 0);
}

}  // namespace
