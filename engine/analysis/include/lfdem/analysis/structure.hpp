// Structure measures of one configuration in the sheared periodic box: the layering order
// parameter of one species, contacts per particle by pair type, and the partial pair
// distribution functions. Pure functions on plain vectors; thread-safe. Lengths in a_s (the
// small radius), the gradient axis is z, the Lees-Edwards shift is along x.
//
// Layering (the seed paper's layers of large particles normal to the gradient). With z_j the
// gradient coordinate wrapped into [0, Lz) and a the species' radius,
//     psi = max over m = 1 .. floor(Lz / a) of | (1/N_s) sum_j exp(2 pi i m z_j / Lz) |,
// and the layer spacing is Lz / m at the maximum (ties, as the harmonics of exact planes give,
// go to the smallest m). Particles in exact planes a spacing Lz/m
// apart give psi = 1. A configuration with no order still gives psi > 0: for N_s uniform
// z's each mode's amplitude is close to Rayleigh-distributed with P(|S| > r) = exp(-N_s r^2),
// so the baseline reported beside psi is the mean of the largest of M such amplitudes,
//     E[max] = integral_0^inf 1 - (1 - exp(-N_s r^2))^M dr,
// about 0.25 for 35 particles and M = 6, and 0.6 for 7.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

namespace lfdem::analysis {

struct Layering {
  double psi = 0;            // in [0, 1]; 0 when the species has no particle
  double spacing = 0;        // Lz / m at the maximum, a_s; 0 when the species is empty
  int mode = 0;              // that m
  std::size_t count = 0;     // N_s
  double random_baseline = 0;  // mean psi of N_s uniform random z's over the same modes
};

// z: gradient coordinates of the species' particles (any real values; wrapped here), Lz > 0,
// radius > 0 (at least one mode is always scanned, even when radius > Lz).
Layering layering(const std::vector<double>& z, double Lz, double radius);

// The baseline alone: mean of the largest of `modes` Rayleigh amplitudes of count phasors.
double layering_random_baseline(std::size_t count, int modes);

// The sheared periodic box: lengths Lx, Ly, Lz (a_s) and the Lees-Edwards shift of the top
// image along x (a_s, any value; taken modulo Lx).
struct ShearedBox {
  double Lx = 0, Ly = 0, Lz = 0;
  double shift = 0;
};

// Minimum-image separation x_j - x_i in the sheared box (3 components).
void minimum_image(const ShearedBox& box, const double* xi, const double* xj, double* d);

// Contacts per particle by pair type: 2 N_type / N, so that ss + sl + ll is the total
// contacts per particle of the time series.
struct ContactsByType {
  double ss = 0, sl = 0, ll = 0;
};
// large[k]: particle k is of the large species; contacts: index pairs (i, j) in contact.
ContactsByType contacts_by_type(const std::vector<char>& large,
                                const std::vector<std::pair<int, int>>& contacts);

// Partial pair distribution functions, accumulated over frames. For species a, b,
// g_ab(r) = <n_ab(r)> / (N_a rho_b V_shell(r)) with n_ab(r) the number of b particles in the
// shell around an a particle and rho_b = (N_b - [a = b]) / V (a particle is not its own
// neighbour), so g = 1 on average for uniform random positions. Bins of width dr centred at
// (k + 1/2) dr up to r_max; pairs farther than half the smallest box length are not counted
// (their shells would meet their own periodic images), so keep r_max below it.
class PairDistribution {
 public:
  PairDistribution(double r_max, double dr);
  // One frame: positions (3 per particle, a_s), species, box.
  void add_frame(const std::vector<double>& x, const std::vector<char>& large, const ShearedBox& box);
  std::size_t frames() const { return frames_; }
  std::vector<double> r() const;  // bin centres
  // g for the pair type: 0 small-small, 1 small-large, 2 large-large (zeros with no frame).
  std::vector<double> g(int type) const;

 private:
  double r_max_, dr_;
  std::size_t frames_ = 0;
  std::vector<double> counts_[3];  // ordered pair counts per bin (ss, sl counted from s, ll)
  double norm_[3] = {0, 0, 0};     // sum over frames of N_a rho_b
};

}  // namespace lfdem::analysis
