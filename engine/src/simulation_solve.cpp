// Resistance assembly, right-hand sides, the force balance under stress or rate control, and
// the stress of spec §8.
#include <cmath>

#include "simulation_impl.hpp"

namespace lfdem {

using detail::Mat3;
using detail::Mat6;
using detail::Vec3;
using detail::Pair;
using detail::Vec6;

namespace {
constexpr double kSixPi = 6 * M_PI;
constexpr double kEta0 = 1 / kSixPi;  // solvent viscosity in internal units
}  // namespace

void SimulationImpl::rebuild_pattern() {
  std::vector<std::pair<int, int>> resisting;
  for (const int k : res_pair_) resisting.emplace_back(pairs_[k].i, pairs_[k].j);
  pattern_.clear();
  if (cfg_.solver.pattern_skin > 0) {
    // Union of the resisting pairs and the pairs within the skin, both sorted.
    const auto near = detail::find_pairs(x_, a_, box_, cfg_.model.lub_max_gap + cfg_.solver.pattern_skin);
    size_t q = 0;
    for (const auto& f : near) {
      const std::pair<int, int> ij(f.i, f.j);
      for (; q < resisting.size() && resisting[q] < ij; ++q) pattern_.push_back(resisting[q]);
      if (q < resisting.size() && resisting[q] == ij) ++q;
      pattern_.push_back(ij);
    }
    for (; q < resisting.size(); ++q) pattern_.push_back(resisting[q]);
  } else {
    pattern_ = std::move(resisting);
  }
  R_.set_pattern(N_, pattern_);
  pattern_valid_ = true;
}

void SimulationImpl::assemble(bool* pattern_changed) {
  const auto t0 = Clock::now();
  const bool lub_on = cfg_.model.lubrication != LubricationModel::None;
  const bool tangential = cfg_.model.lubrication == LubricationModel::Tangential;
  res_pair_.clear();
  res_block_.clear();
  // Find each resisting pair's block in the pattern (both lists sorted by (i, j)).
  bool covered = pattern_valid_;
  size_t q = 0;
  for (size_t k = 0; k < pairs_.size(); ++k) {
    const Pair& p = pairs_[k];
    if (!p.resisting(lub_on)) continue;
    res_pair_.push_back(static_cast<int>(k));
    if (!covered) continue;
    const std::pair<int, int> ij(p.i, p.j);
    while (q < pattern_.size() && pattern_[q] < ij) ++q;
    if (q < pattern_.size() && pattern_[q] == ij) res_block_.push_back(static_cast<int>(q++));
    else covered = false;
  }
  // Without a skin the pattern is exactly the resisting set, as the reference keeps it.
  if (covered && cfg_.solver.pattern_skin <= 0 && res_pair_.size() != pattern_.size()) covered = false;
  *pattern_changed = !covered;
  if (!covered) {
    rebuild_pattern();
    res_block_.clear();
    q = 0;
    for (const int k : res_pair_) {
      const std::pair<int, int> ij(pairs_[k].i, pairs_[k].j);
      while (pattern_[q] < ij) ++q;
      res_block_.push_back(static_cast<int>(q++));
    }
  }
  R_.set_zero();
  const double sd = cfg_.model.drag;
  for (int i = 0; i < N_; ++i) {
    for (int c = 0; c < 3; ++c) R_.add_diagonal_entry(6 * i + c, sd * a_[i]);
    for (int c = 3; c < 6; ++c) R_.add_diagonal_entry(6 * i + c, sd * (4.0 / 3.0) * a_[i] * a_[i] * a_[i]);
  }
  res_coeff_.resize(res_pair_.size());
  res_blocks_.resize(res_pair_.size());
  for (size_t s = 0; s < res_pair_.size(); ++s) {
    const Pair& p = pairs_[res_pair_[s]];
    const double ai = a_[p.i], aj = a_[p.j];
    if (p.contact != detail::kNoContact)
      res_coeff_[s] = detail::dashpot_resistance(ai, aj, beta_n_, beta_t_);
    else
      res_coeff_[s] = detail::lubrication_resistance(
          ai, aj, detail::lubrication_gap_factors(p.xi, cfg_.model.lub_regularization), tangential);
    res_blocks_[s] = detail::resistance_blocks(res_coeff_[s], p.n);
    R_.add_diagonal(p.i, res_blocks_[s].ii);
    R_.add_diagonal(p.j, res_blocks_[s].jj);
    R_.add_pair_block(res_block_[s], res_blocks_[s].ij);
  }
  t_assembly_ += since(t0);
}

namespace {

// Force on i of -R_dash . U_inf at unit rate (spec §4.6): the i force row applied to the affine
// velocities of the pair, with the Lees-Edwards offset for j.
detail::Vec3 dashpot_uinf_force(const detail::PairBlocks& b, const Pair& p, const detail::Vec3& xi,
                                const detail::Vec3& xj, double Lz) {
  Vec6 ui, uj;
  ui << xi.z(), 0, 0, 0, 0.5, 0;
  uj << xj.z() + p.m * Lz, 0, 0, 0, 0.5, 0;
  return -(b.ii.topRows<3>() * ui + b.ij.topRows<3>() * uj);
}

}  // namespace

Eigen::MatrixXd SimulationImpl::build_rhs() const {
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(6 * N_, 4);
  const ModelParams& m = cfg_.model;
  const bool repulsion_on = m.debye_length > 0 && m.repulsion_amplitude > 0;
  for (const Pair& p : pairs_) {
    const double ai = a_[p.i], aj = a_[p.j];
    if (p.contact != detail::kNoContact) {
      const double abar = 0.5 * (ai + aj);
      const Vec3 fn = detail::normal_spring_on_i(m.kn, abar, p.xi, p.n);
      const Vec3 ft = m.kt * abar * p.stretch;
      B.block<3, 1>(6 * p.i, 0) += fn + ft;
      B.block<3, 1>(6 * p.j, 0) -= fn + ft;
      const Vec3 nft = p.n.cross(ft);
      B.block<3, 1>(6 * p.i + 3, 0) += ai * nft;
      B.block<3, 1>(6 * p.j + 3, 0) += aj * nft;
    }
    if (repulsion_on) {
      const Vec3 f = detail::repulsion_on_i(m.repulsion_amplitude, m.debye_length, ai, aj,
                                            p.r - ai - aj, p.n);
      B.block<3, 1>(6 * p.i, 1) += f;
      B.block<3, 1>(6 * p.j, 1) -= f;
    }
  }
  for (size_t s = 0; s < res_pair_.size(); ++s) {
    const Pair& p = pairs_[res_pair_[s]];
    if (p.contact == detail::kNoContact) {
      Vec6 fi, fj;
      detail::rfe_forces(res_coeff_[s], p.n, Ehat_, fi, fj);
      B.block<6, 1>(6 * p.i, 2) += fi;
      B.block<6, 1>(6 * p.j, 2) += fj;
    } else {
      const Vec3 f = dashpot_uinf_force(res_blocks_[s], p, x_[p.i], x_[p.j], box_.Lz);
      B.block<3, 1>(6 * p.i, 3) += f;
      B.block<3, 1>(6 * p.j, 3) -= f;
      if (beta_t_ > 0) {
        const Vec3 nf = p.n.cross(f);
        B.block<3, 1>(6 * p.i + 3, 3) += a_[p.i] * nf;
        B.block<3, 1>(6 * p.j + 3, 3) += a_[p.j] * nf;
      }
    }
  }
  return B;
}

Status SimulationImpl::solve(bool split, detail::Solution& sol) {
  bool changed = false;
  assemble(&changed);
  std::string err;
  if (!solver_->factor(R_, changed, &err)) return Status::Error(err);
  auto t0 = Clock::now();
  const Eigen::MatrixXd B = build_rhs();
  t_assembly_ += since(t0);
  Eigen::VectorXd U0, U1;
  if (split) {
    if (!solver_->solve(B, sol.by_source, &err)) return Status::Error(err);
    U0 = sol.by_source.col(0) + sol.by_source.col(1);
    U1 = sol.by_source.col(2) + sol.by_source.col(3);
  } else {
    Eigen::MatrixXd B2(6 * N_, 2), X2;
    B2.col(0) = B.col(0) + B.col(1);
    B2.col(1) = B.col(2) + B.col(3);
    if (!solver_->solve(B2, X2, &err)) return Status::Error(err);
    U0 = X2.col(0);
    U1 = X2.col(1);
  }
  t0 = Clock::now();
  if (cfg_.control.mode == ControlMode::Stress) {
    const double V = box_.volume();
    const Mat3 S0 = (stress_gu(U0) + stress_dashpot(U0, 0) + stress_springs() + stress_repulsion()) / V;
    const Mat3 S1 = (stress_gu(U1) + stress_dashpot(U1, 1) + stress_me()) / V + 2 * kEta0 * Ehat_;
    const double s0 = 0.5 * (S0(0, 2) + S0(2, 0)), s1 = 0.5 * (S1(0, 2) + S1(2, 0));
    sol.rate = s1 != 0 ? (sigma_ - s0) / s1 : 1.0;
  } else {
    sol.rate = cfg_.control.value;
  }
  sol.U = U0 + sol.rate * U1;
  t_stress_ += since(t0);
  if (!sol.U.allFinite() || !std::isfinite(sol.rate))
    return Status::Error("non-finite velocities from the force balance at strain " +
                         std::to_string(strain_));
  return Status::Ok();
}

Mat3 SimulationImpl::stress_gu(const Eigen::VectorXd& U) const {
  Mat3 S = Mat3::Zero();
  const bool use_YH = cfg_.model.rotlet_stress == RotletStressCoefficient::YH;
  for (size_t s = 0; s < res_pair_.size(); ++s) {
    const Pair& p = pairs_[res_pair_[s]];
    if (p.contact != detail::kNoContact) continue;  // no stresslet at contact
    Mat3 si, sj;
    detail::gu_stresslets(res_coeff_[s], p.n, U.segment<6>(6 * p.i), U.segment<6>(6 * p.j), use_YH,
                          si, sj);
    S += si + sj;
  }
  return S;
}

Mat3 SimulationImpl::stress_me() const {
  Mat3 S = Mat3::Zero();
  for (size_t s = 0; s < res_pair_.size(); ++s) {
    const Pair& p = pairs_[res_pair_[s]];
    if (p.contact != detail::kNoContact) continue;
    S += detail::me_stresslet(res_coeff_[s], p.n, Ehat_);
  }
  return S;
}

Mat3 SimulationImpl::stress_dashpot(const Eigen::VectorXd& U, double rate) const {
  Mat3 S = Mat3::Zero();
  for (size_t s = 0; s < res_pair_.size(); ++s) {
    const Pair& p = pairs_[res_pair_[s]];
    if (p.contact == detail::kNoContact) continue;
    const auto& b = res_blocks_[s];
    Vec3 f = -(b.ii.topRows<3>() * U.segment<6>(6 * p.i) + b.ij.topRows<3>() * U.segment<6>(6 * p.j));
    if (rate != 0) f += rate * dashpot_uinf_force(b, p, x_[p.i], x_[p.j], box_.Lz);
    S += detail::sym_outer(p.rvec, f);
  }
  return S;
}

Mat3 SimulationImpl::stress_springs() const {
  Mat3 S = Mat3::Zero();
  const ModelParams& m = cfg_.model;
  for (const Pair& p : pairs_) {
    if (p.contact == detail::kNoContact) continue;
    const double abar = 0.5 * (a_[p.i] + a_[p.j]);
    const Vec3 f = detail::normal_spring_on_i(m.kn, abar, p.xi, p.n) + m.kt * abar * p.stretch;
    S += detail::sym_outer(p.rvec, f);
  }
  return S;
}

Mat3 SimulationImpl::stress_repulsion() const {
  Mat3 S = Mat3::Zero();
  const ModelParams& m = cfg_.model;
  if (!(m.debye_length > 0 && m.repulsion_amplitude > 0)) return S;
  for (const Pair& p : pairs_) {
    const double ai = a_[p.i], aj = a_[p.j];
    const Vec3 f = detail::repulsion_on_i(m.repulsion_amplitude, m.debye_length, ai, aj, p.r - ai - aj, p.n);
    S += detail::sym_outer(p.rvec, f);
  }
  return S;
}

void SimulationImpl::fill_sample(const detail::Solution& sol, Sample& out) const {
  const double V = box_.volume();
  const double g = sol.rate;
  const Eigen::MatrixXd& X = sol.by_source;
  const Mat3 contact = (stress_gu(X.col(0)) + stress_dashpot(sol.U, g) + stress_springs()) / V;
  const Mat3 dashpot = stress_gu(g * X.col(3)) / V;
  const Mat3 hydro = (stress_gu(g * X.col(2)) + g * stress_me()) / V + 2 * kEta0 * g * Ehat_;
  const Mat3 repulsion = (stress_gu(X.col(1)) + stress_repulsion()) / V;
  const Mat3 total = contact + dashpot + hydro + repulsion;
  auto xz = [](const Mat3& s) { return 0.5 * (s(0, 2) + s(2, 0)); };
  auto eta = [&](const Mat3& s) { return kSixPi * xz(s) / g; };
  out.strain = strain_;
  out.time = time_;
  out.shear_rate = g;
  out.shear_stress = kSixPi * xz(total);
  out.eta_r = eta(total);
  out.eta_hydro = eta(hydro);
  out.eta_contact = eta(contact);
  out.eta_repulsion = eta(repulsion);
  out.eta_dashpot = eta(dashpot);
  out.N1 = kSixPi * (total(0, 0) - total(2, 2)) / g;
  out.N2 = kSixPi * (total(2, 2) - total(1, 1)) / g;
  out.pressure = -kSixPi * total.trace() / 3;
  out.contact_pressure = -kSixPi * contact.trace() / 3;
  int contacts = 0, frictional = 0, sliding = 0;
  double min_gap = cfg_.model.lub_max_gap, max_stretch = 0;
  for (const Pair& p : pairs_) {
    min_gap = std::min(min_gap, p.xi);
    if (p.contact == detail::kNoContact) continue;
    ++contacts;
    if (cfg_.model.friction > 0) ++frictional;
    if (p.contact == detail::kSliding && cfg_.model.friction > 0) ++sliding;
    max_stretch = std::max(max_stretch, p.stretch.norm());
  }
  out.contacts_per_particle = 2.0 * contacts / N_;
  out.frictional_contacts_per_particle = 2.0 * frictional / N_;
  out.sliding_contacts_per_particle = 2.0 * sliding / N_;
  out.min_gap = min_gap;
  out.pairs = static_cast<double>(pairs_.size());
  out.max_tangential_stretch = max_stretch;
  double vmax = 0;
  for (int i = 0; i < N_; ++i) vmax = std::max(vmax, sol.U.segment<3>(6 * i).norm());
  out.max_velocity = vmax;
  out.dt = dt_count_ > 0 ? dt_sum_ / dt_count_ : dt_;
  out.steps = static_cast<double>(steps_);
  double sy[2] = {0, 0}, sz[2] = {0, 0};
  int cnt[2] = {0, 0};
  for (int i = 0; i < N_; ++i) {
    const int s = large_[i] ? 1 : 0;
    sy[s] += disp_[i].y() * disp_[i].y();
    sz[s] += disp_[i].z() * disp_[i].z();
    ++cnt[s];
  }
  out.msd_y_small = cnt[0] ? sy[0] / cnt[0] : 0;
  out.msd_z_small = cnt[0] ? sz[0] / cnt[0] : 0;
  out.msd_y_large = cnt[1] ? sy[1] / cnt[1] : 0;
  out.msd_z_large = cnt[1] ? sz[1] / cnt[1] : 0;
}

}  // namespace lfdem
