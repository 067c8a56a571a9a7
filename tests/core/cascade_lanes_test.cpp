// core/cascade_lanes: kLanes (eight) cascade (DCLIPID) controllers as SIMD lanes give, lane by lane and bit for
// bit, the commands of CascadeController (DclipidController), which the closed-loop tests check against physics — in flight with a
// different airframe per lane, through the mixer's desaturation, yaw wrapping, and on the states where
// the scalar code branches (libm's atan2 on the axes, gimbal lock, NaN).
#include "core/cascade_lanes.hpp"

#include <array>
#include <cmath>
#include <optional>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/plant.hpp"
#include "tests/core/lane_isa_util.hpp"
#include "tests/core/paper_airframe.hpp"

namespace quadtune {
namespace {

using LaneAirframes = std::array<Airframe, kLanes>;
using LaneSetpoints = std::array<Setpoint, kLanes>;

// Four different vehicles: the paper's; heavier with other inertia; an asymmetric (non-square) X; and
// weak motors (Ω_max 560 rad/s) that saturate on large steps. Lanes 4..7: the same four, 10 % lighter.
LaneAirframes EightAirframes() {
  LaneAirframes a;
  a.fill(test::PaperAirframe());
  a[1].mass_kg = 2.4;
  a[1].inertia_kg_m2 = Eigen::Vector3d(0.013, 0.0118, 0.0151);
  for (int i = 0; i < 4; ++i) a[2].rotors[i].position_B_m.x() *= i < 2 ? 1.2 : 0.9;
  a[2].rotor_inertia_kg_m2 = 8e-5;
  a[3].motor.speed_max_rad_s = 560.0;
  a[3].motor.speed_min_rad_s = 150.0;
  for (int v = 4; v < kLanes; ++v) {
    a[v] = a[v - 4];
    a[v].mass_kg *= 0.9;
  }
  return a;
}

Setpoint At(double x, double y, double z, double yaw) { return {.position_W_m = Eigen::Vector3d(x, y, z), .yaw_rad = yaw}; }

// Four setpoints for lanes 0..3; lanes 4..7 get them mirrored (x, y and yaw negated).
LaneSetpoints Lanes(const std::array<Setpoint, 4>& four) {
  LaneSetpoints sp;
  for (int v = 0; v < kLanes; ++v) {
    const Setpoint& s = four[static_cast<std::size_t>(v % 4)];
    sp[v] = v < 4 ? s : At(-s.position_W_m.x(), -s.position_W_m.y(), s.position_W_m.z(), -s.yaw_rad);
  }
  return sp;
}

// Compares one update of the lanes with one update of each lane's own CascadeController; returns the
// first difference as text, or nothing.
std::optional<std::string> FirstDifference(const double (&lanes)[4][kLanes], const std::array<Eigen::Vector4d, kLanes>& scalar) {
  for (int v = 0; v < kLanes; ++v) {
    for (int i = 0; i < 4; ++i) {
      const double a = lanes[i][v], b = scalar[v][i];
      if (!(a == b || (std::isnan(a) && std::isnan(b))) || std::signbit(a) != std::signbit(b)) {
        char text[160];
        std::snprintf(text, sizeof text, "lane %d rotor %d: lanes %.17g, scalar controller %.17g", v, i, a, b);
        return text;
      }
    }
  }
  return std::nullopt;
}

// Flies the four airframes, each with its own Plant, once under four CascadeControllers and once under
// one CascadeLanes, for `steps` 1 ms steps; the setpoints switch to `second` half-way. Every command must
// match. Returns how many updates had at least one lane in the mixer's desaturation (off the exact inverse).
template <class Controller, class Params>
int ExpectSameFlightOnce(const Params& params, const LaneAirframes& airframes, const LaneSetpoints& first,
                         const LaneSetpoints& second, int steps) {
  std::vector<Plant> scalar_plants, lane_plants;
  std::vector<Controller> controllers;
  for (int v = 0; v < kLanes; ++v) {
    scalar_plants.emplace_back(airframes[v], 1e-3);
    lane_plants.emplace_back(airframes[v], 1e-3);
    controllers.emplace_back(airframes[v], params);
  }
  CascadeLanes lanes(airframes[0], params);
  for (int v = 0; v < kLanes; ++v) lanes.SetLaneAirframe(v, airframes[v]);
  lanes.Reset();
  int saturated_updates = 0;
  for (int k = 0; k < steps; ++k) {
    const LaneSetpoints& sp = k < steps / 2 ? first : second;
    Setpoint setpoints[kLanes];
    LaneStates measured{};
    std::array<Eigen::Vector4d, kLanes> scalar;
    for (int v = 0; v < kLanes; ++v) {
      setpoints[v] = sp[v];
      measured.SetLane(v, lane_plants[v].state());
      scalar[v] = controllers[v].Update(scalar_plants[v].state(), sp[v]);
    }
    double command[4][kLanes];
    lanes.Update(measured, setpoints, command);
    const std::optional<std::string> difference = FirstDifference(command, scalar);
    if (difference) {
      ADD_FAILURE() << "step " << k << ": " << *difference;
      return saturated_updates;
    }
    bool saturated = false;
    for (int v = 0; v < kLanes; ++v) {
      const Airframe& a = airframes[v];
      for (int i = 0; i < 4; ++i) {
        saturated = saturated || scalar[v][i] <= a.motor.speed_min_rad_s || scalar[v][i] >= a.motor.speed_max_rad_s;
      }
      scalar_plants[v].Step(scalar[v]);
      lane_plants[v].Step(Eigen::Vector4d(command[0][v], command[1][v], command[2][v], command[3][v]));
    }
    saturated_updates += saturated;
  }
  return saturated_updates;
}

// ExpectSameFlightOnce on every lane kernel of the CPU; the count of the last (the bits are the same on all).
template <class Controller = CascadeController, class Params>
int ExpectSameFlight(const Params& params, const LaneAirframes& airframes, const LaneSetpoints& first,
                     const LaneSetpoints& second, int steps) {
  int saturated = 0;
  test::OnEveryLaneIsa([&] { saturated = ExpectSameFlightOnce<Controller>(params, airframes, first, second, steps); });
  return saturated;
}

TEST(CascadeLanes, EightAirframesFlyTheSameCommandsAsEightCascadeControllers) {
  // Steps on all axes with yaw setpoints past ±π (the yaw error wraps), then back.
  const LaneSetpoints first = Lanes({At(1, 1, 1, 0), At(-2, 0.5, 3, 3.0), At(0.5, -1, -0.5, -3.1), At(4, -4, 2, 1.0)});
  const LaneSetpoints second = Lanes({At(0, 0, 0, 0), At(-2, 0.5, 3, -3.0), At(0.5, -1, -0.5, 3.1), At(-4, 4, 0, -2.5)});
  const int saturated = ExpectSameFlight(CascadeParams{}, EightAirframes(), first, second, 6000);
  // The weak-motor lane must have gone through the desaturation, or the test would not cover it.
  EXPECT_GT(saturated, 50);
}

TEST(CascadeLanes, SameCommandsWithSlowerOuterLoopsAndOtherGains) {
  CascadeParams params;
  params.loop_rates_hz = {.position_hz = 125.0, .attitude_hz = 250.0, .rate_hz = 1000.0};
  params.position_p_1_s = Eigen::Vector3d(1.4, 0.9, 1.2);
  params.attitude_p_1_s = Eigen::Vector3d(7.0, 5.0, 3.0);
  params.rate_roll = {.kp = 25.0, .ki = 4.0, .kd = 0.2};
  params.rate_pitch = {.kp = 18.0, .ki = 1.0, .kd = 0.1};
  params.velocity.z.kd = 0.3;
  const LaneSetpoints first = Lanes({At(1, 1, 1, 0.5), At(-1, 0, 2, -1.0), At(0, 2, 0, 2.0), At(2, -2, -1, 0)});
  const LaneSetpoints second = Lanes({At(0, 0, 1, 0), At(0, 0, 0, 0), At(0, 0, 0, 0), At(0, 0, 0, 0)});
  ExpectSameFlight(params, EightAirframes(), first, second, 4000);
}

// DCLIPID: the tanh outer laws (|K·e/V| above 0.625, where Tanh takes libm's exp) and the HSIC-PID rate
// loop through its states, on the same four airframes; both presets.
TEST(CascadeLanes, DclipidFliesTheSameCommandsAsEightDclipidControllers) {
  const LaneSetpoints first = Lanes({At(1, 1, 1, 0), At(-2, 0.5, 3, 3.0), At(0.5, -1, -0.5, -3.1), At(4, -4, 2, 1.0)});
  const LaneSetpoints second = Lanes({At(0, 0, 0, 0), At(-2, 0.5, 3, -3.0), At(0.5, -1, -0.5, 3.1), At(-4, 4, 0, -2.5)});
  DclipidParams params;
  EXPECT_GT(ExpectSameFlight<DclipidController>(params, EightAirframes(), first, second, 6000), 50);
  params.preset = HsicPreset::kPaperLiteral;
  params.loop_rates_hz = {.position_hz = 125.0, .attitude_hz = 250.0, .rate_hz = 1000.0};
  params.rate_roll.kd = 0.05;
  ExpectSameFlight<DclipidController>(params, EightAirframes(), first, second, 4000);
}

TEST(CascadeLanes, ThePaperFormOnly) {
  CascadeParams px4;
  px4.velocity.thrust_form = ThrustForm::kPx4;
  EXPECT_FALSE(CascadeLanes::Supports(px4));
  EXPECT_TRUE(CascadeLanes::Supports(CascadeParams{}));
  EXPECT_THROW(CascadeLanes(test::PaperAirframe(), px4), std::invalid_argument);
  CascadeParams bad;
  bad.rate_limits.output_limit = -1.0;
  EXPECT_THROW(CascadeLanes(test::PaperAirframe(), bad), std::invalid_argument);
  DclipidParams dclipid_px4, inverted_bands;
  dclipid_px4.velocity.thrust_form = ThrustForm::kPx4;
  EXPECT_FALSE(CascadeLanes::Supports(dclipid_px4));
  EXPECT_THROW(CascadeLanes(test::PaperAirframe(), dclipid_px4), std::invalid_argument);
  inverted_bands.error_small_rad_s = 6.0;  // above error_large_rad_s: DclipidParams::Validate refuses it
  EXPECT_THROW(CascadeLanes(test::PaperAirframe(), inverted_bands), std::invalid_argument);
}

// One update on states where the scalar code branches: exact hover (every atan2 on an axis), pitch at
// ±90° (gimbal lock), upside down, and a NaN state in one lane, which must leave the other lanes alone.
TEST(CascadeLanes, SameCommandsOnTheBranchingStates) {
  const Airframe airframe = test::PaperAirframe();
  PlantState hover, gimbal, inverted, broken;
  hover.rotor_speed_rad_s.setConstant(airframe.HoverSpeed());
  gimbal = inverted = broken = hover;
  gimbal.attitude_WB = Eigen::Vector4d(std::sqrt(0.5), 0.0, std::sqrt(0.5), 0.0);  // pitch +90°
  gimbal.rate_B_rad_s = Eigen::Vector3d(0.3, -0.2, 0.1);
  inverted.attitude_WB = Eigen::Vector4d(0.0, 1.0, 0.0, 0.0);
  inverted.velocity_W_m_s = Eigen::Vector3d(0.5, -1.0, 2.0);
  broken.position_W_m.x() = std::nan("");
  // Lanes 4..6 repeat lanes 0..2; lane 7 hovers (one NaN lane among seven good ones).
  const std::array<PlantState, kLanes> states{hover, gimbal, inverted, broken, hover, gimbal, inverted, hover};
  const LaneSetpoints sp = Lanes({At(0, 0, 0, 0), At(1, 0, 0, M_PI), At(0, 1, 0, -M_PI), At(1, 1, 1, 0)});
  LaneStates measured{};
  Setpoint setpoints[kLanes];
  std::array<Eigen::Vector4d, kLanes> scalar;
  for (int v = 0; v < kLanes; ++v) {
    measured.SetLane(v, states[v]);
    setpoints[v] = sp[v];
  }
  test::OnEveryLaneIsa([&] {
    CascadeLanes lanes(airframe, CascadeParams{});
    std::vector<CascadeController> controllers(kLanes, CascadeController(airframe, CascadeParams{}));
    for (int update = 0; update < 3; ++update) {
      for (int v = 0; v < kLanes; ++v) scalar[v] = controllers[v].Update(states[v], sp[v]);
      double command[4][kLanes];
      lanes.Update(measured, setpoints, command);
      const std::optional<std::string> difference = FirstDifference(command, scalar);
      EXPECT_FALSE(difference) << "update " << update << ": " << *difference;
    }
    // The NaN lane did go NaN (so the check above compared something), and only it.
    EXPECT_TRUE(scalar[3].array().isNaN().any());
    EXPECT_TRUE(scalar[7].allFinite());
  });
}

}  // namespace
}  // namespace quadtune
