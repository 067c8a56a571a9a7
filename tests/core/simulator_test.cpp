// Closed-loop determinism (docs/architecture.md "Determinism and speed"): the same controller, airframe
// and setpoint give bit-identical state sequences, run after run and after Reset().
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "core/cascade_controller.hpp"
#include "core/dclipid_controller.hpp"
#include "core/pid_controller.hpp"
#include "core/plant.hpp"
#include "core/simulator.hpp"
#include "tests/core/paper_airframe.hpp"

namespace quadtune {
namespace {

struct Row {
  PlantState state;
  Eigen::Vector4d command;
};

template <class Controller>
std::vector<Row> Run(const Airframe& airframe, Controller& controller, SimulationResult* result) {
  Plant plant(airframe, 1e-3);
  plant.ResetToHover(Eigen::Vector3d::Zero());
  std::vector<Row> rows;
  const Setpoint step{.position_W_m = Eigen::Vector3d(1.0, 1.0, 1.0)};
  *result = Simulate(plant, controller, [&](double) { return step; }, SimulationOptions{.duration_s = 5.0},
                     [&](const Sample& s) { rows.push_back({s.state, s.command_rad_s}); });
  return rows;
}

template <class Vector>
bool Same(const Vector& a, const Vector& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

bool BitIdentical(const Row& a, const Row& b) {
  return Same(a.state.position_W_m, b.state.position_W_m) && Same(a.state.velocity_W_m_s, b.state.velocity_W_m_s) &&
         Same(a.state.attitude_WB, b.state.attitude_WB) && Same(a.state.rate_B_rad_s, b.state.rate_B_rad_s) &&
         Same(a.state.rotor_speed_rad_s, b.state.rotor_speed_rad_s) && Same(a.command, b.command);
}

template <class Controller, class Params>
void ExpectDeterministic(const Params& params) {
  const Airframe airframe = test::PaperAirframe();
  SimulationResult r1, r2, r3;
  Controller c1(airframe, params), c2(airframe, params);
  const std::vector<Row> first = Run(airframe, c1, &r1);
  const std::vector<Row> second = Run(airframe, c2, &r2);
  c1.Reset();  // a reset controller is as good as a new one
  const std::vector<Row> third = Run(airframe, c1, &r3);
  ASSERT_EQ(r1.status, SimulationStatus::kCompleted) << ToString(r1.status);
  ASSERT_EQ(first.size(), 5001u);
  ASSERT_EQ(second.size(), first.size());
  ASSERT_EQ(third.size(), first.size());
  for (std::size_t k = 0; k < first.size(); ++k) {
    ASSERT_TRUE(BitIdentical(first[k], second[k])) << "row " << k;
    ASSERT_TRUE(BitIdentical(first[k], third[k])) << "row " << k << " after Reset()";
  }
  // The run is not trivial: the vehicle flew most of the way to (1, 1, 1).
  EXPECT_LT((first.back().state.position_W_m - Eigen::Vector3d(1, 1, 1)).norm(), 0.5);
}

TEST(SimulatorDeterminism, CascadeRunsAreBitIdentical) { ExpectDeterministic<CascadeController>(CascadeParams{}); }
TEST(SimulatorDeterminism, DclipidRunsAreBitIdentical) { ExpectDeterministic<DclipidController>(DclipidParams{}); }
TEST(SimulatorDeterminism, PidRunsAreBitIdentical) { ExpectDeterministic<PidController>(PidControllerParams{}); }

}  // namespace
}  // namespace quadtune
