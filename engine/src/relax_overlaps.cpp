// Overlap relaxation of spec §9: soft spheres pushed apart by linear springs under drag.
//
// The dynamics are the reference generator's (Euler, adaptive dt from disp_max, k_n = 1,
// drag a_i); only the bookkeeping differs. Every step moves the fastest particle by disp_max,
// so a Verlet list with a skin stays valid for many steps and the cell search runs rarely.
#include "relax_overlaps.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lfdem::detail {
namespace {

class Relaxer {
 public:
  Relaxer(std::vector<Vec3>& pos, const std::vector<double>& radii, const Vec3& box,
          const RelaxParams& p)
      : pos_(pos), radii_(radii), box_(box), p_(p), vel_(pos.size()), moved_(pos.size()) {
    a_max_ = radii.empty() ? 1.0 : *std::max_element(radii.begin(), radii.end());
    rebuild();
  }

  // Advances by `duration` time units; returns the number of steps taken.
  std::int64_t run_chunk(double duration) {
    std::int64_t steps = 0;
    double t = 0;
    while (t < duration) {
      const double vmax = compute_velocities();
      if (vmax == 0) break;  // nothing overlaps: the state is a fixed point
      const double dt = std::min(p_.disp_max / vmax, duration - t);
      move(dt);
      t += dt;
      ++steps;
    }
    return steps;
  }

  // Smallest reduced gap and number of contacts over the listed pairs.
  void measure(double& min_xi, int& contacts) {
    ensure_list_valid();
    min_xi = std::numeric_limits<double>::infinity();
    contacts = 0;
    for (const auto& [i, j] : pairs_) {
      const double r = distance(i, j);
      const double sum = radii_[i] + radii_[j];
      min_xi = std::min(min_xi, 2 * r / sum - 2);
      if (r < sum) ++contacts;
    }
  }

 private:
  double distance(int i, int j) const {
    const Vec3 d = min_image(pos_[i], pos_[j], box_, 0.0);
    return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  }

  void rebuild() {
    grid_.build(pos_, box_, 0.0, 2 * a_max_ + p_.skin);
    pairs_.clear();
    grid_.for_each_candidate([&](int i, int j) {
      if (distance(i, j) < radii_[i] + radii_[j] + p_.skin) pairs_.push_back({i, j});
    });
    std::fill(moved_.begin(), moved_.end(), Vec3{0, 0, 0});
    max_moved_ = 0;
  }

  // The list holds every pair within contact + skin at the last build; it still holds every
  // contact while no two particles have together moved more than the skin.
  void ensure_list_valid() {
    if (2 * max_moved_ > p_.skin) rebuild();
  }

  double compute_velocities() {
    ensure_list_valid();
    std::fill(vel_.begin(), vel_.end(), Vec3{0, 0, 0});
    for (const auto& [i, j] : pairs_) {
      const Vec3 d = min_image(pos_[i], pos_[j], box_, 0.0);
      const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      const double overlap = radii_[i] + radii_[j] - r;
      if (overlap <= 0) continue;
      // Coincident centres have no direction; push along x so they still separate.
      const Vec3 n = r > 0 ? Vec3{d[0] / r, d[1] / r, d[2] / r} : Vec3{1, 0, 0};
      const double f = p_.kn * overlap;
      for (int k = 0; k < 3; ++k) {
        vel_[i][k] -= f * n[k];
        vel_[j][k] += f * n[k];
      }
    }
    double vmax2 = 0;
    for (std::size_t i = 0; i < vel_.size(); ++i) {
      for (int k = 0; k < 3; ++k) vel_[i][k] /= radii_[i];  // Stokes drag a_i (6 pi eta0 = 1)
      const Vec3& v = vel_[i];
      vmax2 = std::max(vmax2, v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    }
    return std::sqrt(vmax2);
  }

  void move(double dt) {
    for (std::size_t i = 0; i < pos_.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        const double dx = vel_[i][k] * dt;
        moved_[i][k] += dx;
        double x = pos_[i][k] + dx;
        x -= box_[k] * std::floor(x / box_[k]);
        if (x >= box_[k]) x = 0;  // floor can round a tiny negative up to exactly L
        pos_[i][k] = x;
      }
      const Vec3& m = moved_[i];
      max_moved_ = std::max(max_moved_, std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]));
    }
  }

  std::vector<Vec3>& pos_;
  const std::vector<double>& radii_;
  Vec3 box_;
  RelaxParams p_;
  double a_max_ = 1;
  RelaxCellGrid grid_;
  std::vector<std::array<int, 2>> pairs_;
  std::vector<Vec3> vel_;
  std::vector<Vec3> moved_;  // displacement since the last list build
  double max_moved_ = 0;
};

}  // namespace

RelaxResult relax_overlaps(std::vector<Vec3>& positions, const std::vector<double>& radii,
                           const Vec3& box, const RelaxParams& params,
                           const StopRequest& stop) {
  RelaxResult res;
  const int np = static_cast<int>(positions.size());
  if (np == 0) {
    res.converged = true;
    return res;
  }
  Relaxer relaxer(positions, radii, box, params);
  // Below this reduced gap (inflated radii) a pair would still overlap after deflation.
  const double overlap_after_deflation = 2 / params.deflation - 2;
  while (true) {
    int contacts = 0;
    relaxer.measure(res.min_xi, contacts);
    res.contacts_per_particle = static_cast<double>(contacts) / np;
    const bool gaps_ok = res.min_xi >= params.target_min_xi;
    // The reference also stops on few contacts; accept that only if it leaves no overlap.
    const bool few_contacts = res.contacts_per_particle <= params.contact_fraction &&
                              res.min_xi > overlap_after_deflation;
    if (gaps_ok || few_contacts) {
      res.converged = true;
      return res;
    }
    if (res.chunks >= params.max_chunks) return res;
    if (stop && stop()) {
      res.interrupted = true;
      return res;
    }
    res.steps += relaxer.run_chunk(params.chunk_time);
    ++res.chunks;
  }
}

}  // namespace lfdem::detail
