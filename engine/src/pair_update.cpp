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

// The pairs within their cutoff, sorted by (i, j): those of a fresh cell search, or the
// candidates still within it (see PairSearchWork).
static const std::vector<FoundPair>& candidate_search(const Particles& particles, const ModelParams& model,
                                                      PairSearchWork& work) {
  const int n = particles.n;
  const Box& box = particles.box;
  const std::vector<double>& a = particles.a;
  if (n < 2) return work.search.find(particles.x, a, box, model.lub_max_gap);
  const double amin = *std::min_element(a.begin(), a.end());
  const double margin = kSearchSkin * amin;  // least widening of a cutoff by the skin
  bool reuse = work.valid && static_cast<int>(work.disp_then.size()) == n;
  if (reuse) {
    double ds = box.shift - work.shift_then;
    ds -= box.Lx * std::floor(ds / box.Lx + 0.5);
    double moved2 = 0;
    for (int i = 0; i < n; ++i) moved2 = std::max(moved2, (particles.disp[i] - work.disp_then[i]).squaredNorm());
    // Two particles close by at most 2 * moved; images across z move by the shift's change
    // (counted twice, for the images two boxes away in small boxes).
    reuse = 2 * std::sqrt(moved2) + 2 * std::abs(ds) < margin;
  }
  if (!reuse) {
    const auto& wide = work.search.find(particles.x, a, box, model.lub_max_gap + kSearchSkin);
    work.candidates.assign(wide.begin(), wide.end());
    work.disp_then = particles.disp;
    work.shift_then = box.shift;
    work.valid = true;
  }
  // The cell search's own test on each candidate.
  work.found.clear();
  for (const FoundPair& f : work.candidates) {
    Vec3 r = particles.x[f.j] - particles.x[f.i];
    box.minimum_image(r);
    const double cut = pair_cutoff(a[f.i], a[f.j], model.lub_max_gap);
    if (r.squaredNorm() < cut * cut) work.found.push_back(f);
  }
  return work.found;
}

void search_pairs(const Particles& particles, const ModelParams& model, std::vector<Pair>& pairs,
                  PairSearchWork& work) {
  const std::vector<double>& a = particles.a;
  const auto& found = candidate_search(particles, model, work);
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
