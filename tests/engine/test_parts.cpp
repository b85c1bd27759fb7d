// The assembly's two parts (Assembly::parts()), which the right-hand sides and stress control's
// sums split by on a team: they cover every pair and slot once, part 1's pairs lie after the
// split, the sums by parts add up to the whole, the one-pass control sums are the separate
// sums to the last bit, and the right-hand sides do not depend on the team.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "../bidisperse.hpp"
#include "assembly.hpp"
#include "lfdem/configuration.hpp"
#include "pair_laws.hpp"
#include "sim_state.hpp"
#include "stress.hpp"
#include "thread_team.hpp"

namespace {

using lfdem::detail::Assembly;
using lfdem::detail::kNoContact;
using lfdem::detail::Pair;
using lfdem::detail::ShearComponent;
using lfdem::detail::StressBySource;
using lfdem::detail::WholeTensor;

lfdem::RunConfig run_config() {
  lfdem::RunConfig cfg;
  cfg.control = {lfdem::ControlMode::Stress, 10};
  cfg.model.kn = 5000;
  cfg.model.kt = 2500;
  return cfg;
}

lfdem::Configuration packing() {
  return lfdem::test::bidisperse(300, 0.58, 1.4, 11);
}

// A dense packing in which every third pair is made a contact with a stretched spring (a
// generated configuration has none): dashpots and springs beside lubricated pairs in both parts.
struct System {
  explicit System(lfdem::detail::ThreadTeam* team = nullptr)
      : cfg(run_config()), state(lfdem::detail::state_from_configuration(cfg, packing())), assembly(cfg, team) {
    for (size_t k = 0; k < state.pairs.size(); k += 3) {
      Pair& p = state.pairs[k];
      p.contact = lfdem::detail::kStatic;
      p.stretch = 1e-3 * p.n.unitOrthogonal();
    }
    assembly.assemble(state.particles, state.pairs);
  }
  lfdem::RunConfig cfg;
  lfdem::detail::SimState state;
  Assembly assembly;
};

TEST(AssemblyParts, CoverEveryPairAndSlotOnceWithPartOneAfterTheSplit) {
  const System sys;
  const Assembly::Parts& parts = sys.assembly.parts();
  const std::vector<Pair>& pairs = sys.state.pairs;
  const std::vector<int>& slots = sys.assembly.resisting_pairs();
  ASSERT_GT(pairs.size(), 500u);
  EXPECT_EQ(parts.pair_begin[0], 0u);
  EXPECT_EQ(parts.pair_begin[2], pairs.size());
  EXPECT_EQ(parts.slot_begin[0], 0u);
  EXPECT_EQ(parts.slot_begin[2], slots.size());
  int contacts[2] = {0, 0}, lubricated[2] = {0, 0};
  for (int t = 0; t < 2; ++t) {
    EXPECT_LT(parts.pair_begin[t], parts.pair_begin[t + 1]) << "part " << t << " has no pairs";
    for (size_t k = parts.pair_begin[t]; k < parts.pair_begin[t + 1]; ++k)
      EXPECT_EQ(pairs[k].i >= parts.split, t == 1) << "pair " << k << " in part " << t;
    for (size_t s = parts.slot_begin[t]; s < parts.slot_begin[t + 1]; ++s) {
      const size_t k = static_cast<size_t>(slots[s]);
      EXPECT_TRUE(k >= parts.pair_begin[t] && k < parts.pair_begin[t + 1]) << "slot " << s;
      ++(pairs[k].contact != kNoContact ? contacts[t] : lubricated[t]);
    }
  }
  // Both kinds of slot in both parts, so that the sums below see every term in each.
  for (int t = 0; t < 2; ++t) {
    EXPECT_GT(contacts[t], 5) << "part " << t;
    EXPECT_GT(lubricated[t], 5) << "part " << t;
  }
}

template <class T>
double norm_of(const typename T::Type& v);
template <>
double norm_of<WholeTensor>(const WholeTensor::Type& v) { return v.norm(); }
template <>
double norm_of<ShearComponent>(const ShearComponent::Type& v) { return std::abs(v); }

template <class T>
void check_sums(const System& sys) {
  const int n6 = 6 * sys.state.particles.n;
  const Eigen::VectorXd U0 = Eigen::VectorXd::Random(n6), U1 = Eigen::VectorXd::Random(n6);
  const lfdem::ModelParams& m = sys.cfg.model;
  const StressBySource whole(m, sys.state.particles, sys.state.pairs, sys.assembly);
  const typename T::Type w0 =
      whole.gu<T>(U0) + whole.dashpot<T>(U0, 0) + whole.springs<T>() + whole.repulsion<T>();
  const typename T::Type w1 = whole.gu<T>(U1) + whole.dashpot<T>(U1, 1) + whole.me<T>();
  typename T::Type sum0 = T::zero(), sum1 = T::zero();
  for (int t = 0; t < 2; ++t) {
    const StressBySource part(m, sys.state.particles, sys.state.pairs, sys.assembly, t);
    typename T::Type s0, s1;
    part.control_sums<T>(U0, U1, s0, s1);
    // The one pass gives the separate sums of the same part exactly.
    EXPECT_TRUE(s0 == part.gu<T>(U0) + part.dashpot<T>(U0, 0) + part.springs<T>() + part.repulsion<T>())
        << "part " << t;
    EXPECT_TRUE(s1 == part.gu<T>(U1) + part.dashpot<T>(U1, 1) + part.me<T>()) << "part " << t;
    sum0 += s0;
    sum1 += s1;
  }
  // The parts add up to the whole, to rounding (the terms are summed in another grouping).
  EXPECT_LT(norm_of<T>(sum0 - w0), 1e-12 * norm_of<T>(w0));
  EXPECT_LT(norm_of<T>(sum1 - w1), 1e-12 * norm_of<T>(w1));
  EXPECT_GT(norm_of<T>(w0), 0);
  EXPECT_GT(norm_of<T>(w1), 0);
}

TEST(AssemblyParts, StressSumsByPartsAddUpAndTheOnePassSumsAreTheSeparateOnes) {
  const System sys;
  check_sums<WholeTensor>(sys);
  check_sums<ShearComponent>(sys);
}

TEST(AssemblyParts, RightHandSidesAreTheSameOnATeamOfTwo) {
  System one;
  lfdem::detail::ThreadTeam team(2);
  System two(&team);
  Eigen::MatrixXd B1, B2;
  // Twice each: the second call reuses the buffers of the first.
  for (int round = 0; round < 2; ++round) {
    one.assembly.build_rhs(one.state.particles, one.state.pairs, B1);
    two.assembly.build_rhs(two.state.particles, two.state.pairs, B2);
    ASSERT_EQ(B1.rows(), B2.rows());
    EXPECT_TRUE(B1 == B2) << "round " << round << ": largest difference " << (B1 - B2).cwiseAbs().maxCoeff();
  }
  // The springs' and repulsion's columns against their pair sums in list order: a part's
  // contributions lost or counted twice would show here.
  const lfdem::ModelParams& m = one.cfg.model;
  const std::vector<double>& a = one.state.particles.a;
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(B1.rows(), 2);
  for (const Pair& p : one.state.pairs) {
    const double ai = a[p.i], aj = a[p.j];
    if (p.contact != kNoContact) {
      const double abar = 0.5 * (ai + aj);
      const lfdem::detail::Vec3 ft = m.kt * abar * p.stretch;
      const lfdem::detail::Vec3 f = lfdem::detail::normal_spring_on_i(m.kn, abar, p.xi, p.n) + ft;
      R.block<3, 1>(6 * p.i, 0) += f;
      R.block<3, 1>(6 * p.j, 0) -= f;
      R.block<3, 1>(6 * p.i + 3, 0) += ai * p.n.cross(ft);
      R.block<3, 1>(6 * p.j + 3, 0) += aj * p.n.cross(ft);
    }
    const lfdem::detail::Vec3 f =
        lfdem::detail::repulsion_on_i(m.repulsion_amplitude, m.debye_length, ai, aj, p.r - ai - aj, p.n);
    R.block<3, 1>(6 * p.i, 1) += f;
    R.block<3, 1>(6 * p.j, 1) -= f;
  }
  EXPECT_LT((B1.leftCols(2) - R).norm(), 1e-12 * R.norm());
  // Every column has sources in both parts' rows.
  const int split_row = 6 * one.assembly.parts().split;
  for (int c = 0; c < 4; ++c) {
    EXPECT_GT(B1.col(c).head(split_row).norm(), 0) << "column " << c;
    EXPECT_GT(B1.col(c).tail(B1.rows() - split_row).norm(), 0) << "column " << c;
  }
}

}  // namespace
