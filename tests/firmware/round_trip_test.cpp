// Round trip: the exported PX4 and ArduPilot values, written to the firmware's file, read back and
// loaded into a simulator controller that computes the firmware's own form from those parameters
// (core/px4_form_controller, core/ardupilot_form_controller), fly the same step as the simulator's cascade
// from hover. Bound: max position difference below 1 % of the step over 10 s.
//
// The requirement: gains made in the firmware's thrust form (velocity_pid.thrust_form, core/velocity_loop)
// and inside its documented ranges (exported without --clamp) reproduce the tuned (1, 1, 1) m step:
//  * PX4: configs/gains/cascade_px4_x500.yaml (thrust_form px4, PX4's defaults) on the x500 with its
//    motor lag and delay, loops at 50/250/500 Hz: see px4_form_step_xyz below (figures printed), and the
//    TUNED configs/gains/cascade_px4_x500_tuned.yaml, whose steps saturate (px4_tuned_step_xyz).
//  * ArduPilot: configs/gains/cascade_paper_table1_ardupilot.yaml (thrust_form ardupilot, rate ki 6 so
//    that ATC_RAT_RLL/PIT_I is representable) on the paper airframe: ardupilot_form_step_xyz; and the
//    TUNED configs/gains/cascade_paper_table1_ardupilot_tuned.yaml (ardupilot_tuned_step_xyz).
//
// With the paper's form (cascade_paper_table1.yaml, thrust_form paper_eq20) the firmware flies differently,
// which is what `quadtune export` warns about: the tests print the figures, and docs/firmware.md §4.1 says
// where each difference comes from.
#include <iostream>

#include <gtest/gtest.h>

#include "io/airframe_file.hpp"
#include "firmware/ardupilot_file.hpp"
#include "firmware/ardupilot_form.hpp"
#include "firmware/round_trip_check.hpp"
#include "firmware/px4_file.hpp"
#include "firmware/px4_form.hpp"
#include "io/gains_file.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/test_data.hpp"

namespace quadtune::app {
namespace {

using test::ScratchDir;
using test::WriteFile;

constexpr double kBound_m = 0.01;  // 1 % of the 1 m step

std::filesystem::path Config(const std::string& relative) { return quadtune::test::SourceDir() / "configs" / relative; }

class ExportRoundTrip : public ::testing::Test {
 protected:
  ExportRoundTrip() : ExportRoundTrip("airframes/paper_table1.yaml", "gains/cascade_paper_table1.yaml") {}
  ExportRoundTrip(const std::string& airframe, const std::string& gains)
      : airframe_(LoadAirframe(Config(airframe))),
        gains_(std::get<CascadeParams>(LoadGains(Config(gains), "cascade", &airframe_))) {}

  // The exported values as the firmware would load them: written, then read back from the file.
  Px4Parameters Px4FromFile(bool clamp, bool enforce = false) {
    Px4Conversion c = ConvertToPx4(gains_, airframe_);
    if (clamp || enforce) EnforceRanges(c.plan, clamp);
    const auto path = WriteFile(dir_ / "x.params", Px4FileText(c.plan, source_, {}));
    return Px4ParametersFromValues(Values(ReadPx4Current(path)));
  }
  ArduPilotParameters ArduPilotFromFile(bool clamp, bool enforce = false) {
    ArduPilotConversion c = ConvertToArduPilot(gains_, airframe_);
    if (clamp || enforce) EnforceRanges(c.plan, clamp);
    const auto path = WriteFile(dir_ / "x.param", ArduPilotFileText(c.plan, source_));
    return ArduPilotParametersFromValues(Values(ReadArduPilotCurrent(path)));
  }
  static std::map<std::string, double, std::less<>> Values(const CurrentFile& f) {
    std::map<std::string, double, std::less<>> v;
    for (const CurrentParameter& p : f.parameters) v[p.name] = p.value;
    return v;
  }
  template <class Form>
  StepComparison Compare(Form& form, const Eigen::Vector3d& step, const std::string& what) {
    const StepComparison c = CompareStep(airframe_, gains_, form, step);
    const Eigen::Vector3d mm = 1e3 * c.max_difference_m;
    std::cout << "[ figures  ] " << what << ": max |dp| " << 1e3 * c.max_m << " mm at t = " << c.at_s << " s (x "
              << mm.x() << ", y " << mm.y() << ", z " << mm.z() << " mm)\n";
    RecordProperty(what, std::to_string(c.max_m));
    EXPECT_FALSE(c.diverged) << what;
    return c;
  }

