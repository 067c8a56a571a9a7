// The lane (SIMD) forms of the hot path, kLanes vehicles of the paper airframe at once; items =
// vehicle-steps (iterations × kLanes), so items_per_second compares with the one-vehicle benchmarks of
// bench/quadtune_bench.cpp:
//   BM_PlantStepLanes(_ideal)            PlantLanes under BM_PlantStep's varied commands, each lane at its own phase
//   BM_ClosedLoopStepLanes_<family>      CascadeLanes::Update + PlantLanes::Step, BM_ClosedLoopStep_<family>'s flight
//                                        (cascade, dclipid)
//   BM_StepScenario10sLanes_cascade      RunScenariosInLanes of eight 10 s step runs (what the objective does)
// The plain names run the lane kernel the CPU would pick (AVX-512 where it has it); .../baseline, .../avx2
// and .../avx512 run that kernel (core/lane_isa.hpp), skipped where the CPU lacks it.
#include <cmath>
#include <string>
#include <utility>
#include <stdexcept>
#include <vector>

#include <benchmark/benchmark.h>

#include "core/cascade_lanes.hpp"
#include "core/lane_isa.hpp"
#include "core/plant_lanes.hpp"
#include "cost/run_lanes.hpp"
#include "cost/scenario.hpp"
#include "tests/core/paper_airframe.hpp"

