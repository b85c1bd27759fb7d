// Bidisperse configurations (spec §9): species counts, generation, and the usability check.
// The text format lives in configuration_text.cpp.
#include "lfdem/configuration.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "relax_cell_grid.hpp"
#include "relax_overlaps.hpp"

namespace lfdem {

SpeciesCounts species_counts(const GenerateParams& p) {
  constexpr double kPi = 3.14159265358979323846;
  const double vs = 4 * kPi / 3;
  const double vl = vs * p.size_ratio * p.size_ratio * p.size_ratio;
  const double phi_s = p.phi * (1 - p.large_fraction);
  const double phi_l = p.phi * p.large_fraction;
  const double volume = p.particles / (phi_s / vs + phi_l / vl);  // V* of §9
  const double n = phi_s * volume / vs;
  // The reference rounds half down: frac(n) <= 0.5 -> floor.
  const double fl = std::floor(n);
  SpeciesCounts c;
  c.small = static_cast<int>(n - fl <= 0.5 ? fl : std::ceil(n));
  c.small = std::clamp(c.small, 0, p.particles);
  c.large = p.particles - c.small;
  c.box_side = std::cbrt((c.small * vs + c.large * vl) / p.phi);
  return c;
}

Result<Configuration> generate_bidisperse(const GenerateParams& p, const StopRequest& stop) {
  if (const Status st = check(p); !st.ok()) return st.error();
  const SpeciesCounts counts = species_counts(p);
  const double side = counts.box_side;
  Configuration conf;
  conf.box = {side, side, side};
  conf.lees_edwards_shift = 0;

  // Small particles first, as in the reference's files; all centres from one seeded stream.
  std::mt19937_64 rng(p.seed);
  std::uniform_real_distribution<double> uniform(0.0, side);
  const int np = p.particles;
  conf.positions.resize(np);
  conf.radii.resize(np);
  for (int i = 0; i < np; ++i) {
    for (double& x : conf.positions[i]) x = uniform(rng);
    conf.radii[i] = i < counts.small ? 1.0 : p.size_ratio;
  }

  // Relax with radii inflated by 1 %, so that the deflated result keeps a small margin.
  detail::RelaxParams rp;
  std::vector<double> inflated(conf.radii);
  for (double& a : inflated) a *= rp.deflation;
  const detail::RelaxResult res = detail::relax_overlaps(conf.positions, inflated, conf.box, rp, stop);
  if (res.interrupted)
    return Error::interrupted("interrupted by a stop request after " + std::to_string(res.chunks) +
                              " relaxation chunks");
  if (!res.converged) {
    std::ostringstream msg;
    msg << "overlap relaxation did not converge after " << res.chunks
        << " chunks (min reduced gap " << res.min_xi << "); phi = " << p.phi
        << " is probably too dense for size_ratio " << p.size_ratio;
    return Error::numerical(msg.str());
  }
  // The relaxation leaves positions in [0, L); the stop rule guarantees no overlap, and this
  // re-check keeps that promise even if the rule is ever changed.
  if (const std::string e = check_configuration(conf); !e.empty())
    return Error::internal("generated configuration unusable: " + e);
  return conf;
}

std::string check_configuration(const Configuration& c) {
  std::ostringstream msg;
  msg.precision(10);
  for (int k = 0; k < 3; ++k) {
    if (!(c.box[k] > 0) || !std::isfinite(c.box[k])) {
      msg << "box side " << "xyz"[k] << " must be > 0 (got " << c.box[k] << ")";
      return msg.str();
    }
  }
  if (c.positions.size() != c.radii.size()) {
    msg << c.positions.size() << " positions but " << c.radii.size() << " radii";
    return msg.str();
  }
  if (!(c.lees_edwards_shift >= 0 && c.lees_edwards_shift < c.box[0])) {
    msg << "Lees-Edwards shift " << c.lees_edwards_shift << " must be in [0, Lx = " << c.box[0]
        << ")";
    return msg.str();
  }
  const int np = c.size();
  double a_max = 0;
  for (int i = 0; i < np; ++i) {
    const double a = c.radii[i];
    if (!(a > 0) || !std::isfinite(a)) {
      msg << "particle " << i << " has non-positive radius " << a;
      return msg.str();
    }
    a_max = std::max(a_max, a);
    for (int k = 0; k < 3; ++k) {
      const double x = c.positions[i][k];
      if (!(x >= 0 && x < c.box[k])) {
        msg << "particle " << i << " is outside the box: " << "xyz"[k] << " = " << x
            << " not in [0, " << c.box[k] << ")";
        return msg.str();
      }
    }
  }
  // With a narrower box a particle could touch its own periodic image and the minimum-image
  // distance would miss contacts.
  for (int k = 0; k < 3; ++k) {
    if (np > 0 && !(c.box[k] > 4 * a_max)) {
      msg << "box side " << "xyz"[k] << " = " << c.box[k]
          << " must exceed two largest diameters (" << 4 * a_max << ")";
      return msg.str();
    }
  }
  detail::RelaxCellGrid grid;
  grid.build(c.positions, c.box, c.lees_edwards_shift, 2 * a_max);
  bool found = false;
  grid.for_each_candidate([&](int i, int j) {
    if (found) return;
    const detail::Vec3 d =
        detail::min_image(c.positions[i], c.positions[j], c.box, c.lees_edwards_shift);
    const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    const double sum = c.radii[i] + c.radii[j];
    if (r < sum) {
      found = true;
      msg << "particles " << i << " and " << j << " overlap: distance " << r
          << " < a_i + a_j = " << sum;
    }
  });
  return msg.str();
}

}  // namespace lfdem