  ScratchDir dir_;
  Airframe airframe_;
  CascadeParams gains_;
  // The (1, 1, 1) step with the gains' own thrust form; `clamp` false: EnforceRanges refuses (throws)
  // any value outside the firmware's documented ranges.
  template <class Form>
  double ThreeAxisStep(const Eigen::Vector3d& step, const std::string& what) {
    Form form = MakeForm<Form>();
    return Compare(form, step, what).max_m;
  }
  template <class Form>
  Form MakeForm() {
    if constexpr (std::is_same_v<Form, Px4FormController>) {
      return Px4FormController(airframe_, Px4FromFile(false, true), gains_.loop_rates_hz);
    } else {
      return ArduPilotFormController(airframe_, ArduPilotFromFile(false, true), gains_.loop_rates_hz);
    }
  }

  ExportSource source_{.gains_file = "g.yaml", .family = "cascade", .gains_airframe = "", .airframe_file = "a.yaml",
                       .airframe_name = "paper_table1"};
};

TEST_F(ExportRoundTrip, Px4FileHoldsTheConvertedValuesToFloatPrecision) {
  const Px4Parameters exact = ConvertToPx4(gains_, airframe_).params;
  const Px4Parameters loaded = Px4FromFile(false);
  EXPECT_FLOAT_EQ(static_cast<float>(loaded.roll_rate.p), static_cast<float>(exact.roll_rate.p));
  EXPECT_FLOAT_EQ(static_cast<float>(loaded.yaw_rate.integrator_limit), static_cast<float>(exact.yaw_rate.integrator_limit));
  EXPECT_FLOAT_EQ(static_cast<float>(loaded.hover_thrust), static_cast<float>(exact.hover_thrust));
  EXPECT_FALSE(loaded.decouple_acceleration);
  EXPECT_NEAR(loaded.tilt_max_rad, gains_.velocity.tilt_limit_rad, 1e-6);
  EXPECT_EQ(loaded.yaw_torque_cutoff_hz, 0.0);
}

TEST_F(ExportRoundTrip, Px4SingleAxisStepsWithinOnePercent) {
  const Px4Parameters p = Px4FromFile(false);
  for (const Eigen::Vector3d& step : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0, 1)}) {
    Px4FormController form(airframe_, p, gains_.loop_rates_hz);
    EXPECT_LT(Compare(form, step, step.x() > 0 ? "px4_step_x" : "px4_step_z").max_m, kBound_m);
  }
}

TEST_F(ExportRoundTrip, Px4ThreeAxisStepDiffersOnlyByThePx4ThrustProjection) {
  const Px4Parameters p = Px4FromFile(false);
  Px4FormController px4(airframe_, p, gains_.loop_rates_hz);
  const StepComparison as_is = Compare(px4, {1, 1, 1}, "px4_step_xyz");
  Px4FormController measured(airframe_, p, gains_.loop_rates_hz);
  measured.set_measured_tilt_thrust(true);
  const StepComparison diagnostic = Compare(measured, {1, 1, 1}, "px4_step_xyz_measured_tilt_thrust");
  // The conversion: within the bound once the one structural difference is switched off.
  EXPECT_LT(diagnostic.max_m, kBound_m);
  // PX4 as it is: horizontally within the bound; the excess is vertical and is the projection's.
  EXPECT_LT(std::max(as_is.max_difference_m.x(), as_is.max_difference_m.y()), kBound_m);
  EXPECT_GT(as_is.max_difference_m.z(), 10.0 * diagnostic.max_difference_m.z());
  EXPECT_LT(as_is.max_m, 0.015);
}

