#include "lubrication.hpp"

#include <cmath>

namespace lfdem::detail {
namespace {

// The lambda-functions of spec §3.2, lambda = a_j/a_i.
double cube1p(double l) { return (1 + l) * (1 + l) * (1 + l); }
double gXA(double l) { return 2 * l * l / cube1p(l); }
double gYA(double l) { return (4.0 / 15.0) * l * (2 + l + 2 * l * l) / cube1p(l); }
double gYB(double l) { return -0.2 * l * (4 + l) / ((1 + l) * (1 + l)); }
double gYC(double l) { return 0.4 * l / (1 + l); }
double hYC(double l) { return 0.8 * l * l / ((1 + l) * cube1p(l)); }
double gXG(double l) { return 3 * l * l / cube1p(l); }
double gYG(double l) { return 0.1 * l * (4 - l + 7 * l * l) / cube1p(l); }
double gYH(double l) { return 0.1 * l * (2 - l) / ((1 + l) * (1 + l)); }
double hYH(double l) { return 0.05 * l * l * (1 + 7 * l) / ((1 + l) * (1 + l)); }
double gXM(double l) { return 1.2 * l * l / cube1p(l); }
double hXM(double l) { return 1.2 * l * l * l / cube1p(l); }
double gYM(double l) { return 0.24 * l * (1 - l + 4 * l * l) / cube1p(l); }
double hYM(double l) { return 0.06 * l * l * (7 - 10 * l + 7 * l * l) / cube1p(l); }

// Fills the R_FU part (A, B, C) for squeeze factor X and shear factor Y.
void fill_abc(PairResistance& r, double ai, double aj, double X, double Y) {
  const double l = aj / ai, il = ai / aj;
  r.XA11 = ai * gXA(l) * X;
  r.XA12 = -r.XA11;
  r.XA22 = aj * gXA(il) * X;
  r.YA11 = ai * gYA(l) * Y;
  r.YA12 = -r.YA11;
  r.YA22 = aj * gYA(il) * Y;
  r.YB11 = (2.0 / 3.0) * ai * ai * gYB(l) * Y;
  r.YB12 = -r.YB11;
  r.YB21 = (2.0 / 3.0) * aj * aj * gYB(il) * Y;
  r.YB22 = -r.YB21;
  r.YC11 = (4.0 / 3.0) * ai * ai * ai * gYC(l) * Y;
  const double s = ai + aj;
  r.YC12 = (s * s * s / 6.0) * hYC(l) * Y;
  r.YC22 = (4.0 / 3.0) * aj * aj * aj * gYC(il) * Y;
}

}  // namespace

GapFactors lubrication_gap_factors(double xi, double eps) {
  GapFactors g;
  g.L = 1.0 / (xi + eps);
  g.ell = g.L > 1 ? std::log(g.L) : 0.0;
  return g;
}

PairResistance lubrication_resistance(double ai, double aj, GapFactors g, bool tangential) {
  PairResistance r;
  const double Y = tangential ? g.ell : 0.0;
  fill_abc(r, ai, aj, g.L, Y);
  const double l = aj / ai, il = ai / aj;
  const double ai2 = ai * ai, aj2 = aj * aj, ai3 = ai2 * ai, aj3 = aj2 * aj;
  r.XG11 = (2.0 / 3.0) * ai2 * gXG(l) * g.L;
  r.XG12 = -r.XG11;
  r.XG21 = (2.0 / 3.0) * aj2 * gXG(il) * g.L;
  r.XG22 = -r.XG21;
  r.YG11 = (2.0 / 3.0) * ai2 * gYG(l) * Y;
  r.YG12 = -r.YG11;
  r.YG21 = (2.0 / 3.0) * aj2 * gYG(il) * Y;
  r.YG22 = -r.YG21;
  r.YH11 = (4.0 / 3.0) * ai3 * gYH(l) * Y;
  r.YH12 = (4.0 / 3.0) * ai3 * hYH(l) * Y;
  r.YH21 = (4.0 / 3.0) * aj3 * hYH(il) * Y;
  r.YH22 = (4.0 / 3.0) * aj3 * gYH(il) * Y;
  r.XM11 = (10.0 / 9.0) * ai3 * gXM(l) * g.L;
  r.XM12 = (10.0 / 9.0) * ai3 * hXM(l) * g.L;
  r.XM22 = (10.0 / 9.0) * aj3 * gXM(il) * g.L;
  r.YM11 = (10.0 / 9.0) * ai3 * gYM(l) * Y;
  r.YM12 = (10.0 / 9.0) * ai3 * hYM(l) * Y;
  r.YM22 = (10.0 / 9.0) * aj3 * gYM(il) * Y;
  return r;
}

PairResistance dashpot_resistance(double ai, double aj, double beta_n, double beta_t) {
  PairResistance r;
  fill_abc(r, ai, aj, beta_n, beta_t);
  return r;
}

}  // namespace lfdem::detail
