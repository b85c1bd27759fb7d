// Leading-order resistance functions of a sphere pair (spec §3.2), in units with 6 pi eta0 = 1.
// Pure functions of the radii and the two gap factors: L (squeeze, X-functions) and ell
// (shear, Y-functions). The same structure, with L -> beta_n and ell -> beta_t, gives the
// contact dashpot (spec §4.6).
#pragma once

namespace lfdem::detail {

// Index convention: 11 = (i,i), 12 = (i,j), 21 = (j,i), 22 = (j,j); lambda = a_j/a_i.
struct PairResistance {
  // R_FU: force/torque from velocity/spin.
  double XA11 = 0, XA12 = 0, XA22 = 0;
  double YA11 = 0, YA12 = 0, YA22 = 0;
  double YB11 = 0, YB12 = 0, YB21 = 0, YB22 = 0;
  double YC11 = 0, YC12 = 0, YC22 = 0;
  // R_FE and the stresslet (lubrication only; zero for the dashpot).
  double XG11 = 0, XG12 = 0, XG21 = 0, XG22 = 0;
  double YG11 = 0, YG12 = 0, YG21 = 0, YG22 = 0;
  double YH11 = 0, YH12 = 0, YH21 = 0, YH22 = 0;
  double XM11 = 0, XM12 = 0, XM22 = 0;
  double YM11 = 0, YM12 = 0, YM22 = 0;
};

// Regularised gap factors of spec §3.1: L = 1/(xi + eps), ell = ln L if L > 1 else 0.
struct GapFactors {
  double L = 0;
  double ell = 0;
};
GapFactors lubrication_gap_factors(double xi, double eps);

// Lubrication resistance of the pair. With tangential = false (squeeze only) the Y functions
// are zero.
PairResistance lubrication_resistance(double ai, double aj, GapFactors g, bool tangential);

// Dashpot resistance: A/B/C structure with L -> beta_n and ell -> beta_t, no G, H, M.
PairResistance dashpot_resistance(double ai, double aj, double beta_n, double beta_t);

}  // namespace lfdem::detail