namespace quadtune {
namespace {

constexpr double kStep_s = 1e-3;
constexpr long kEpisodeSteps = 10000;  // 10 s at 1 kHz, then every lane restarts from hover

// Runs `bench` on lane kernel `isa`, then goes back to the best one.
template <class Bench>
void OnLaneIsa(benchmark::State& state, LaneIsa isa, Bench bench) {
  const LaneIsa before = ActiveLaneIsa();
  try {
    SetLaneIsa(isa);
  } catch (const std::invalid_argument& e) {
    state.SkipWithError(e.what());
    return;
  }
  bench(state);
  SetLaneIsa(before);
}

void PlantStepLanes(benchmark::State& state, const Airframe& airframe) {
  PlantLanes lanes(airframe, kStep_s);
  struct LaneCommands {
    double speed_rad_s[4][kLanes];
  };
  std::vector<LaneCommands> commands(1024);
  for (std::size_t k = 0; k < commands.size(); ++k) {
    for (int v = 0; v < kLanes; ++v) {
      const std::size_t phase = (k + 256 * static_cast<std::size_t>(v)) & 1023;  // lanes apart in time
      for (int i = 0; i < 4; ++i) {
        commands[k].speed_rad_s[i][v] =
            airframe.HoverSpeed() + 5.0 * std::sin(0.0123 * static_cast<double>(phase) + 1.7 * i);
      }
    }
  }
  long k = 0;
  for (auto _ : state) {
    if (k == kEpisodeSteps) {
      for (int v = 0; v < kLanes; ++v) lanes.ResetLaneToHover(v, airframe, Eigen::Vector3d::Zero());
      k = 0;
    }
    lanes.Step(commands[static_cast<std::size_t>(k) & 1023].speed_rad_s);
    benchmark::DoNotOptimize(lanes.states());
    ++k;
  }
  for (int v = 0; v < kLanes; ++v) {
    if (!lanes.LaneState(v).position_W_m.allFinite()) state.SkipWithError("a lane's state became non-finite");
  }
  state.SetItemsProcessed(state.iterations() * kLanes);
}

void BM_PlantStepLanes(benchmark::State& s) { PlantStepLanes(s, test::PaperAirframe(0.02, 0.004)); }
void BM_PlantStepLanes_ideal(benchmark::State& s) { PlantStepLanes(s, test::PaperAirframe()); }

// One closed-loop step of every lane: the cascade's Update at 1 kHz and the plant's Step, flying the
// paper's 1 m step on all axes from hover and restarting every 10 s, as BM_ClosedLoopStep_cascade.
template <class Params>
void ClosedLoopStepLanes(benchmark::State& state, const Params& params) {
  const Airframe airframe = test::PaperAirframe();
  PlantLanes plant(airframe, kStep_s);
  CascadeLanes controller(airframe, params);
  Setpoint setpoints[kLanes];
  for (Setpoint& s : setpoints) s.position_W_m = Eigen::Vector3d(1.0, 1.0, 1.0);
  double command[4][kLanes];
  long k = 0;
  for (auto _ : state) {
    if (k == kEpisodeSteps) {
      for (int v = 0; v < kLanes; ++v) plant.ResetLaneToHover(v, airframe, Eigen::Vector3d::Zero());
      controller.Reset();
      k = 0;
    }
    controller.Update(plant.states(), setpoints, command);
    plant.Step(command);
    benchmark::DoNotOptimize(plant.states());
    ++k;
  }
  for (int v = 0; v < kLanes; ++v) {
    if (CheckState(plant.LaneState(v), Eigen::Vector3d::Zero(), SimulationOptions{}) != SimulationStatus::kCompleted) {
      state.SkipWithError("a lane's closed loop diverged");
    }
  }
  state.SetItemsProcessed(state.iterations() * kLanes);
}

void BM_ClosedLoopStepLanes_cascade(benchmark::State& s) { ClosedLoopStepLanes(s, CascadeParams{}); }
void BM_ClosedLoopStepLanes_dclipid(benchmark::State& s) { ClosedLoopStepLanes(s, DclipidParams{}); }

// kLanes whole 10 s, 1 kHz step runs through RunScenariosInLanes (setpoints, divergence checks, the
// scenario meters): time per batch; items = its kLanes × 10 000 vehicle-steps.
void BM_StepScenario10sLanes_cascade(benchmark::State& state) {
  const Airframe airframe = test::PaperAirframe();
  const Scenario scenario = PaperStepScenario();
  const LaneRun run{&airframe, &airframe, &scenario};
  LaneRun runs[kLanes];
  for (LaneRun& r : runs) r = run;
  long steps = 0;
  for (auto _ : state) {
    const std::vector<ScenarioFigures> figures = RunScenariosInLanes(runs, CascadeParams{}, SimulationOptions{});
    for (const ScenarioFigures& f : figures) {
      if (f.result.diverged()) state.SkipWithError("a run diverged");
      steps += f.result.steps;
    }
    benchmark::DoNotOptimize(figures);
  }
  state.SetItemsProcessed(steps);
}

BENCHMARK(BM_PlantStepLanes);
BENCHMARK(BM_PlantStepLanes_ideal);
BENCHMARK(BM_ClosedLoopStepLanes_cascade);
BENCHMARK(BM_ClosedLoopStepLanes_dclipid);
BENCHMARK(BM_StepScenario10sLanes_cascade)->Unit(benchmark::kMillisecond);
// The same benchmarks on each lane kernel, named <benchmark>/<kernel>.
const bool kPerKernelRegistered = [] {
  using Bench = void (*)(benchmark::State&);
  const std::pair<const char*, Bench> benches[] = {{"BM_PlantStepLanes", BM_PlantStepLanes},
                                                   {"BM_ClosedLoopStepLanes_cascade", BM_ClosedLoopStepLanes_cascade},
                                                   {"BM_ClosedLoopStepLanes_dclipid", BM_ClosedLoopStepLanes_dclipid},
                                                   {"BM_StepScenario10sLanes_cascade", BM_StepScenario10sLanes_cascade}};
  for (const auto& [name, bench] : benches) {
    for (const LaneIsa isa : {LaneIsa::kBaseline, LaneIsa::kAvx2, LaneIsa::kAvx512}) {
      const std::string full = std::string(name) + "/" + std::string(LaneIsaName(isa));
      benchmark::RegisterBenchmark(full.c_str(), [isa, b = bench](benchmark::State& state) { OnLaneIsa(state, isa, b); });
    }
  }
  return true;
}();

}  // namespace
}  // namespace quadtune