TEST_F(ExportRoundTrip, Px4ClampedValuesCostMore) {
  Px4FormController clamped(airframe_, Px4FromFile(true), gains_.loop_rates_hz);
  EXPECT_GT(Compare(clamped, {1, 1, 1}, "px4_clamped_step_xyz").max_m, kBound_m);
}

TEST_F(ExportRoundTrip, ArduPilotSingleAxisStepsWithinOnePercent) {
  for (bool clamp : {false, true}) {
    const ArduPilotParameters p = ArduPilotFromFile(clamp);
    for (const Eigen::Vector3d& step : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0, 1)}) {
      ArduPilotFormController form(airframe_, p, gains_.loop_rates_hz);
      const std::string name = std::string("ardupilot_") + (clamp ? "clamped_" : "") + (step.x() > 0 ? "step_x" : "step_z");
      EXPECT_LT(Compare(form, step, name).max_m, kBound_m) << name;
    }
  }
}

TEST_F(ExportRoundTrip, ArduPilotThreeAxisStepDiffersByTheDecoupledLeanAngles) {
  const ArduPilotParameters p = ArduPilotFromFile(false);
  ArduPilotFormController ardupilot(airframe_, p, gains_.loop_rates_hz);
  const StepComparison as_is = Compare(ardupilot, {1, 1, 1}, "ardupilot_step_xyz");
  ArduPilotFormController coupled(airframe_, p, gains_.loop_rates_hz);
  coupled.set_couple_vertical_acceleration(true);
  const StepComparison diagnostic = Compare(coupled, {1, 1, 1}, "ardupilot_step_xyz_coupled_lean");
  EXPECT_LT(diagnostic.max_m, kBound_m);
  EXPECT_LT(as_is.max_difference_m.z(), kBound_m);  // the vertical loop is unaffected
  EXPECT_GT(std::min(as_is.max_difference_m.x(), as_is.max_difference_m.y()), 10.0 * diagnostic.max_difference_m.x());
}

// ---- the requirement: gains in the firmware's thrust form, inside its ranges ----

class Px4FormRoundTrip : public ExportRoundTrip {
 protected:
  Px4FormRoundTrip() : ExportRoundTrip("airframes/px4_x500.yaml", "gains/cascade_px4_x500.yaml") {}
};

TEST_F(Px4FormRoundTrip, ThreeAxisStepWithinOnePercentOnRepresentableGains) {
  ASSERT_EQ(gains_.velocity.thrust_form, ThrustForm::kPx4);
  ASSERT_GT(airframe_.motor.time_constant_s, 0.0);  // the x500's real motors, not ideal ones
  const Eigen::Vector3d step(1, 1, 1);
  EXPECT_LT(ThreeAxisStep<Px4FormController>(step, "px4_form_step_xyz"), kBound_m * step.maxCoeff());
  // Also on the axes alone.
  for (const Eigen::Vector3d& single : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0, 1)}) {
    EXPECT_LT(ThreeAxisStep<Px4FormController>(single, single.x() > 0 ? "px4_form_step_x" : "px4_form_step_z"), kBound_m);
  }
}

// On TUNED gains (configs/gains/cascade_px4_x500_tuned.yaml, made by the bundled cascade_px4_x500 problem:
// MPC_XY_P 1.95, velocity kp 4.5, rate kp 14.4) the 1 m steps saturate the thrust, the tilt and the
// motors, so this checks that thrust_form px4 flies PX4's saturation: the vertical priority
// (MPC_THR_XY_MARG), the velocity anti-windup, the quaternion attitude law and the allocator's desaturation.
class Px4TunedRoundTrip : public ExportRoundTrip {
 protected:
  Px4TunedRoundTrip() : ExportRoundTrip("airframes/px4_x500.yaml", "gains/cascade_px4_x500_tuned.yaml") {}
};

