// Motor identification against logs made by the project's own plant with known T_rise, T_fall, τ
// (13.7 ms: a multiple of neither the plant step nor the sample interval), k and p, sampled unevenly
// with noise, glitches and holes: the fit must recover them within its stated 95 % intervals, and the
// intervals must be tight enough to be useful.
#include "optimize/motor_identification.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "tests/optimize/synthetic_motor_log.hpp"

namespace quadtune {
namespace {

using test::MakeSyntheticLog;
using test::SyntheticLogOptions;
using test::SyntheticMotor;

::testing::AssertionResult Covers(const Estimate& e, double truth, double max_half_width) {
  if (!e.has_interval) return ::testing::AssertionFailure() << "no interval (value " << e.value << ")";
  const double half = 0.5 * (e.upper_95 - e.lower_95);
  if (truth < e.lower_95 || truth > e.upper_95) {
    return ::testing::AssertionFailure() << "truth " << truth << " outside [" << e.lower_95 << ", " << e.upper_95
                                         << "] (value " << e.value << ")";
  }
  if (half > max_half_width) {
    return ::testing::AssertionFailure() << "interval [" << e.lower_95 << ", " << e.upper_95 << "] wider than +-"
                                         << max_half_width;
  }
  return ::testing::AssertionSuccess();
}

// One log is one draw: its errors are within three standard errors (99.7 %); the 95 % coverage itself
// is tested over twenty logs (IntervalsCoverTheTruthAtAboutTheirLevel).
::testing::AssertionResult Within3Se(const Estimate& e, double truth, double max_half_width) {
  if (!e.has_interval) return ::testing::AssertionFailure() << "no interval (value " << e.value << ")";
  if (std::fabs(e.value - truth) > 3.0 * e.standard_error) {
    return ::testing::AssertionFailure() << "value " << e.value << " is " << std::fabs(e.value - truth) / e.standard_error
                                         << " standard errors from the truth " << truth;
  }
  if (0.5 * (e.upper_95 - e.lower_95) > max_half_width) {
    return ::testing::AssertionFailure() << "interval [" << e.lower_95 << ", " << e.upper_95 << "] wider than +-"
                                         << max_half_width;
  }
  return ::testing::AssertionSuccess();
}

TEST(MotorIdentification, RecoversTheSimulatorsMotorWithinItsIntervals) {
  const SyntheticMotor truth;
  SyntheticLogOptions o;
  o.seed = 7;
  const MotorChannel log = MakeSyntheticLog(truth, o);
  const MotorIdentificationSummary s = IdentifyMotor({log});
  ASSERT_TRUE(s.joint.fitted) << s.joint.message;
  EXPECT_EQ(s.steps.size(), 12u);
  int used = 0;
  for (const StepResult& r : s.steps) used += r.used;
  EXPECT_EQ(used, 12) << s.FullReport();  // the quiet gaps are not over a response: kept
  EXPECT_TRUE(s.joint.separate_fall);
  EXPECT_EQ(s.joint.directions, "both");
  EXPECT_TRUE(Covers(s.joint.time_constant_s, truth.rise_s, 0.002)) << s.BriefReport();
  EXPECT_TRUE(Covers(s.joint.time_constant_fall_s, truth.fall_s, 0.002)) << s.BriefReport();
  EXPECT_TRUE(Covers(s.joint.delay_s, truth.delay_s, 0.001)) << s.BriefReport();
  EXPECT_TRUE(Covers(s.map.slope_rad_s, truth.slope_rad_s, 60.0)) << s.BriefReport();
  EXPECT_TRUE(Covers(s.map.offset_rad_s, truth.offset_rad_s, 40.0)) << s.BriefReport();
  EXPECT_LT(s.map.max_deviation_rad_s, 20.0);  // the true map is a line
  // White noise: residuals nearly uncorrelated, so the intervals are hardly widened; the fit
  // explains the data down to the noise (robust σ ≈ 5 rad/s; the RMSE also carries the four 400 rad/s
  // glitches, √(5² + 4·400²/1400) ≈ 22 rad/s at most).
  EXPECT_LT(s.joint.interval_inflation, 1.3);
  EXPECT_NEAR(s.joint.noise_rad_s, o.noise_rad_s, 1.5);
  EXPECT_LT(s.joint.rmse_rad_s, 22.0);
  EXPECT_GT(s.joint.r_squared, 0.9995);
  EXPECT_GE(s.joint.outliers, 2);  // the glitches are seen as outliers and down-weighted
  // Each step alone: one time constant from one direction, its interval covering the truth.
  int covered = 0;
  for (const StepResult& r : s.steps) {
    ASSERT_TRUE(r.fit.fitted) << r.fit.message;
    ASSERT_FALSE(r.fit.separate_fall);
    const double t = r.step.rises ? truth.rise_s : truth.fall_s;
    covered += Covers(r.fit.time_constant_s, t, 0.006) && Covers(r.fit.delay_s, truth.delay_s, 0.003);
  }
  EXPECT_GE(covered, 10) << s.FullReport();  // 95 % intervals: 12 of 12 expected, 10 allowed
  const MotorModel m = s.Model();
  EXPECT_DOUBLE_EQ(m.time_constant_s, s.joint.time_constant_s.value);
  EXPECT_DOUBLE_EQ(m.time_constant_fall_s, s.joint.time_constant_fall_s.value);
  EXPECT_GT(m.speed_max_rad_s, m.speed_min_rad_s);
}

// The 95 % intervals mean what they say: over independent logs they cover the truth about 95 % of the
// time (a fit that reported white-noise intervals on correlated residuals, or no t correction, would
// fall short; absurdly wide intervals would be caught by the half-width bounds above).
TEST(MotorIdentification, IntervalsCoverTheTruthAtAboutTheirLevel) {
  const SyntheticMotor truth;
  int covered_rise = 0, covered_fall = 0, covered_delay = 0;
  double z2_rise = 0.0, z2_delay = 0.0;
  const int runs = 20;
  for (int seed = 100; seed < 100 + runs; ++seed) {
    SyntheticLogOptions o;
    o.seed = static_cast<std::uint64_t>(seed);
    o.steps = 6;
    o.glitches = 0;
    const MotorIdentificationSummary s = IdentifyMotor({MakeSyntheticLog(truth, o)});
    ASSERT_TRUE(s.joint.fitted);
    covered_rise += Covers(s.joint.time_constant_s, truth.rise_s, 1.0);
    covered_fall += Covers(s.joint.time_constant_fall_s, truth.fall_s, 1.0);
    covered_delay += Covers(s.joint.delay_s, truth.delay_s, 1.0);
    z2_rise += std::pow((s.joint.time_constant_s.value - truth.rise_s) / s.joint.time_constant_s.standard_error, 2);
    z2_delay += std::pow((s.joint.delay_s.value - truth.delay_s) / s.joint.delay_s.standard_error, 2);
  }
  // The standard errors are the size of the errors: rms(error / standard error) near 1 (too wide
  // intervals would give ≪ 1, too narrow ≫ 1).
  EXPECT_NEAR(std::sqrt(z2_rise / runs), 1.0, 0.4);
  EXPECT_NEAR(std::sqrt(z2_delay / runs), 1.0, 0.4);
  // 19 of 20 expected; binomial(20, 0.95) gives ≥ 17 with 98 % probability.
  EXPECT_GE(covered_rise, 17);
  EXPECT_GE(covered_fall, 17);
  EXPECT_GE(covered_delay, 17);
}

TEST(MotorIdentification, OneTimeConstantWhenAskedOrWhenTheMotorIsSymmetric) {
  SyntheticMotor truth;
  truth.fall_s = truth.rise_s;
  SyntheticLogOptions o;
  o.seed = 3;
  MotorIdentificationOptions options;
  options.separate_fall = false;
  const MotorIdentificationSummary s = IdentifyMotor({MakeSyntheticLog(truth, o)}, options);
  ASSERT_TRUE(s.joint.fitted);
  EXPECT_FALSE(s.joint.separate_fall);
  EXPECT_TRUE(Within3Se(s.joint.time_constant_s, truth.rise_s, 0.0015)) << s.BriefReport();
  EXPECT_TRUE(Within3Se(s.joint.delay_s, truth.delay_s, 0.001)) << s.BriefReport();
  EXPECT_EQ(s.Model().time_constant_fall_s, 0.0);  // "same as time_constant_s" in the airframe
}

// The SO_V5 trap in synthetic form: a 90 ms hole 8 ms after every up-step. Those steps must be
// flagged and left out (never fitted); the down-steps alone still give the fall constant and delay.
TEST(MotorIdentification, StepsWithAGapOverTheRiseAreFlaggedAndLeftOut) {
  const SyntheticMotor truth;
  SyntheticLogOptions o;
  o.seed = 11;
  o.rise_gaps = 6;  // all six up-steps of twelve
  o.quiet_gaps = 0;
  const MotorIdentificationSummary s = IdentifyMotor({MakeSyntheticLog(truth, o)});
  ASSERT_TRUE(s.joint.fitted) << s.joint.message;
  int flagged = 0;
  for (const StepResult& r : s.steps) {
    if (r.step.rises) {
      EXPECT_TRUE(r.step.quality.flags & kExcludeLoggingGap) << r.step.step_times_s[0];
      EXPECT_FALSE(r.used);
      EXPECT_FALSE(r.fit.fitted);
      EXPECT_TRUE(r.fitted_rad_s.empty());
      EXPECT_NE(r.excluded_because.find("logging gap over the response"), std::string::npos) << r.excluded_because;
      EXPECT_NEAR(r.step.quality.gap_over_response.length_s, o.gap_s, 0.011);
      EXPECT_FALSE(r.joint_rad_s.empty());  // the prediction for the plot
      ++flagged;
    } else {
      EXPECT_TRUE(r.used);
    }
  }
  EXPECT_EQ(flagged, 6);
  EXPECT_EQ(s.joint.directions, "falling");
  EXPECT_FALSE(s.joint.separate_fall);
  EXPECT_TRUE(Within3Se(s.joint.time_constant_s, truth.fall_s, 0.003)) << s.BriefReport();
  EXPECT_TRUE(Within3Se(s.joint.delay_s, truth.delay_s, 0.0015)) << s.BriefReport();
  const std::string report = s.FullReport();
  EXPECT_NE(report.find("EXCLUDED: logging gap over the response ("), std::string::npos) << report;
  EXPECT_NE(report.find("only falling steps were usable"), std::string::npos) << report;
}

TEST(MotorIdentification, SeveralMotorsShareOneModel) {
  const SyntheticMotor truth;
  std::vector<MotorChannel> motors;
  for (int m = 0; m < 3; ++m) {
    SyntheticLogOptions o;
    o.seed = 50 + m;
    o.steps = 4;
    motors.push_back(MakeSyntheticLog(truth, o));
    motors.back().name = "motor " + std::to_string(m);
  }
  const MotorIdentificationSummary s = IdentifyMotor(motors);
  ASSERT_TRUE(s.joint.fitted);
  EXPECT_EQ(s.steps.size(), 12u);
  EXPECT_EQ(s.steps.front().channel_name, "motor 0");
  EXPECT_EQ(s.steps.back().step.channel, 2);
  EXPECT_TRUE(Within3Se(s.joint.time_constant_s, truth.rise_s, 0.002));
  EXPECT_TRUE(Within3Se(s.joint.time_constant_fall_s, truth.fall_s, 0.002));
  EXPECT_TRUE(Within3Se(s.joint.delay_s, truth.delay_s, 0.001));
}

TEST(MotorIdentification, ASharedThrottleMapIsTheMapItself) {
  const SyntheticMotor truth;
  SyntheticLogOptions o;
  o.seed = 21;
  MotorIdentificationOptions options;
  options.shared_throttle_map = true;
  const MotorIdentificationSummary s = IdentifyMotor({MakeSyntheticLog(truth, o)}, options);
  ASSERT_TRUE(s.joint.fitted);
  ASSERT_EQ(s.joint.maps.size(), 1u);
  EXPECT_TRUE(Within3Se(s.map.slope_rad_s, truth.slope_rad_s, 30.0)) << s.BriefReport();
  EXPECT_TRUE(Within3Se(s.map.offset_rad_s, truth.offset_rad_s, 20.0)) << s.BriefReport();
  EXPECT_TRUE(Within3Se(s.joint.time_constant_s, truth.rise_s, 0.002));
}

TEST(MotorIdentification, RobustLossKeepsGlitchesFromBiasingTheFit) {
  const SyntheticMotor truth;
  SyntheticLogOptions o;
  o.seed = 5;
  o.glitches = 30;
  o.glitch_rad_s = 800.0;
  const MotorChannel log = MakeSyntheticLog(truth, o);
  const MotorIdentificationSummary huber = IdentifyMotor({log});
  MotorIdentificationOptions cauchy_options;
  cauchy_options.loss = RobustLoss::kCauchy;
  const MotorIdentificationSummary cauchy = IdentifyMotor({log}, cauchy_options);
  for (const MotorIdentificationSummary* s : {&huber, &cauchy}) {
    ASSERT_TRUE(s->joint.fitted);
    EXPECT_TRUE(Within3Se(s->joint.time_constant_s, truth.rise_s, 0.003)) << s->BriefReport();
    EXPECT_TRUE(Within3Se(s->joint.delay_s, truth.delay_s, 0.0015)) << s->BriefReport();
    EXPECT_GE(s->joint.outliers, 25);
  }
}

TEST(MotorIdentification, FewerThanTwoStepsIsAnError) {
  MotorChannel flat;
  flat.name = "flat";
  for (int i = 0; i < 100; ++i) {
    flat.time_s.push_back(0.01 * i);
    flat.throttle.push_back(i < 50 ? 0.2 : 0.5);  // one step only
    flat.speed_rad_s.push_back(1000.0);
  }
  try {
    (void)IdentifyMotor({flat});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected at least two command steps"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("found 1"), std::string::npos) << e.what();
  }
}

// A glitch beyond the physical limits (motor_steps.hpp) is refused before any fit: fitted, one 1e308 speed
// gave RMSE inf and a slope of -3.8e305, one 1e308 throttle a Ceres "ParameterBlock ... invalid value".
TEST(MotorIdentification, SamplesBeyondThePhysicalLimitsAreRefusedBeforeTheFit) {
  const MotorChannel log = MakeSyntheticLog({}, SyntheticLogOptions{});
  const std::size_t k = log.time_s.size() / 2;
  for (const auto& [values, value, expected] :
       std::vector<std::tuple<std::vector<double> MotorChannel::*, double, std::string>>{
           {&MotorChannel::speed_rad_s, 1e308, "synthetic: expected rotor speeds within +-100000 rad/s, found 1e+308 at sample "},
           {&MotorChannel::speed_rad_s, -1.5e5, "synthetic: expected rotor speeds within +-100000 rad/s, found -150000 at sample "},
           {&MotorChannel::throttle, 1e308, "synthetic: expected throttles within [-1, 2], found 1e+308 at sample "},
           {&MotorChannel::throttle, -3.0, "synthetic: expected throttles within [-1, 2], found -3 at sample "}}) {
    MotorChannel glitch = log;
    (glitch.*values)[k] = value;
    try {
      (void)IdentifyMotor({glitch});
      ADD_FAILURE() << "expected std::invalid_argument for " << value;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), expected + std::to_string(k)) << e.what();
    }
  }
  MotorChannel edge = log;  // the limits themselves are samples
  edge.speed_rad_s[k] = 1e5;
  edge.throttle[k] = 2.0;
  edge.throttle[k + 1] = -1.0;
  EXPECT_NO_THROW((void)DetectMotorSteps({edge}, {}));
}

