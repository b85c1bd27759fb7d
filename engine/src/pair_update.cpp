// Pair bookkeeping: search, geometry, contact state and springs (spec §2, §4, §7.2).
#include "pair_update.hpp"

#include <algorithm>
#include <cmath>

#include "pair_laws.hpp"

namespace lfdem::detail {

void refresh_pair_geometry(const Particles& particles, Pair& p) {
  p.rvec = particles.x[p.j] - particles.x[p.i];
  p.m = particles.box.minimum_image(p.rvec);
  p.r = p.rvec.norm();
  p.n = p.rvec / p.r;
  p.xi = 2 * p.r / (particles.a[p.i] + particles.a[p.j]) - 2;
}

namespace {

void apply_coulomb(Pair& p, const ModelParams& m, double ai, double aj) {
  const bool sliding = coulomb_limit(p.stretch, p.n, p.xi, m.kn, m.kt, m.friction, ai, aj);
  p.contact = sliding ? kSliding : kStatic;
}

}  // namespace

void search_pairs(const Particles& particles, const ModelParams& model, std::vector<Pair>& pairs,
                  PairSearchWork& work) {
  const std::vector<double>& a = particles.a;
  const auto& found = work.search.find(particles.x, a, particles.box, model.lub_max_gap);
  std::vector<Pair>& merged = work.merged;
  merged.clear();
  merged.reserve(found.size());
  size_t k = 0;
  for (const auto& f : found) {
    while (k < pairs.size() && (pairs[k].i < f.i || (pairs[k].i == f.i && pairs[k].j < f.j))) ++k;
    if (k < pairs.size() && pairs[k].i == f.i && pairs[k].j == f.j) {
      merged.push_back(pairs[k]);
      continue;
    }
    Pair p;
    p.i = f.i;
    p.j = f.j;
    p.cutoff = pair_cutoff(a[f.i], a[f.j], model.lub_max_gap);
    refresh_pair_geometry(particles, p);
    if (p.xi <= 0) {
      p.contact = kStatic;
      apply_coulomb(p, model, a[p.i], a[p.j]);
    }
    merged.push_back(p);
  }
  pairs.swap(merged);
}

double update_pairs(const Particles& particles, const ModelParams& model,
                    const std::vector<Vec3>& vel, const std::vector<Vec3>& omega, double rate,
                    double dt, std::vector<Pair>& pairs) {
  const std::vector<double>& a = particles.a;
  const double Lz = particles.box.Lz;
  double max_slip = 0;
  size_t kept = 0;
  for (size_t k = 0; k < pairs.size(); ++k) {
    Pair& p = pairs[k];
    if (p.contact != kNoContact) {
      // Slip velocity with the normal and pair flag of the start of the sub-step.
      const Vec3 dv = vel[p.j] - vel[p.i] + Vec3(p.m * rate * Lz, 0, 0);
      const Vec3 rot = (a[p.i] * omega[p.i] + a[p.j] * omega[p.j]).cross(p.n);
      Vec3 vs = dv - rot;
      vs -= vs.dot(p.n) * p.n;
      p.stretch = p.stretch_start + vs * dt;
      p.slip_speed = vs.norm();
    }
    refresh_pair_geometry(particles, p);
    if (p.r > p.cutoff) continue;  // the pair leaves the list
    if (p.xi <= 0 && p.contact == kNoContact) {
      p.contact = kStatic;
      p.stretch.setZero();
      p.stretch_start.setZero();
      p.slip_speed = 0;
    } else if (p.xi > 0 && p.contact != kNoContact) {
      p.contact = kNoContact;
      p.stretch.setZero();
      p.stretch_start.setZero();
      p.slip_speed = 0;
    }
    if (p.contact != kNoContact) {
      apply_coulomb(p, model, a[p.i], a[p.j]);
      max_slip = std::max(max_slip, p.slip_speed);
    }
    if (kept != k) pairs[kept] = p;
    ++kept;
  }
  pairs.resize(kept);
  return max_slip;
}

}  // namespace lfdem::detail
