// PlantLanes: kLanes vehicles of the paper airframe stepped together as SIMD lanes, under the varied
// commands of BM_PlantStep (bench/quadtune_bench.cpp), each lane at its own phase. items = vehicle-steps
// (iterations × kLanes), so items_per_second compares with BM_PlantStep's.
#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

#include "core/plant_lanes.hpp"
#include "tests/core/paper_airframe.hpp"

namespace quadtune {
namespace {

constexpr double kStep_s = 1e-3;
constexpr long kEpisodeSteps = 10000;  // 10 s at 1 kHz, then every lane restarts from hover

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

BENCHMARK(BM_PlantStepLanes);
BENCHMARK(BM_PlantStepLanes_ideal);

}  // namespace
}  // namespace quadtune
