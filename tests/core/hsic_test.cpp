// HSIC-PID rule base (paper Eqs. 16–18, docs/controllers.md §3.3): every characteristic state λ1..λ7 is reached
// by a crafted error sequence, maps to the mode of the chosen preset, and the output changes by
// exactly that mode's increment.
#include "core/hsic.hpp"

#include <array>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace quadtune {
namespace {

constexpr double kDt = 1e-3;

HsicParams Params(HsicPreset preset) {
  return {.kp = 20.0, .ki = 2.0, .kd = 0.01, .k1 = 2.0, .k2 = 0.5, .error_small_rad_s = 0.5,
          .error_large_rad_s = 5.0, .output_limit_rad_s2 = 1e6, .preset = preset};
}

struct Case {
  HsicState state;
  std::vector<double> errors;  // the last sample is the one classified
};

// Sequences start from the history e(−1) = e(−2) = 0.
const std::vector<Case> kCases = {
    {HsicState::k1, {0.1, 0.2, 0.3}},  // |e| ≤ M_min
    {HsicState::k2, {5.5, 6.0, 7.0}},  // |e| ≥ M_max, growing
    {HsicState::k3, {1.0, 2.0, 3.0}},  // mid, growing
    {HsicState::k4, {6.0, 7.0, 6.5}},  // large, decreasing, e(t−1) was a peak
    {HsicState::k5, {8.0, 7.0, 6.0}},  // large, decreasing, monotone
    {HsicState::k6, {2.0, 3.0, 2.5}},  // mid, decreasing, e(t−1) was a peak
    {HsicState::k7, {4.0, 3.0, 2.0}},  // mid, decreasing, monotone
};

double ExpectedIncrement(HsicMode mode, const HsicParams& p, const std::vector<double>& e) {
  const std::size_t n = e.size();
  const double e0 = e[n - 1], e1 = e[n - 2], e2 = e[n - 3];
  const double pid = p.kp * (e0 - e1) + p.ki * kDt * e0 + (p.kd / kDt) * (e0 - 2 * e1 + e2);
  // e_m: the last sample at which the slope of e changed sign, scanning from e(−1) = e(−2) = 0.
  double extremum = 0.0;
  std::vector<double> history = {0.0, 0.0};
  history.insert(history.end(), e.begin(), e.end());
  for (std::size_t i = 2; i < history.size(); ++i) {
    if ((history[i] - history[i - 1]) * (history[i - 1] - history[i - 2]) < 0.0) extremum = history[i - 1];
  }
  switch (mode) {
    case HsicMode::kHold: return 0.0;
    case HsicMode::kIncrementalPi: return p.kp * (e0 - e1) + p.ki * kDt * e0;
    case HsicMode::kStrongExtremum: return p.k1 * p.kp * extremum;
    case HsicMode::kInhibitedExtremum: return p.k2 * p.kp * extremum;
    case HsicMode::kIncrementalPid: return pid;
    case HsicMode::kAmplifiedPid: return p.k1 * pid;
  }
  return 0.0;
}

class HsicRuleTest : public ::testing::TestWithParam<HsicPreset> {};

TEST_P(HsicRuleTest, EveryStateIsReachedAndAppliesItsMode) {
  const HsicParams p = Params(GetParam());
  std::array<bool, 7> reached{};
  for (const Case& c : kCases) {
    Hsic hsic(p, kDt);
    double previous_u = 0.0, u = 0.0;
    std::uint64_t count_before = 0;
    for (double e : c.errors) {
      previous_u = u;
      count_before = hsic.state_counts()[static_cast<int>(c.state)];
      u = hsic.Update(e);
    }
    ASSERT_EQ(hsic.last_state(), c.state) << "λ" << static_cast<int>(c.state) + 1;
    const HsicMode mode = ModeForState(c.state, p.preset);
    EXPECT_EQ(hsic.last_mode(), mode);
    EXPECT_NEAR(u - previous_u, ExpectedIncrement(mode, p, c.errors), 1e-9) << "λ" << static_cast<int>(c.state) + 1;
    EXPECT_EQ(hsic.state_counts()[static_cast<int>(c.state)], count_before + 1);
    reached[static_cast<int>(c.state)] = true;
  }
  for (int i = 0; i < 7; ++i) EXPECT_TRUE(reached[i]) << "λ" << i + 1 << " never reached";
}

INSTANTIATE_TEST_SUITE_P(Presets, HsicRuleTest,
                         ::testing::Values(HsicPreset::kCanonical, HsicPreset::kPaperLiteral));

TEST(HsicStrategyTable, PresetsDifferOnlyInLambda4And5) {
  using S = HsicState;
  using M = HsicMode;
  const std::array<M, 7> canonical = {M::kIncrementalPi,  M::kAmplifiedPid, M::kIncrementalPid, M::kStrongExtremum,
                                      M::kHold,           M::kInhibitedExtremum, M::kHold};
  const std::array<M, 7> literal = {M::kIncrementalPi,  M::kAmplifiedPid, M::kIncrementalPid, M::kHold,
                                    M::kStrongExtremum, M::kInhibitedExtremum, M::kHold};
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(ModeForState(static_cast<S>(i), HsicPreset::kCanonical), canonical[i]);
    EXPECT_EQ(ModeForState(static_cast<S>(i), HsicPreset::kPaperLiteral), literal[i]);
  }
}

TEST(Hsic, SmallErrorModeIsAnIncrementalPiThatSumsToThePositionalPi) {
  // In λ1 only: Σ (Kp Δe + Ki dt e) = Kp e(n) + Ki dt Σ e  (γ2 is the incremental form of a PI).
  HsicParams p = Params(HsicPreset::kCanonical);
  Hsic hsic(p, kDt);
  double u = 0.0, sum = 0.0, e = 0.0;
  for (int i = 0; i < 200; ++i) {
    e = 0.4 * std::sin(0.01 * i);
    sum += e;
    u = hsic.Update(e);
    ASSERT_EQ(hsic.last_state(), HsicState::k1);
  }
  EXPECT_NEAR(u, p.kp * e + p.ki * kDt * sum, 1e-12);
}

TEST(Hsic, OutputIsClamped) {
  HsicParams p = Params(HsicPreset::kCanonical);
  p.output_limit_rad_s2 = 3.0;
  Hsic hsic(p, kDt);
  double u = 0.0;
  for (int i = 0; i < 10; ++i) u = hsic.Update(10.0 * (i + 1));
  EXPECT_EQ(u, 3.0);
}

}  // namespace
}  // namespace quadtune
