// Pair bookkeeping: search, geometry, contact state and springs (spec §2, §4, §7.2).
#include <algorithm>
#include <cmath>

#include "simulation_impl.hpp"

namespace lfdem {

using detail::Pair;
using detail::Vec3;

void SimulationImpl::update_pair_geometry(Pair& p) const {
  p.rvec = x_[p.j] - x_[p.i];
  p.m = box_.minimum_image(p.rvec);
  p.r = p.rvec.norm();
  p.n = p.rvec / p.r;
  p.xi = 2 * p.r / (a_[p.i] + a_[p.j]) - 2;
}

namespace {

void apply_coulomb(Pair& p, const ModelParams& m, double ai, double aj) {
  const bool sliding = detail::coulomb_limit(p.stretch, p.n, p.xi, m.kn, m.kt, m.friction, ai, aj);
  p.contact = sliding ? detail::kSliding : detail::kStatic;
}

}  // namespace

void SimulationImpl::search_pairs() {
  const auto found = detail::find_pairs(x_, a_, box_, cfg_.model.lub_max_gap);
  std::vector<Pair> merged;
  merged.reserve(found.size());
  size_t k = 0;
  for (const auto& f : found) {
    while (k < pairs_.size() && (pairs_[k].i < f.i || (pairs_[k].i == f.i && pairs_[k].j < f.j))) ++k;
    if (k < pairs_.size() && pairs_[k].i == f.i && pairs_[k].j == f.j) {
      merged.push_back(pairs_[k]);
      continue;
    }
    Pair p;
    p.i = f.i;
    p.j = f.j;
    p.cutoff = detail::pair_cutoff(a_[f.i], a_[f.j], cfg_.model.lub_max_gap);
    update_pair_geometry(p);
    if (p.xi <= 0) {
      p.contact = detail::kStatic;
      apply_coulomb(p, cfg_.model, a_[p.i], a_[p.j]);
    }
    merged.push_back(p);
  }
  pairs_.swap(merged);
}

void SimulationImpl::update_pairs(const std::vector<Vec3>& vel, const std::vector<Vec3>& omega,
                                  double rate, double dt) {
  max_slip_ = 0;
  size_t kept = 0;
  for (size_t k = 0; k < pairs_.size(); ++k) {
    Pair& p = pairs_[k];
    if (p.contact != detail::kNoContact) {
      // Slip velocity with the normal and pair flag of the start of the sub-step.
      const Vec3 dv = vel[p.j] - vel[p.i] + Vec3(p.m * rate * box_.Lz, 0, 0);
      const Vec3 rot = (a_[p.i] * omega[p.i] + a_[p.j] * omega[p.j]).cross(p.n);
      Vec3 vs = dv - rot;
      vs -= vs.dot(p.n) * p.n;
      p.stretch = p.stretch_start + vs * dt;
      p.slip_speed = vs.norm();
    }
    update_pair_geometry(p);
    if (p.r > p.cutoff) continue;  // the pair leaves the list
    if (p.xi <= 0 && p.contact == detail::kNoContact) {
      p.contact = detail::kStatic;
      p.stretch.setZero();
      p.stretch_start.setZero();
      p.slip_speed = 0;
    } else if (p.xi > 0 && p.contact != detail::kNoContact) {
      p.contact = detail::kNoContact;
      p.stretch.setZero();
      p.stretch_start.setZero();
      p.slip_speed = 0;
    }
    if (p.contact != detail::kNoContact) {
      apply_coulomb(p, cfg_.model, a_[p.i], a_[p.j]);
      max_slip_ = std::max(max_slip_, p.slip_speed);
    }
    if (kept != k) pairs_[kept] = p;
    ++kept;
  }
  pairs_.resize(kept);
}

}  // namespace lfdem
