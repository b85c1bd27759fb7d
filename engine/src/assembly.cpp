// Resistance assembly with the pattern upkeep, and the right-hand sides (spec §3, §4.6, §6).
#include "assembly.hpp"

#include <algorithm>
#include <cmath>

#include "phase_clock.hpp"

namespace lfdem::detail {

Vec3 dashpot_uinf_force(const PairBlocks& b, const Pair& p, const Vec3& xi, const Vec3& xj,
                        double Lz) {
  Vec6 ui, uj;
  ui << xi.z(), 0, 0, 0, 0.5, 0;
  uj << xj.z() + p.m * Lz, 0, 0, 0, 0.5, 0;
  return -(b.ii.topRows<3>() * ui + b.ij.topRows<3>() * uj);
}

Assembly::Assembly(const RunConfig& cfg, ThreadTeam* team)
    : model_(cfg.model), team_(team), pattern_skin_(cfg.solver.pattern_skin), Ehat_(unit_shear_rate_tensor()) {
  const ModelParams& m = model_;
  beta_n_ = m.contact_relaxation_time > 0 ? 4 * m.kn * m.contact_relaxation_time : 1 / m.lub_regularization;
  const bool tangential = m.lubrication == LubricationModel::Tangential;
  beta_t_ = (tangential || m.friction > 0) ? std::log(1 / m.lub_regularization) : 0.0;
}

void Assembly::rebuild_pattern(const Particles& particles, const std::vector<Pair>& pairs) {
  std::vector<std::pair<int, int>>& resisting = resisting_;
  resisting.clear();
  for (const int k : res_pair_) resisting.emplace_back(pairs[k].i, pairs[k].j);
  pattern_.clear();
  if (pattern_skin_ > 0) {
    // Union of the resisting pairs and the pairs within the skin, both sorted.
    const auto& near =
        near_search_.find(particles.x, particles.a, particles.box, model_.lub_max_gap + pattern_skin_);
    size_t q = 0;
    for (const auto& f : near) {
      const std::pair<int, int> ij(f.i, f.j);
      for (; q < resisting.size() && resisting[q] < ij; ++q) pattern_.push_back(resisting[q]);
      if (q < resisting.size() && resisting[q] == ij) ++q;
      pattern_.push_back(ij);
    }
    for (; q < resisting.size(); ++q) pattern_.push_back(resisting[q]);
  } else {
    pattern_ = resisting;
  }
  R_.set_pattern(particles.n, pattern_);
  pattern_valid_ = true;
}

bool Assembly::assemble(const Particles& particles, const std::vector<Pair>& pairs) {
  const auto t0 = PhaseClock::now();
  const bool lub_on = model_.lubrication != LubricationModel::None;
  const bool tangential = model_.lubrication == LubricationModel::Tangential;
  res_pair_.clear();
  res_block_.clear();
  // Find each resisting pair's block in the pattern (both lists sorted by (i, j)).
  bool covered = pattern_valid_;
  size_t q = 0;
  for (size_t k = 0; k < pairs.size(); ++k) {
    const Pair& p = pairs[k];
    if (!p.resisting(lub_on)) continue;
    res_pair_.push_back(static_cast<int>(k));
    if (!covered) continue;
    const std::pair<int, int> ij(p.i, p.j);
    while (q < pattern_.size() && pattern_[q] < ij) ++q;
    if (q < pattern_.size() && pattern_[q] == ij) res_block_.push_back(static_cast<int>(q++));
    else covered = false;
  }
  // Without a skin the pattern is exactly the resisting set, as the reference keeps it.
  if (covered && pattern_skin_ <= 0 && res_pair_.size() != pattern_.size()) covered = false;
  if (!covered) {
    rebuild_pattern(particles, pairs);
    res_block_.clear();
    q = 0;
    for (const int k : res_pair_) {
      const std::pair<int, int> ij(pairs[k].i, pairs[k].j);
      while (pattern_[q] < ij) ++q;
      res_block_.push_back(static_cast<int>(q++));
    }
  }
  // Two parts for the team: the slots of the particles before `split`, and those after it, whose
  // pairs have both particles after it (j > i). The split halves the slots, so it does not
  // depend on the pattern (its skin) nor on the team.
  const size_t slots = res_pair_.size();
  const int split = slots > 0 ? pairs[res_pair_[slots / 2]].i : particles.n;
  const size_t mid = static_cast<size_t>(
      std::partition_point(res_pair_.begin(), res_pair_.end(), [&](int k) { return pairs[k].i < split; }) -
      res_pair_.begin());
  parts_.split = split;
  parts_.pair_begin[1] = static_cast<size_t>(
      std::partition_point(pairs.begin(), pairs.end(), [&](const Pair& p) { return p.i < split; }) - pairs.begin());
  parts_.pair_begin[2] = pairs.size();
  parts_.slot_begin[1] = mid;
  parts_.slot_begin[2] = slots;
  R_.set_zero_for_terms(static_cast<int>(slots), split);
  const std::vector<double>& a = particles.a;
  const double sd = model_.drag;
  for (int i = 0; i < particles.n; ++i) {
    const double t = sd * a[i], r = sd * (4.0 / 3.0) * a[i] * a[i] * a[i];
    R_.add_diagonal_entries(i, {t, t, t, r, r, r});
  }
  res_coeff_.resize(slots);
  auto part = [&](int t) {
    R_.begin_part(t);
    for (size_t s = parts_.slot_begin[t]; s < parts_.slot_begin[t + 1]; ++s) {
      const Pair& p = pairs[res_pair_[s]];
      const double ai = a[p.i], aj = a[p.j];
      if (p.contact != kNoContact)
        res_coeff_[s] = dashpot_resistance(ai, aj, beta_n_, beta_t_);
      else
        res_coeff_[s] = lubrication_resistance(
            ai, aj, lubrication_gap_factors(p.xi, model_.lub_regularization), tangential);
      // The diagonal blocks as resistance_blocks makes them; the (i, j) block by its terms.
      R_.add_diagonal(p.i, pair_terms_ii(res_coeff_[s], p.n).block(), t);
      R_.add_diagonal(p.j, pair_terms_jj(res_coeff_[s], p.n).block(), t);
      R_.set_pair_terms(static_cast<int>(s), res_block_[s], pair_terms_ij(res_coeff_[s], p.n));
    }
  };
  run_tasks(team_, 2, part);
  R_.close_pair_terms();
  seconds_ += seconds_since(t0);
  return !covered;
}

void Assembly::build_rhs(const Particles& particles, const std::vector<Pair>& pairs,
                         Eigen::MatrixXd& B) {
  const auto t0 = PhaseClock::now();
  const int split = parts_.split;
  B.setZero(6 * particles.n, 4);
  const std::vector<double>& a = particles.a;
  const ModelParams& m = model_;
  const bool repulsion_on = m.debye_length > 0 && m.repulsion_amplitude > 0;
  // Part 1's rows, the top rows of a buffer kept at 6N rows (the split moves every assembly).
  const Eigen::Index part_rows = 6 * (particles.n - split);
  if (rhs_part_.rows() != 6 * particles.n) rhs_part_.resize(6 * particles.n, 4);
  auto part = [&](int t) {
    // Part 1 writes rows 6 split on only, into its own buffer; part 0 any row, into B.
    const int row0 = t == 0 ? 0 : 6 * split;
    if (t == 1) rhs_part_.topRows(part_rows).setZero();
    Eigen::MatrixXd& out = t == 0 ? B : rhs_part_;
    auto add3 = [&](int row, int col, const Vec3& v) { out.block<3, 1>(row - row0, col) += v; };
    auto add6 = [&](int row, int col, const Vec6& v) { out.block<6, 1>(row - row0, col) += v; };
    for (size_t k = parts_.pair_begin[t]; k < parts_.pair_begin[t + 1]; ++k) {
      const Pair& p = pairs[k];
      const double ai = a[p.i], aj = a[p.j];
      if (p.contact != kNoContact) {
        const double abar = 0.5 * (ai + aj);
        const Vec3 fn = normal_spring_on_i(m.kn, abar, p.xi, p.n);
        const Vec3 ft = m.kt * abar * p.stretch;
        add3(6 * p.i, 0, fn + ft);
        add3(6 * p.j, 0, -(fn + ft));
        const Vec3 nft = p.n.cross(ft);
        add3(6 * p.i + 3, 0, ai * nft);
        add3(6 * p.j + 3, 0, aj * nft);
      }
      if (repulsion_on) {
        const Vec3 f = repulsion_on_i(m.repulsion_amplitude, m.debye_length, ai, aj, p.r - ai - aj, p.n);
        add3(6 * p.i, 1, f);
        add3(6 * p.j, 1, -f);
      }
    }
    for (size_t s = parts_.slot_begin[t]; s < parts_.slot_begin[t + 1]; ++s) {
      const Pair& p = pairs[res_pair_[s]];
      if (p.contact == kNoContact) {
        Vec6 fi, fj;
        rfe_forces(res_coeff_[s], p.n, Ehat_, fi, fj);
        add6(6 * p.i, 2, fi);
        add6(6 * p.j, 2, fj);
      } else {
        const Vec3 f = dashpot_uinf_force(blocks(s, p), p, particles.x[p.i], particles.x[p.j], particles.box.Lz);
        add3(6 * p.i, 3, f);
        add3(6 * p.j, 3, -f);
        if (beta_t_ > 0) {
          const Vec3 nf = p.n.cross(f);
          add3(6 * p.i + 3, 3, a[p.i] * nf);
          add3(6 * p.j + 3, 3, a[p.j] * nf);
        }
      }
    }
  };
  run_tasks(team_, 2, part);
  B.bottomRows(part_rows) += rhs_part_.topRows(part_rows);
  seconds_ += seconds_since(t0);
}

}  // namespace lfdem::detail
