// The two real logs of ../shared/data/motor-logs/ (PROVENANCE.md): results against the sanity ranges
// written there, and the SO_V5 trap (logging gaps over the rise of the up-steps) flagged, not fitted.
// The tests skip when shared/ is absent.
//
// What PROVENANCE.md's rough figures are, and how ours compare: they come from "a quick
// first-order-plus-dead-time fit per step". The measured responses are not exactly first order: the
// onset is rounded (SO_V5 down-steps reach their steepest slope ~40 ms after the command), so where
// the delay ends and the lag begins depends on the method. A least-squares fit (this one) puts a few
// ms more into the delay and less into T_m than reading the delay off the first visible deviation:
// SO_V5's steps alone give T_m 24.5..48 ms and delays 22..32 ms against the rough 29..52 and 14..26
// (first visible deviation 17..28 ms, then 63 % after another 29..47 ms, from the same data). The
// joint fit, which is what motor.yaml carries, is inside both ranges; that is what is checked here,
// together with the spread of the per-step time constants.
// The up-steps: at the first sample after each hole the speed has mostly not moved yet, where the
// falling-step model would be ~80 % done: the response starts when logging resumes, not at the
// logged command. Their rise constant and delay cannot be read from this log (the fast 7-10 ms
// figures of a gap-blind fit come from the rise after the hole, timed from the wrong instant).
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "io/motor_log.hpp"
#include "optimize/motor_identification.hpp"
#include "tests/test_data.hpp"