TEST_F(Px4TunedRoundTrip, ThreeAxisStepWithinOnePercentOnTunedGains) {
  ASSERT_EQ(gains_.velocity.thrust_form, ThrustForm::kPx4);
  ASSERT_GT(gains_.velocity.x.kp, 4.0);  // the tuned, saturating gains, not the bundled defaults
  const Eigen::Vector3d step(1, 1, 1);
  EXPECT_LT(ThreeAxisStep<Px4FormController>(step, "px4_tuned_step_xyz"), kBound_m * step.maxCoeff());
}

class ArduPilotFormRoundTrip : public ExportRoundTrip {
 protected:
  ArduPilotFormRoundTrip() : ExportRoundTrip("airframes/paper_table1.yaml", "gains/cascade_paper_table1_ardupilot.yaml") {}
};

TEST_F(ArduPilotFormRoundTrip, ThreeAxisStepWithinOnePercentOnRepresentableGains) {
  ASSERT_EQ(gains_.velocity.thrust_form, ThrustForm::kArduPilot);
  const Eigen::Vector3d step(1, 1, 1);
  EXPECT_LT(ThreeAxisStep<ArduPilotFormController>(step, "ardupilot_form_step_xyz"), kBound_m * step.maxCoeff());
  for (const Eigen::Vector3d& single : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0, 1)}) {
    EXPECT_LT(ThreeAxisStep<ArduPilotFormController>(single, single.x() > 0 ? "ardupilot_form_step_x" : "ardupilot_form_step_z"),
              kBound_m);
  }
}

// On TUNED ArduPilot-form gains (configs/gains/cascade_paper_table1_ardupilot_tuned.yaml, made with
//   quadtune tune --problem configs/problems/cascade_paper_ardupilot.yaml --out DIR
// position_p 2/2.98, velocity kp 6/7.66, attitude P 12, rate kp 67.5, ki 36.4: at ArduPilot's bounds; the
// steps saturate from t = 0) the (1, 1, 1) m step differs by 1.4e-5 mm: the float precision of the file.
// Both sides share ArduPilot's laws (ATC_ACCEL_*_MAX = 0, AP_MotorsMatrix, AC_PID with FLTT and the
// limit-flag freeze, the angle law, PSC_ACCZ), so this checks the conversion (A = G/J, units, file
// precision), not a model.
class ArduPilotTunedRoundTrip : public ExportRoundTrip {
 protected:
  ArduPilotTunedRoundTrip()
      : ExportRoundTrip("airframes/paper_table1.yaml", "gains/cascade_paper_table1_ardupilot_tuned.yaml") {}
};

TEST_F(ArduPilotTunedRoundTrip, ThreeAxisStepWithinOnePercent) {
  ASSERT_EQ(gains_.velocity.thrust_form, ThrustForm::kArduPilot);
  const Eigen::Vector3d step(1, 1, 1);
  EXPECT_LT(ThreeAxisStep<ArduPilotFormController>(step, "ardupilot_tuned_step_xyz"), kBound_m * step.maxCoeff());
}

// The gains' form matters: the same gains flown by the simulator in the paper's form are further from
// what PX4 flies (on the x500's slower loops 5.3 mm against 0.24 mm; 11.9 mm with the paper airframe's
// gains above). `quadtune export` prints that figure in its warning.
TEST_F(Px4FormRoundTrip, ThePaperFormOfTheSameGainsIsFurtherFromPx4) {
  const double matched = ThreeAxisStep<Px4FormController>({1, 1, 1}, "px4_form_step_xyz");
  gains_.velocity.thrust_form = ThrustForm::kPaperEq20;
  const double paper = ThreeAxisStep<Px4FormController>({1, 1, 1}, "px4_x500_paper_form_step_xyz");
  EXPECT_GT(paper, 2.0 * matched);
}

}  // namespace
}  // namespace quadtune::app
