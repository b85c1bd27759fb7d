// The stopping rule: fixed-strain runs stop at their strain; `until` runs never before it, then
// at the first row whose steady-state η_r has a plateau and a small enough relative error, or at
// max_strain. Series are synthetic (seeded), rows every 0.01 strain as the engine writes them.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "lfdem/analysis/steady_state.hpp"
#include "lfdem/analysis/stop_rule.hpp"

namespace lfdem::analysis {
namespace {

constexpr double kEvery = 0.01;

struct Series {
  std::vector<double> strain;
  std::vector<double> eta;
};

// rows: strain k*every (k = 0..rows-1), eta = mean + AR(1) noise (phi, innovation sd).
Series ar1_series(std::size_t rows, double mean, double phi, double sd, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sd);
  Series s;
  double x = 0;
  for (std::size_t k = 0; k < rows; ++k) {
    x = phi * x + noise(rng);
    s.strain.push_back(static_cast<double>(k) * kEvery);
    s.eta.push_back(mean + x);
  }
  return s;
}

// Feeds a tracker row by row; returns the index of the first row that is not kContinue
// (rows.size() if none) and sets `why`.
std::size_t first_stop(const StopRule& rule, const Series& s, StopDecision& why) {
  StopTracker t(rule);
  for (std::size_t k = 0; k < s.strain.size(); ++k) {
    why = t.add(s.strain[k], s.eta[k]);
    if (why != StopDecision::kContinue) return k;
  }
  return s.strain.size();
}

// The rule's "converged" condition evaluated directly on the first k+1 rows.
bool converged_at(const Series& s, std::size_t k, double discard, double rel_error) {
  const std::vector<double> st(s.strain.begin(), s.strain.begin() + k + 1);
  const std::vector<double> et(s.eta.begin(), s.eta.begin() + k + 1);
  const SteadyEstimate e = steady_estimate(st, et, discard);
  return e.plateau && e.relative_error() <= rel_error;
}

TEST(StopRule, NamesAreTheResultVocabulary) {
  EXPECT_STREQ(stop_decision_name(StopDecision::kConverged), "converged");
  EXPECT_STREQ(stop_decision_name(StopDecision::kMaxStrain), "max_strain");
  EXPECT_STREQ(stop_decision_name(StopDecision::kStrain), "strain");
  EXPECT_STREQ(stop_decision_name(StopDecision::kContinue), "continue");
}

TEST(StopRule, WithoutUntilStopsAtTheStrainDespiteRounding) {
  StopRule rule;
  rule.strain = 0.3;
  EXPECT_EQ(rule.engine_target(), 0.3);
  EXPECT_EQ(decide_stop(rule, {}, {}), StopDecision::kContinue);
  EXPECT_EQ(decide_stop(rule, {0.0, 0.29}, {1, 1}), StopDecision::kContinue);
  // 3 * 0.1 and 0.1 + 0.2 are 0.30000000000000004; 0.29999999999 is short by a rounding.
  EXPECT_EQ(decide_stop(rule, {0.0, 3 * 0.1}, {1, 1}), StopDecision::kStrain);
  EXPECT_EQ(decide_stop(rule, {0.0, 0.3 - 1e-13}, {1, 1}), StopDecision::kStrain);
  EXPECT_EQ(decide_stop(rule, {0.0, 0.3 - 1e-6}, {1, 1}), StopDecision::kContinue);
  // Only the last row is judged, and the shorter vector bounds the rows.
  EXPECT_EQ(decide_stop(rule, {0.0, 0.3, 0.31}, {1, 1}), StopDecision::kStrain);
}

TEST(StopRule, ConvergesAtTheFirstRowMeetingThePlateauAndError) {
  const Series s = ar1_series(4000, 10.0, 0.5, 0.5, 11);
  StopRule rule;
  rule.strain = 0.5;
  rule.discard_strain = 0.2;
  rule.until = Until{0.01, 39.0};
  EXPECT_EQ(rule.engine_target(), 39.0);
  StopDecision why = StopDecision::kContinue;
  const std::size_t k = first_stop(rule, s, why);
  ASSERT_EQ(why, StopDecision::kConverged) << "row " << k;
  EXPECT_GE(s.strain[k], 0.5 - 1e-12);
  EXPECT_LT(s.strain[k], 39.0);
  EXPECT_TRUE(converged_at(s, k, 0.2, 0.01));
  // No earlier row at strain >= 0.5 met the condition.
  for (std::size_t j = 50; j < k; ++j) EXPECT_FALSE(converged_at(s, j, 0.2, 0.01)) << "row " << j;
  // decide_stop on the same prefix agrees with the tracker.
  const std::vector<double> st(s.strain.begin(), s.strain.begin() + k + 1);
  const std::vector<double> et(s.eta.begin(), s.eta.begin() + k + 1);
  EXPECT_EQ(decide_stop(rule, st, et), StopDecision::kConverged);
}

TEST(StopRule, RestoredTrackerContinuesLikeAnUninterruptedOne) {
  const Series s = ar1_series(4000, 10.0, 0.5, 0.5, 18);
  StopRule rule;
  rule.strain = 0.5;
  rule.discard_strain = 0.2;
  rule.until = Until{0.003, 39.0};
  StopDecision why = StopDecision::kContinue;
  const std::size_t k = first_stop(rule, s, why);
  ASSERT_EQ(why, StopDecision::kConverged);
  ASSERT_GT(k, 200u);
  // Resume half-way: the tracker is rebuilt from the rows so far, then fed the rest.
  StopTracker t(rule);
  const std::size_t cut = k / 2;
  EXPECT_EQ(t.restore({s.strain.begin(), s.strain.begin() + cut + 1},
                      {s.eta.begin(), s.eta.begin() + cut + 1}),
            StopDecision::kContinue);
  EXPECT_EQ(t.rows(), cut + 1);
  std::size_t j = cut + 1;
  while (j < s.strain.size() && t.add(s.strain[j], s.eta[j]) == StopDecision::kContinue) ++j;
  EXPECT_EQ(j, k);
  EXPECT_EQ(t.decision(), StopDecision::kConverged);
  // Restoring the whole prefix up to the stop decides the same; lengths beyond the shorter
  // vector are ignored.
  StopTracker u(rule);
  std::vector<double> eta_prefix(s.eta.begin(), s.eta.begin() + k + 1);
  EXPECT_EQ(u.restore(s.strain, eta_prefix), StopDecision::kConverged);
  EXPECT_EQ(u.rows(), k + 1);
  EXPECT_EQ(u.estimate().samples, t.estimate().samples);
  EXPECT_EQ(u.estimate().mean, t.estimate().mean);
}

TEST(StopRule, NeverStopsBeforeTheStrainEvenWhenConverged) {
  const Series s = ar1_series(3000, 10.0, 0.0, 0.1, 12);
  StopRule loose;
  loose.until = Until{0.5, 29.0};  // met as soon as there are blocks
  loose.strain = 0.0;
  StopDecision why = StopDecision::kContinue;
  const std::size_t early = first_stop(loose, s, why);
  ASSERT_EQ(why, StopDecision::kConverged);
  StopRule late = loose;
  late.strain = 12.0;
  const std::size_t k = first_stop(late, s, why);
  ASSERT_EQ(why, StopDecision::kConverged);
  EXPECT_LT(s.strain[early], 1.0);
  EXPECT_NEAR(s.strain[k], 12.0, 1e-9);  // converged already, so the first row at 12
}

TEST(StopRule, HitsMaxStrainWhenTheErrorStaysLarge) {
  const Series s = ar1_series(3000, 10.0, 0.9, 2.0, 13);
  StopRule rule;
  rule.strain = 5.0;
  rule.until = Until{1e-4, 20.0};
  StopDecision why = StopDecision::kContinue;
  const std::size_t k = first_stop(rule, s, why);
  ASSERT_EQ(why, StopDecision::kMaxStrain);
  EXPECT_NEAR(s.strain[k], 20.0, 1e-9);
}

TEST(StopRule, ConvergedAtMaxStrainSaysConverged) {
  const Series s = ar1_series(2001, 10.0, 0.0, 0.1, 14);
  StopRule rule;
  rule.strain = 20.0;
  rule.until = Until{0.5, 20.0};
  EXPECT_EQ(decide_stop(rule, s.strain, s.eta), StopDecision::kConverged);
}

TEST(StopRule, TheTransientBeforeDiscardStrainIsLeftOut) {
  // A decaying start-up transient (eta from 60 down to 10 over strain 2) followed by weak noise.
  Series s = ar1_series(2000, 10.0, 0.3, 0.2, 15);
  for (std::size_t k = 0; k < s.eta.size(); ++k)
    if (s.strain[k] < 2.0) s.eta[k] += 50.0 * (1 - s.strain[k] / 2.0);
  StopRule rule;
  rule.strain = 3.0;
  rule.until = Until{0.003, 19.99};
  rule.discard_strain = 2.0;
  StopDecision why = StopDecision::kContinue;
  const std::size_t k = first_stop(rule, s, why);
  EXPECT_EQ(why, StopDecision::kConverged);
  // Keeping the transient in the window (discard 0) stops later or not at all.
  StopRule keep = rule;
  keep.discard_strain = 0.0;
  StopDecision why_keep = StopDecision::kContinue;
  const std::size_t k_keep = first_stop(keep, s, why_keep);
  EXPECT_TRUE(why_keep == StopDecision::kMaxStrain || k_keep > k)
      << stop_decision_name(why_keep) << " at row " << k_keep << " vs " << k;
}

TEST(StopRule, NoPlateauMeansNoConvergence) {
  // A slow AR(1) over few rows: small relative error (large mean) but blocks still correlated.
  const Series s = ar1_series(200, 1000.0, 0.995, 1.0, 16);
  StopRule rule;
  rule.strain = 0.0;
  rule.until = Until{0.05, 100.0};
  std::size_t witnesses = 0;
  StopTracker t(rule);
  for (std::size_t k = 0; k < s.strain.size(); ++k) {
    const StopDecision d = t.add(s.strain[k], s.eta[k]);
    const std::vector<double> st(s.strain.begin(), s.strain.begin() + k + 1);
    const std::vector<double> et(s.eta.begin(), s.eta.begin() + k + 1);
    const SteadyEstimate e = steady_estimate(st, et, 0.0);
    if (e.has_error() && e.relative_error() <= 0.05 && !e.plateau) {
      ++witnesses;
      EXPECT_EQ(d, StopDecision::kContinue) << "row " << k;
    }
  }
  ASSERT_GT(witnesses, 0u) << "the series never had a small error without a plateau";
}

TEST(StopRule, AZeroMeanNeverConverges) {
  Series s = ar1_series(1001, 0.0, 0.0, 0.0, 17);  // all zeros
  StopRule rule;
  rule.strain = 1.0;
  rule.until = Until{0.9, 10.0};
  StopDecision why = StopDecision::kContinue;
  const std::size_t k = first_stop(rule, s, why);
  EXPECT_EQ(why, StopDecision::kMaxStrain);
  EXPECT_EQ(k, 1000u);
}

}  // namespace
}  // namespace lfdem::analysis
