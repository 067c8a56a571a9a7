// Timings of the simulation hot path (docs/architecture.md "Determinism and speed"): one RK4 plant step,
// one closed-loop step (controller Update + plant Step) per controller family, and a whole 10 s,
// 1 kHz step scenario through Simulate(). "items_per_second" is physics steps per second.
// The paper airframe (docs/model.md §1.2): the plant benchmarks with the lagged, delayed motors
// (T_m 0.02 s, τ 4 ms) and with ideal motors; the closed loops with the paper's default ideal motors,
// because DCLIPID's default gains do not hold the 1 m step with T_m 0.02 s and τ 4 ms together (it
// tips over at 1.9 s; cascade and PID fly either way).
#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

#include "core/cascade_controller.hpp"
#include "core/dclipid_controller.hpp"
#include "core/pid_controller.hpp"
#include "core/plant.hpp"
#include "core/simulator.hpp"
#include "tests/core/paper_airframe.hpp"

namespace quadtune {
namespace {

constexpr double kStep_s = 1e-3;
constexpr long kEpisodeSteps = 10000;  // 10 s at 1 kHz, then the run restarts from hover
const Setpoint kStepSetpoint{.position_W_m = Eigen::Vector3d(1.0, 1.0, 1.0)};  // paper Fig. 8a–c

// The plant alone, driven by small varied rotor commands around hover (prepared outside the timed
// loop) so that the motor lag and the rigid body both move. Restarts from hover every 10 s.
void PlantStep(benchmark::State& state, const Airframe& airframe) {
  Plant plant(airframe, kStep_s);
  std::vector<Eigen::Vector4d> commands(1024);
  for (std::size_t k = 0; k < commands.size(); ++k) {
    for (int i = 0; i < 4; ++i) {
      commands[k][i] = airframe.HoverSpeed() + 5.0 * std::sin(0.0123 * static_cast<double>(k) + 1.7 * i);
    }
  }
  long k = 0;
  for (auto _ : state) {
    if (k == kEpisodeSteps) {
      plant.ResetToHover(Eigen::Vector3d::Zero());
      k = 0;
    }
    plant.Step(commands[static_cast<std::size_t>(k) & 1023]);
    benchmark::DoNotOptimize(plant.state());
    ++k;
  }
  if (!plant.state().position_W_m.allFinite()) state.SkipWithError("plant state became non-finite");
  state.SetItemsProcessed(state.iterations());
}

void BM_PlantStep(benchmark::State& s) { PlantStep(s, test::PaperAirframe(0.02, 0.004)); }
void BM_PlantStep_ideal(benchmark::State& s) { PlantStep(s, test::PaperAirframe()); }

// One closed-loop step: controller Update at 1 kHz + plant Step. The vehicle flies the paper's 1 m
// step on all three axes and restarts from hover (plant and controller reset, a few ns once per
// 10 000 steps) every 10 s, so the timed mix is the tuner's workload: transient and settled flight.
template <class Controller, class Params>
void ClosedLoopStep(benchmark::State& state, const Params& params) {
  const Airframe airframe = test::PaperAirframe();
  Plant plant(airframe, kStep_s);
  Controller controller(airframe, params);
  long k = 0;
  for (auto _ : state) {
    if (k == kEpisodeSteps) {
      plant.ResetToHover(Eigen::Vector3d::Zero());
      controller.Reset();
      k = 0;
    }
    const Eigen::Vector4d command = controller.Update(plant.state(), kStepSetpoint);
    plant.Step(command);
    benchmark::DoNotOptimize(plant.state());
    ++k;
  }
  if (CheckState(plant.state(), Eigen::Vector3d::Zero(), SimulationOptions{}) != SimulationStatus::kCompleted) {
    state.SkipWithError("the closed loop diverged");
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_ClosedLoopStep_cascade(benchmark::State& s) { ClosedLoopStep<CascadeController>(s, CascadeParams{}); }
void BM_ClosedLoopStep_dclipid(benchmark::State& s) { ClosedLoopStep<DclipidController>(s, DclipidParams{}); }
void BM_ClosedLoopStep_pid(benchmark::State& s) { ClosedLoopStep<PidController>(s, PidControllerParams{}); }

// A whole scenario as the cost function runs it: reset, 10 s of the 1 m step through Simulate() with
// its divergence checks, no observer work. items = physics steps.
template <class Controller, class Params>
void StepScenario10s(benchmark::State& state, const Params& params) {
  const Airframe airframe = test::PaperAirframe();
  Plant plant(airframe, kStep_s);
  Controller controller(airframe, params);
  const SimulationOptions options{.duration_s = 10.0, .physics_rate_hz = 1000.0};
  long steps = 0;
  for (auto _ : state) {
    plant.ResetToHover(Eigen::Vector3d::Zero());
    controller.Reset();
    const SimulationResult result =
        Simulate(plant, controller, [](double) { return kStepSetpoint; }, options, [](const Sample&) {});
    if (result.diverged()) {
      state.SkipWithError("the scenario diverged");
      break;
    }
    benchmark::DoNotOptimize(plant.state());
    steps += result.steps;
  }
  state.SetItemsProcessed(steps);
}

void BM_StepScenario10s_cascade(benchmark::State& s) { StepScenario10s<CascadeController>(s, CascadeParams{}); }
void BM_StepScenario10s_dclipid(benchmark::State& s) { StepScenario10s<DclipidController>(s, DclipidParams{}); }
void BM_StepScenario10s_pid(benchmark::State& s) { StepScenario10s<PidController>(s, PidControllerParams{}); }

BENCHMARK(BM_PlantStep);
BENCHMARK(BM_PlantStep_ideal);
BENCHMARK(BM_ClosedLoopStep_cascade);
BENCHMARK(BM_ClosedLoopStep_dclipid);
BENCHMARK(BM_ClosedLoopStep_pid);
BENCHMARK(BM_StepScenario10s_cascade)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StepScenario10s_dclipid)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StepScenario10s_pid)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace quadtune

BENCHMARK_MAIN();
