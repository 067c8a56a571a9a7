// PlantLanes against Plant: every lane, flying its own airframe (ideal or lagged motors, whole-step and
// fractional delays, other geometry, drag with wind and pushes), must hold the bits of a Plant flying
// the same airframe under the same commands, at every step; resetting one lane or one lane diverging
// must leave the others as they were.
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/plant.hpp"
#include "core/plant_lanes.hpp"
#include "tests/core/lane_isa_util.hpp"
#include "tests/core/paper_airframe.hpp"

namespace quadtune {
namespace {

constexpr double kStep_s = 1e-3;
using Airframes = std::array<Airframe, kLanes>;

// Lane 0: the paper's ideal motors, τ of three whole steps. Lane 1: lagged, T_m 0.02 s rising and
// 0.035 s falling, τ 4.3 ms (a fraction of 0.3). Lane 2: another mass, inertia and a non-square X,
// lagged, τ 0.7 ms (less than a step, switch after mid-step), speed limits [50, 900]. Lane 3: lagged,
// τ 1.5 ms, with the drag model on. Lanes 4..7: lanes 0..3 again, 8 % heavier and with 30 % more inertia.
Airframes EightAirframes() {
  Airframes a;
  a[0] = test::PaperAirframe(0.0, 0.003);
  a[1] = test::PaperAirframe(0.02, 0.0043);
  a[1].motor.time_constant_fall_s = 0.035;
  Airframe& other = a[2];
  other = test::PaperAirframe(0.015, 0.0007);
  other.motor.time_constant_fall_s = 0.01;
  other.mass_kg = 1.3;
  other.gravity_m_s2 = 9.81;
  other.inertia_kg_m2 = Eigen::Vector3d(0.008, 0.011, 0.017);
  other.thrust_coefficient_N_per_rad2_s2 = 2.5e-5;
  other.torque_coefficient_Nm_per_rad2_s2 = 5e-7;
  other.rotor_inertia_kg_m2 = 4e-5;
  other.rotors[0] = {Eigen::Vector3d(-0.13, -0.19, 0.01), -1};
  other.rotors[1] = {Eigen::Vector3d(0.15, 0.17, 0.0), -1};
  other.rotors[2] = {Eigen::Vector3d(-0.12, 0.2, 0.02), 1};
  other.rotors[3] = {Eigen::Vector3d(0.16, -0.18, 0.0), 1};
  other.motor.speed_min_rad_s = 50.0;
  other.motor.speed_max_rad_s = 900.0;
  a[3] = test::PaperAirframe(0.03, 0.0015);
  a[3].aero = {.linear_drag_xy_1_s = 0.3, .linear_drag_z_1_s = 0.1, .quadratic_drag_N_per_m2_s2 = 0.02,
               .centre_offset_m = 0.12};
  for (int v = 4; v < kLanes; ++v) {
    a[v] = a[v - 4];
    a[v].mass_kg *= 1.08;
    a[v].inertia_kg_m2 *= 1.3;
  }
  for (const Airframe& airframe : a) airframe.Validate();
  return a;
}

// A start in motion, different per lane: moving, tilted, rotating, rotors off hover.
PlantState StartState(const Airframe& airframe, int lane) {
  PlantState s;
  s.position_W_m = Eigen::Vector3d(0.1 * lane, -0.2, 1.0);
  s.velocity_W_m_s = Eigen::Vector3d(1.0 - 0.5 * lane, 0.3, -0.2);
  s.attitude_WB = Eigen::Vector4d(1.0, 0.05 * lane, -0.03, 0.2).normalized();
  s.rate_B_rad_s = Eigen::Vector3d(0.2, -0.1 * lane, 0.4);
  s.rotor_speed_rad_s = Eigen::Vector4d::Constant(airframe.HoverSpeed()) + Eigen::Vector4d(3.0, -2.0, 1.0, 0.5 * lane);
  return s;
}

// Varied commands around hover, zero-mean, with bursts beyond both speed limits every 0.5 s.
double Command(const Airframe& airframe, long k, int rotor, int lane) {
  const double t = static_cast<double>(k);
  double command = airframe.HoverSpeed() + 40.0 * std::sin(0.0123 * t * (1.0 + 0.3 * lane) + 1.7 * rotor);
  if (k % 500 < 20) {
    if (rotor == (lane + static_cast<int>(k / 500)) % 4) command = 2000.0;
    if (rotor == (lane + static_cast<int>(k / 500) + 2) % 4) command = -50.0;
  }
  return command;
}

// Wind, push and torque varying in time; none in lane 0 (the default Disturbance).
Disturbance DisturbanceOf(long k, int lane) {
  Disturbance d;
  if (lane == 0) return d;
  const double t = static_cast<double>(k) * kStep_s;
  d.wind_velocity_W_m_s = Eigen::Vector3d(3.0 * std::sin(0.7 * t + lane), -2.0, 0.5 * std::cos(1.3 * t));
  d.force_W_N = Eigen::Vector3d(0.2 * std::sin(2.0 * t), -0.1 * lane, 0.3 * std::cos(t));
  d.torque_B_Nm = Eigen::Vector3d(0.002 * std::cos(3.0 * t), 0.001 * lane, -0.0015);
  return d;
}

using Vector21 = Eigen::Matrix<double, 21, 1>;  // (p, v, q, ω, Ω, delayed command)

Vector21 Pack(const PlantState& s, const Eigen::Vector4d& delayed_command) {
  Vector21 x;
  x << s.position_W_m, s.velocity_W_m_s, s.attitude_WB, s.rate_B_rad_s, s.rotor_speed_rad_s, delayed_command;
  return x;
}

// Bit for bit (so −0 ≠ +0, and a NaN equals the same NaN), naming the first differing element.
testing::AssertionResult SameBits(const PlantLanes& lanes, int lane, const Plant& plant, long k) {
  const Vector21 got = Pack(lanes.LaneState(lane), lanes.DelayedCommand(lane));
  const Vector21 want = Pack(plant.state(), plant.delayed_command_rad_s());
  for (int i = 0; i < got.size(); ++i) {
    if (std::bit_cast<std::uint64_t>(got[i]) != std::bit_cast<std::uint64_t>(want[i])) {
      std::ostringstream out;
      out.precision(17);
      out << "lane " << lane << ", step " << k << ", element " << i << " of (p, v, q, w, Omega, delayed): lanes "
          << got[i] << ", Plant " << want[i];
      return testing::AssertionFailure() << out.str();
    }
  }
  return testing::AssertionSuccess();
}

// Drives the lanes and their Plants over steps [from, to), comparing every lane after every step.
void StepAndCompare(PlantLanes& lanes, std::array<std::optional<Plant>, kLanes>& plants, long from, long to) {
  for (long k = from; k < to; ++k) {
    double command[4][kLanes];
    Disturbance disturbances[kLanes];
    for (int v = 0; v < kLanes; ++v) {
      Eigen::Vector4d plant_command;
      for (int i = 0; i < 4; ++i) {
        command[i][v] = Command(lanes.airframe(v), k, i, v);
        plant_command[i] = command[i][v];
      }
      disturbances[v] = DisturbanceOf(k, v);
      plants[v]->Step(plant_command, disturbances[v]);
    }
    lanes.Step(command, disturbances);
    for (int v = 0; v < kLanes; ++v) {
      ASSERT_TRUE(SameBits(lanes, v, *plants[v], k));
    }
  }
}

struct Fleet {
  explicit Fleet(const Airframes& flown) : airframes(flown), lanes(airframes[0], kStep_s) {
    for (int v = 0; v < kLanes; ++v) {
      const PlantState start = StartState(airframes[v], v);
      lanes.ResetLane(v, airframes[v], start);
      plants[v].emplace(airframes[v], kStep_s);
      plants[v]->Reset(start);
    }
  }
  Airframes airframes;
  PlantLanes lanes;
  std::array<std::optional<Plant>, kLanes> plants;
};

// The lanes start on the best kernel the CPU has, and each kernel it has can be chosen.
TEST(LaneIsa, TheBestKernelIsActiveAndEachCanBeChosen) {
  const std::vector<LaneIsa> isas = SupportedLaneIsas();
  ASSERT_FALSE(isas.empty());
  EXPECT_EQ(isas.front(), LaneIsa::kBaseline);
  if (std::getenv("QUADTUNE_LANE_ISA") == nullptr) {
    EXPECT_EQ(ActiveLaneIsa(), isas.back());
  }
  for (const LaneIsa isa : isas) {
    SetLaneIsa(isa);
    EXPECT_EQ(ActiveLaneIsa(), isa) << LaneIsaName(isa);
  }
  SetLaneIsa(isas.back());
  std::printf("lane kernels of this CPU:");
  for (const LaneIsa isa : isas) std::printf(" %s", std::string(LaneIsaName(isa)).c_str());
  std::printf("\n");
}

TEST(PlantLanes, EveryLaneHoldsTheBitsOfItsPlant) {
  test::OnEveryLaneIsa([] {
    Fleet fleet(EightAirframes());
    for (int v = 0; v < kLanes; ++v) ASSERT_TRUE(SameBits(fleet.lanes, v, *fleet.plants[v], -1));
    ASSERT_NO_FATAL_FAILURE(StepAndCompare(fleet.lanes, fleet.plants, 0, 5000));
    // The run went somewhere: the drag lanes moved and every lane is still finite.
    EXPECT_GT(fleet.lanes.LaneState(3).velocity_W_m_s.norm(), 0.1);
    EXPECT_GT(fleet.lanes.LaneState(7).velocity_W_m_s.norm(), 0.1);
    for (int v = 0; v < kLanes; ++v) EXPECT_TRUE(fleet.lanes.LaneState(v).rate_B_rad_s.allFinite());
  });
}

TEST(PlantLanes, NoDisturbancesIsTheDefaultDisturbance) {
  test::OnEveryLaneIsa([] {
    Fleet fleet(EightAirframes());
    double command[4][kLanes];
    for (int i = 0; i < 4; ++i) {
      for (int v = 0; v < kLanes; ++v) command[i][v] = 400.0 + 10.0 * i + 50.0 * v;
    }
    for (long k = 0; k < 100; ++k) {
      fleet.lanes.Step(command);
      for (int v = 0; v < kLanes; ++v) {
        fleet.plants[v]->Step(Eigen::Vector4d(command[0][v], command[1][v], command[2][v], command[3][v]));
        ASSERT_TRUE(SameBits(fleet.lanes, v, *fleet.plants[v], k));
      }
    }
  });
}

TEST(PlantLanes, ResetOfOneLaneLeavesTheOthers) {
  Fleet fleet(EightAirframes());
  ASSERT_NO_FATAL_FAILURE(StepAndCompare(fleet.lanes, fleet.plants, 0, 1500));
  // Lane 1 restarts mid-run in another airframe (lane 2's), from another state.
  const Airframe& airframe = fleet.airframes[2];
  const PlantState start = StartState(airframe, 3);
  fleet.lanes.ResetLane(1, airframe, start);
  fleet.plants[1].emplace(airframe, kStep_s);
  fleet.plants[1]->Reset(start);
  ASSERT_TRUE(SameBits(fleet.lanes, 1, *fleet.plants[1], 1500));
  ASSERT_NO_FATAL_FAILURE(StepAndCompare(fleet.lanes, fleet.plants, 1500, 3000));
  // And lane 3 back to hover in its own airframe.
  fleet.lanes.ResetLaneToHover(3, fleet.airframes[3], Eigen::Vector3d(1.0, 2.0, 3.0));
  fleet.plants[3]->ResetToHover(Eigen::Vector3d(1.0, 2.0, 3.0));
  ASSERT_NO_FATAL_FAILURE(StepAndCompare(fleet.lanes, fleet.plants, 3000, 4000));
}

TEST(PlantLanes, ADivergingLaneLeavesTheOthers) {
  // Lane 2 may spin its rotors to 1e150 rad/s, and is told to, on one rotor: the thrust overflows to
  // inf within a few steps and its state turns to NaN.
  Airframes airframes = EightAirframes();
  airframes[2].motor.speed_max_rad_s = 1e150;
  Fleet fleet(airframes);
  const long steps = 300;
  for (long k = 0; k < steps; ++k) {
    double command[4][kLanes];
    Disturbance disturbances[kLanes];
    for (int v = 0; v < kLanes; ++v) {
      Eigen::Vector4d plant_command;
      for (int i = 0; i < 4; ++i) {
        command[i][v] = v == 2 ? (i == 0 ? 1e150 : 0.0) : Command(fleet.airframes[v], k, i, v);
        plant_command[i] = command[i][v];
      }
      disturbances[v] = DisturbanceOf(k, v);
      if (v != 2) fleet.plants[v]->Step(plant_command, disturbances[v]);
    }
    fleet.lanes.Step(command, disturbances);
    for (int v = 0; v < kLanes; ++v) {
      if (v != 2) {
        ASSERT_TRUE(SameBits(fleet.lanes, v, *fleet.plants[v], k));
      }
    }
  }
  const PlantState diverged = fleet.lanes.LaneState(2);
  EXPECT_FALSE(diverged.velocity_W_m_s.allFinite() && diverged.rate_B_rad_s.allFinite() &&
               diverged.attitude_WB.allFinite());
}

}  // namespace
}  // namespace quadtune