namespace quadtune {
namespace {

const char* kSoV5 = "data/motor-logs/SO_V5_TimeConstant_Test_2023-12-16_130840.csv";
const char* kLog258 = "data/motor-logs/LOG00258_motors_extract.csv";

TEST(RealMotorLogs, SoV5UpStepGapsAreFlaggedAndTheDownStepsFallInTheSanityRange) {
  const auto path = test::SharedPath(kSoV5);
  QUADTUNE_REQUIRE_SHARED_FILE(path);
  const quadtune::MotorLog log = quadtune::ReadMotorLog(path, {});
  EXPECT_EQ(log.format, "rcbenchmark");
  EXPECT_EQ(log.rows, 8409);
  EXPECT_EQ(log.speed_columns[0], "Motor Optical Speed (rad/s)");  // the electrical column is all zero
  EXPECT_EQ(log.command_unit, "dshot");
  const MotorIdentificationSummary s = IdentifyMotor(log.channels);
  ASSERT_EQ(s.steps.size(), 27u) << s.FullReport();
  EXPECT_NEAR(s.steps.front().step.step_times_s[0], 12.287, 0.001);
  EXPECT_NEAR(s.steps.back().step.step_times_s[0], 89.612, 0.001);
  int up = 0, up_with_gap = 0, down_used = 0;
  for (const StepResult& r : s.steps) {
    // The false 7-10 ms constants of a gap-blind fit never appear: every fitted constant is slower.
    if (r.fit.fitted) {
      EXPECT_GT(r.fit.time_constant_s.value, 0.020) << r.step.step_times_s[0];
    }
    if (r.step.rises) {
      ++up;
      EXPECT_FALSE(r.used) << r.step.step_times_s[0];  // gaps, or from a stopped motor
      EXPECT_FALSE(r.fit.fitted);
      if (r.step.quality.flags & kExcludeLoggingGap) {
        ++up_with_gap;
        EXPECT_GT(r.step.quality.gap_over_response.length_s, 0.08);
        EXPECT_NE(r.excluded_because.find("logging gap over the response"), std::string::npos);
      }
    } else {
      down_used += r.used;
    }
  }
  // What the samples after the holes show: the speed has hardly moved where a falling-step model
  // (delay 23 ms, T_m 43 ms) would be ~80 % done, i.e. the response starts only when logging resumes.
  // These steps cannot be fitted with the logged command time, whatever the fitter.
  int late = 0;
  for (const StepResult& r : s.steps) late += r.gap_checked && r.done_after_gap_measured < r.done_after_gap_model - 0.2;
  EXPECT_GE(late, 10);
  bool noted = false;
  for (const std::string& n : s.notes) noted |= n.find("does not start at the logged command time") != std::string::npos;
  EXPECT_TRUE(noted) << s.FullReport();
  EXPECT_EQ(up, 16);
  EXPECT_GE(up_with_gap, 13);  // PROVENANCE.md: 13 of the 16 up-steps have an 85-97 ms hole after the command
  EXPECT_EQ(down_used, 9);     // 11 down-steps, two of them to 0 (disarmed: coasting, not the model)
  ASSERT_TRUE(s.joint.fitted);
  EXPECT_EQ(s.joint.directions, "falling");
  // Sanity ranges of PROVENANCE.md for the down-steps: T_m 29-52 ms, delay 14-26 ms.
  EXPECT_GE(s.joint.time_constant_s.value, 0.029) << s.BriefReport();
  EXPECT_LE(s.joint.time_constant_s.value, 0.052) << s.BriefReport();
  EXPECT_GE(s.joint.delay_s.value, 0.014) << s.BriefReport();
  EXPECT_LE(s.joint.delay_s.value, 0.026) << s.BriefReport();
  const StepSpread t = s.TimeConstantSpread(false);
  EXPECT_EQ(t.steps, 9);
  EXPECT_GE(t.median, 0.029);
  EXPECT_LE(t.median, 0.052);
  EXPECT_LE(t.max, 0.052);
}

// The four motor pulses of the throw (1.44-1.89 s) with the log that follows the last one (its decay
// runs into the closed-loop flight, which starts 2 ms after its cut). One time constant per motor, as
// in PROVENANCE.md's per-motor figure: T_m 24-28 ms, delay 0-2 ms, k 2.5-2.8 rad/s per DShot unit.
TEST(RealMotorLogs, Log00258PulsesFallInTheSanityRange) {
  const auto path = test::SharedPath(kLog258);
  QUADTUNE_REQUIRE_SHARED_FILE(path);
  quadtune::MotorLogRequest request;
  request.format = "csv";
  request.time_column = "time_s";
  request.command_columns = {"motor[0]", "motor[1]", "motor[2]", "motor[3]"};
  request.speed_columns = {"omegaUnfiltered[0]", "omegaUnfiltered[1]", "omegaUnfiltered[2]", "omegaUnfiltered[3]"};
  request.command_unit = "dshot";
  request.speed_unit = "rad_s";
  request.start_s = 1.4;
  request.end_s = 2.1;
  const quadtune::MotorLog log = quadtune::ReadMotorLog(path, request);
  ASSERT_EQ(log.channels.size(), 4u);
  MotorIdentificationOptions options;
  options.separate_fall = false;
  const MotorIdentificationSummary s = IdentifyMotor(log.channels, options);
  ASSERT_TRUE(s.joint.fitted) << s.FullReport();
  int pulses = 0;
  for (const StepResult& r : s.steps) {
    EXPECT_TRUE(r.used) << r.excluded_because;
    if (std::fabs(r.step.throttle_to - (819.0 - 48.0) / 1999.0) < 1e-9) {
      ++pulses;
      const double k = r.fit.maps[0].slope_rad_s.value / 1999.0;
      EXPECT_GE(k, 2.5) << r.channel_name;
      EXPECT_LE(k, 2.8) << r.channel_name;
    }
  }
  EXPECT_EQ(pulses, 4);
  EXPECT_GE(s.joint.time_constant_s.value, 0.024) << s.BriefReport();
  EXPECT_LE(s.joint.time_constant_s.value, 0.028) << s.BriefReport();
  EXPECT_GE(s.joint.delay_s.value, 0.0) << s.BriefReport();
  EXPECT_LE(s.joint.delay_s.value, 0.002) << s.BriefReport();
  EXPECT_GE(s.map.slope_rad_s.value / 1999.0, 2.5);
  EXPECT_LE(s.map.slope_rad_s.value / 1999.0, 2.8);
  EXPECT_GT(s.joint.r_squared, 0.99);
  // The glitch on the first sample after each pulse starts (eRPM reads ~100 rad/s low) is an outlier.
  EXPECT_GE(s.joint.outliers, 4);
}

}  // namespace
}  // namespace quadtune
