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

// First index of part t of n items.
size_t part_begin(size_t n, int t) { return n * t / kPairParts; }

bool before(const Pair& p, const FoundPair& f) { return p.i < f.i || (p.i == f.i && p.j < f.j); }

// The pairs within their cutoff, sorted by (i, j): those of a fresh cell search, or the
// candidates still within it (see PairSearchWork).
const std::vector<FoundPair>& candidate_search(const Particles& particles, const ModelParams& model,
                                               PairSearchWork& work, ThreadTeam* team) {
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
    const auto& wide = work.search.find(particles.x, a, box, model.lub_max_gap + kSearchSkin, team);
    work.candidates.assign(wide.begin(), wide.end());
    work.disp_then = particles.disp;
    work.shift_then = box.shift;
    work.valid = true;
  }
  // The cell search's own test on each candidate, by parts.
  const std::vector<FoundPair>& cand = work.candidates;
  run_tasks(team, kPairParts, [&](int t) {
    std::vector<FoundPair>& kept = work.parts[t];
    kept.clear();
    for (size_t k = part_begin(cand.size(), t), end = part_begin(cand.size(), t + 1); k < end; ++k) {
      const FoundPair& f = cand[k];
      Vec3 r = particles.x[f.j] - particles.x[f.i];
      box.minimum_image(r);
      const double cut = pair_cutoff(a[f.i], a[f.j], model.lub_max_gap);
      if (r.squaredNorm() < cut * cut) kept.push_back(f);
    }
  });
  work.found.clear();
  for (const auto& kept : work.parts) work.found.insert(work.found.end(), kept.begin(), kept.end());
  return work.found;
}

// Updates pairs[begin, end) (update_pairs), moving the pairs that stay to the front of the
// range; returns how many stay, and their largest slip speed in *max_slip.
size_t update_range(const Particles& particles, const ModelParams& model, const std::vector<Vec3>& vel,
                    const std::vector<Vec3>& omega, double rate, double dt, std::vector<Pair>& pairs,
                    size_t begin, size_t end, double* max_slip) {
  const std::vector<double>& a = particles.a;
  const double Lz = particles.box.Lz;
  double slip = 0;
  size_t kept = begin;
  for (size_t k = begin; k < end; ++k) {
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
      slip = std::max(slip, p.slip_speed);
    }
    if (kept != k) pairs[kept] = p;
    ++kept;
  }
  *max_slip = slip;
  return kept - begin;
}

}  // namespace

void search_pairs(const Particles& particles, const ModelParams& model, std::vector<Pair>& pairs,
                  PairSearchWork& work, ThreadTeam* team) {
  const std::vector<double>& a = particles.a;
  const auto& found = candidate_search(particles, model, work, team);
  // A step that brings no pair into range finds exactly the listed pairs (update_pairs has dropped those out
  // of range): the list then stays as it is, without a copy of every pair.
  if (found.size() == pairs.size() &&
      std::equal(found.begin(), found.end(), pairs.begin(),
                 [](const FoundPair& f, const Pair& p) { return f.i == p.i && f.j == p.j; }))
    return;
  // The merge, by parts of `found`: each part starts at the first listed pair not before its
  // first found pair and writes its own range of the merged list.
  std::vector<Pair>& merged = work.merged;
  merged.resize(found.size());
  run_tasks(team, kPairParts, [&](int t) {
    const size_t f0 = part_begin(found.size(), t), f1 = part_begin(found.size(), t + 1);
    if (f0 == f1) return;
    size_t k = std::partition_point(pairs.begin(), pairs.end(), [&](const Pair& p) { return before(p, found[f0]); }) -
               pairs.begin();
    for (size_t idx = f0; idx < f1; ++idx) {
      const FoundPair& f = found[idx];
      while (k < pairs.size() && before(pairs[k], f)) ++k;
      if (k < pairs.size() && pairs[k].i == f.i && pairs[k].j == f.j) {
        merged[idx] = pairs[k];
        continue;
      }
      Pair& p = merged[idx];
      p = Pair();
      p.i = f.i;
      p.j = f.j;
      p.cutoff = pair_cutoff(a[f.i], a[f.j], model.lub_max_gap);
      refresh_pair_geometry(particles, p);
      if (p.xi <= 0) {
        p.contact = kStatic;
        apply_coulomb(p, model, a[p.i], a[p.j]);
      }
    }
  });
  pairs.swap(merged);
}

double update_pairs(const Particles& particles, const ModelParams& model,
                    const std::vector<Vec3>& vel, const std::vector<Vec3>& omega, double rate,
                    double dt, std::vector<Pair>& pairs, ThreadTeam* team) {
  size_t kept[kPairParts];
  double slip[kPairParts];
  const size_t n = pairs.size();
  run_tasks(team, kPairParts, [&](int t) {
    kept[t] = update_range(particles, model, vel, omega, rate, dt, pairs, part_begin(n, t),
                           part_begin(n, t + 1), &slip[t]);
  });
  // Close the gaps that the leaving pairs left, in order.
  size_t end = kept[0];
  double max_slip = slip[0];
  for (int t = 1; t < kPairParts; ++t) {
    const size_t b = part_begin(n, t);
    if (end != b) std::move(pairs.begin() + b, pairs.begin() + b + kept[t], pairs.begin() + end);
    end += kept[t];
    max_slip = std::max(max_slip, slip[t]);
  }
  pairs.resize(end);
  return max_slip;
}

}  // namespace lfdem::detail