TEST(MotorIdentification, EveryStepExcludedGivesNoJointFitAndSaysWhy) {
  MotorChannel stopped;
  stopped.name = "stopped";
  for (int i = 0; i < 300; ++i) {
    stopped.time_s.push_back(0.01 * i);
    stopped.throttle.push_back((i / 100) % 2 == 1 ? 0.5 : 0.0);
    stopped.driven.push_back((i / 100) % 2 == 1);
    stopped.speed_rad_s.push_back((i / 100) % 2 == 1 ? 1000.0 : 0.0);
  }
  const MotorIdentificationSummary s = IdentifyMotor({stopped});
  EXPECT_FALSE(s.joint.fitted);
  EXPECT_FALSE(s.usable());
  EXPECT_NE(s.joint.message.find("no usable step"), std::string::npos);
  for (const StepResult& r : s.steps) {
    EXPECT_NE(r.excluded_because.find("command disarms the motor"), std::string::npos) << r.excluded_because;
  }
  EXPECT_NE(s.BriefReport().find("no joint fit"), std::string::npos);
}

TEST(MotorIdentification, OptionsAreChecked) {
  // The message of the first option out of range, or "" when all are in range.
  auto error_of = [](const MotorIdentificationOptions& options) -> std::string {
    try {
      options.Validate();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  MotorIdentificationOptions o;
  EXPECT_EQ(error_of(o), "");
  o.delay_max_s = -1.0;
  EXPECT_NE(error_of(o).find("delay_max_s"), std::string::npos);
  o = {};
  o.steps.step_threshold = 0.0;
  EXPECT_NE(error_of(o).find("step_threshold"), std::string::npos);
  EXPECT_THROW((void)IdentifyMotor({}, o), std::invalid_argument);
}

TEST(MotorIdentification, StudentTQuantile) {
  EXPECT_DOUBLE_EQ(StudentT95(1), 12.706);
  EXPECT_DOUBLE_EQ(StudentT95(10), 2.228);
  EXPECT_NEAR(StudentT95(20), 2.086, 1e-3);
  EXPECT_NEAR(StudentT95(60), 2.000, 1e-3);
  EXPECT_NEAR(StudentT95(1000000), 1.960, 1e-3);
}

}  // namespace
}  // namespace quadtune
