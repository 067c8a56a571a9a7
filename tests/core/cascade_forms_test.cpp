// The cascade's three inner-loop forms (core/cascade_paper_form, cascade_px4_form, cascade_ardupilot_form),
// each on its own, judged by what the plant would do with their output: at hover they command the hover
// speed; a tilt or a rate error gives the torque that turns the vehicle towards it.
#include <cmath>

#include <gtest/gtest.h>

#include "core/cascade_ardupilot_form.hpp"
#include "core/cascade_paper_form.hpp"
#include "core/cascade_px4_form.hpp"
#include "core/mixer.hpp"
#include "tests/core/paper_airframe.hpp"

namespace quadtune {
namespace {

template <class Form>
ThrustForm FormOf();
template <>
ThrustForm FormOf<CascadePaperForm>() { return ThrustForm::kPaperEq20; }
template <>
ThrustForm FormOf<CascadePx4Form>() { return ThrustForm::kPx4; }
template <>
ThrustForm FormOf<CascadeArduPilotForm>() { return ThrustForm::kArduPilot; }

template <class Form>
class CascadeForms : public ::testing::Test {
 protected:
  CascadeForms() {
    params_.velocity.thrust_form = FormOf<Form>();
    velocity_loop_ = VelocityLoop(params_.velocity, 1.0 / params_.loop_rates_hz.position_hz);
  }
  // The body torque [N m] the plant gets from rotor speeds (the airframe's forward mixer on Ω²).
  Eigen::Vector3d TorqueOf(const Eigen::Vector4d& speed_rad_s) const {
    return (Mixer(airframe_).matrix() * speed_rad_s.cwiseProduct(speed_rad_s)).tail<3>();
  }
  double HoverThrustN() const { return airframe_.mass_kg * airframe_.gravity_m_s2; }

  const Airframe airframe_ = test::PaperAirframe();
  CascadeParams params_;
  VelocityLoop velocity_loop_;
  PlantState level_;  // at rest, level, heading 0
};

using Forms = ::testing::Types<CascadePaperForm, CascadePx4Form, CascadeArduPilotForm>;
TYPED_TEST_SUITE(CascadeForms, Forms);

TYPED_TEST(CascadeForms, AtHoverWithNoErrorEveryRotorTurnsAtTheHoverSpeed) {
  TypeParam form(this->airframe_, this->params_);
  const Eigen::Vector3d rate_sp = form.RateSetpoint(this->level_, EulerFromQuaternion(this->level_.attitude_WB),
                                                    {.thrust_N = this->HoverThrustN()}, 0.0, {}, this->velocity_loop_);
  EXPECT_LT(rate_sp.norm(), 1e-12);
  const Eigen::Vector3d u = form.AngularAcceleration(rate_sp, Eigen::Vector3d::Zero());
  EXPECT_LT(u.norm(), 1e-12);
  const Eigen::Vector4d speed = form.Command(this->HoverThrustN(), u, Eigen::Vector3d::Zero(), this->velocity_loop_);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(speed[i], this->airframe_.HoverSpeed(), 1e-6 * this->airframe_.HoverSpeed());
}

TYPED_TEST(CascadeForms, ATiltOrHeadingSetpointAsksForTheBodyRateTowardsIt) {
  const char* names[] = {"roll", "pitch", "yaw"};
  for (int axis = 0; axis < 3; ++axis) {
    TypeParam form(this->airframe_, this->params_);
    Eigen::Vector3d attitude_sp = Eigen::Vector3d::Zero();
    attitude_sp[axis] = 0.1;
    LoopInjection injection;
    injection.attitude_sp_rad = attitude_sp;  // the PX4 form flies the override's quaternion
    const ThrustAndTilt tilt_sp{.thrust_N = this->HoverThrustN(), .roll_sp_rad = attitude_sp[0],
                                .pitch_sp_rad = attitude_sp[1]};
    const Eigen::Vector3d rate_sp = form.RateSetpoint(this->level_, EulerFromQuaternion(this->level_.attitude_WB),
                                                      tilt_sp, attitude_sp[2], injection, this->velocity_loop_);
    EXPECT_GT(rate_sp[axis], 0.0) << names[axis];
    for (int other = 0; other < 3; ++other) {
      if (other == axis) continue;
      EXPECT_LT(std::abs(rate_sp[other]), 1e-3 * rate_sp[axis]) << names[axis];
    }
  }
}

TYPED_TEST(CascadeForms, ARateErrorGivesTheTorqueAboutItsAxisAndNoOther) {
  const char* names[] = {"roll", "pitch", "yaw"};
  for (int axis = 0; axis < 3; ++axis) {
    TypeParam form(this->airframe_, this->params_);
    Eigen::Vector3d rate_sp = Eigen::Vector3d::Zero();
    rate_sp[axis] = 0.2;  // rad/s, at rest: a small step that saturates no motor
    const Eigen::Vector3d u = form.AngularAcceleration(rate_sp, Eigen::Vector3d::Zero());
    EXPECT_GT(u[axis], 0.0) << names[axis];
    const Eigen::Vector3d torque =
        this->TorqueOf(form.Command(this->HoverThrustN(), u, Eigen::Vector3d::Zero(), this->velocity_loop_));
    EXPECT_GT(torque[axis], 0.0) << names[axis];
    for (int other = 0; other < 3; ++other) {
      if (other == axis) continue;
      EXPECT_LT(std::abs(torque[other]), 1e-6 * torque[axis]) << names[axis];
    }
  }
}

TEST(CascadePx4Form, TheRateSetpointKeepsToMcRateMaxAndFollowsMcYawWeight) {
  const Airframe airframe = test::PaperAirframe();
  CascadeParams params;
  params.velocity.thrust_form = ThrustForm::kPx4;
  const VelocityLoop velocity_loop(params.velocity, 1.0 / params.loop_rates_hz.position_hz);
  const PlantState level;
  LoopInjection injection;
  const double yaw_error_rad = 1.0;
  injection.attitude_sp_rad = Eigen::Vector3d(0.0, 0.0, yaw_error_rad);
  auto yaw_rate = [&](const Px4Parameters& px4) {
    CascadePx4Form form(airframe, params, px4);
    return form.RateSetpoint(level, EulerFromQuaternion(level.attitude_WB), {}, yaw_error_rad, injection,
                             velocity_loop)[2];
  };
  // A pure heading error ψ: PX4's AttitudeControl turns the error quaternion's yaw part by w ψ and divides
  // MC_YAW_P by w (its compensation), so the rate is (P / w) 2 sin(w ψ / 2).
  const double p_yaw = params.attitude_p_1_s[2];
  Px4Parameters px4;
  px4.rate_max_rad_s = Eigen::Vector3d::Constant(100.0);
  for (const double w : {1.0, 0.4}) {
    px4.yaw_weight = w;
    EXPECT_NEAR(yaw_rate(px4), p_yaw / w * 2.0 * std::sin(w * yaw_error_rad / 2.0), 1e-12) << "MC_YAW_WEIGHT " << w;
  }
  px4.rate_max_rad_s[2] = 0.5;  // MC_YAWRATE_MAX
  EXPECT_NEAR(yaw_rate(px4), 0.5, 1e-12);
}

}  // namespace
}  // namespace quadtune
