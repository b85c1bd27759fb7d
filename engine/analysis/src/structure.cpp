// Layering order parameter, contacts by pair type and partial g(r) (see structure.hpp).
#include "lfdem/analysis/structure.hpp"

#include <algorithm>
#include <cmath>
#include <complex>

namespace lfdem::analysis {

namespace {
constexpr double kTwoPi = 2 * M_PI;

double wrap(double v, double L) {
  double w = std::fmod(v, L);
  if (w < 0) w += L;
  return w >= L ? 0.0 : w;
}
}  // namespace

double layering_random_baseline(std::size_t count, int modes) {
  if (count == 0 || modes < 1) return 0;
  const double n = static_cast<double>(count);
  // The integrand falls from 1 to 0 around r ~ sqrt(ln(M)/n); integrate by Simpson's rule
  // on [0, r_end] where exp(-n r^2) is negligible against 1/M.
  const double r_end = std::sqrt((std::log(static_cast<double>(modes)) + 40.0) / n);
  const int steps = 4000;  // even
  const double h = r_end / steps;
  auto f = [&](double r) { return 1.0 - std::pow(1.0 - std::exp(-n * r * r), modes); };
  double sum = f(0) + f(r_end);
  for (int k = 1; k < steps; ++k) sum += f(k * h) * (k % 2 ? 4 : 2);
  return std::min(1.0, sum * h / 3);
}

Layering layering(const std::vector<double>& z, double Lz, double radius) {
  Layering out;
  out.count = z.size();
  if (z.empty() || !(Lz > 0) || !(radius > 0)) return out;
  const int modes = std::max(1, static_cast<int>(std::floor(Lz / radius)));
  const double inv_n = 1.0 / static_cast<double>(z.size());
  for (int m = 1; m <= modes; ++m) {
    std::complex<double> s = 0;
    for (double zj : z) s += std::polar(1.0, kTwoPi * m * wrap(zj, Lz) / Lz);
    const double amp = std::abs(s) * inv_n;
    if (amp > out.psi + 1e-12) {  // a tie goes to the smaller m: harmonics repeat the maximum
      out.psi = amp;
      out.mode = m;
    }
  }
  if (out.mode == 0) out.mode = 1;
  out.psi = std::min(out.psi, 1.0);
  out.spacing = Lz / out.mode;
  out.random_baseline = layering_random_baseline(z.size(), modes);
  return out;
}

void minimum_image(const ShearedBox& box, const double* xi, const double* xj, double* d) {
  d[0] = xj[0] - xi[0];
  d[1] = xj[1] - xi[1];
  d[2] = xj[2] - xi[2];
  // Crossing the gradient boundary moves an image by the shift along x.
  const double kz = std::round(d[2] / box.Lz);
  d[2] -= kz * box.Lz;
  d[0] -= kz * box.shift;
  d[1] -= std::round(d[1] / box.Ly) * box.Ly;
  d[0] -= std::round(d[0] / box.Lx) * box.Lx;
}

ContactsByType contacts_by_type(const std::vector<char>& large,
                                const std::vector<std::pair<int, int>>& contacts) {
  ContactsByType out;
  if (large.empty()) return out;
  double n[3] = {0, 0, 0};
  for (const auto& c : contacts) n[(large[c.first] ? 1 : 0) + (large[c.second] ? 1 : 0)] += 1;
  const double per = 2.0 / static_cast<double>(large.size());
  out.ss = per * n[0];
  out.sl = per * n[1];
  out.ll = per * n[2];
  return out;
}

PairDistribution::PairDistribution(double r_max, double dr) : r_max_(r_max), dr_(dr) {
  const std::size_t bins = dr > 0 && r_max > 0 ? static_cast<std::size_t>(std::ceil(r_max / dr)) : 0;
  for (auto& c : counts_) c.assign(bins, 0.0);
}

void PairDistribution::add_frame(const std::vector<double>& x, const std::vector<char>& large,
                                 const ShearedBox& box) {
  const std::size_t n = large.size();
  if (x.size() < 3 * n || counts_[0].empty()) return;
  const double volume = box.Lx * box.Ly * box.Lz;
  if (!(volume > 0)) return;
  // Beyond half the smallest length a shell meets its own periodic images.
  const double r_lim = std::min({r_max_, 0.5 * box.Lx, 0.5 * box.Ly, 0.5 * box.Lz});
  double n_large = 0;
  for (char l : large) n_large += l ? 1 : 0;
  const double n_small = static_cast<double>(n) - n_large;
  // Ordered pairs: ss and ll from each end (2 per unordered pair), sl once from its small end.
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      double d[3];
      minimum_image(box, &x[3 * i], &x[3 * j], d);
      const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (!(r < r_lim)) continue;
      const std::size_t bin = static_cast<std::size_t>(r / dr_);
      if (bin >= counts_[0].size()) continue;
      const int type = (large[i] ? 1 : 0) + (large[j] ? 1 : 0);
      counts_[type][bin] += type == 1 ? 1.0 : 2.0;
    }
  }
  // N_a rho_b, with a particle never its own neighbour: N_a (N_b - 1) / V within a species.
  norm_[0] += n_small * std::max(0.0, n_small - 1) / volume;
  norm_[1] += n_small * n_large / volume;
  norm_[2] += n_large * std::max(0.0, n_large - 1) / volume;
  ++frames_;
}

std::vector<double> PairDistribution::r() const {
  std::vector<double> out(counts_[0].size());
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = (k + 0.5) * dr_;
  return out;
}

std::vector<double> PairDistribution::g(int type) const {
  std::vector<double> out(counts_[0].size(), 0.0);
  if (type < 0 || type > 2 || norm_[type] <= 0) return out;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double r0 = k * dr_, r1 = (k + 1) * dr_;
    const double shell = 4.0 / 3.0 * M_PI * (r1 * r1 * r1 - r0 * r0 * r0);
    out[k] = counts_[type][k] / (norm_[type] * shell);
  }
  return out;
}

}  // namespace lfdem::analysis
