// Which instruction set the SIMD lanes (core/plant_lanes, core/cascade_lanes) run on. Each lane kernel is
// compiled three times: for the x86-64 baseline (SSE2), for AVX2 and for AVX-512F, all without fused
// multiply-adds (core/CMakeLists.txt), so the three give the same bits; the best the CPU has is chosen at
// start-up. Tests and benchmarks can pick another one to check or time every kernel the CPU can run.
#pragma once

#include <string_view>
#include <vector>

namespace quadtune {

enum class LaneIsa { kBaseline, kAvx2, kAvx512 };

/// "baseline", "avx2", "avx512".
[[nodiscard]] std::string_view LaneIsaName(LaneIsa isa);
/// Every kernel this CPU (and its operating system) can run, baseline first.
[[nodiscard]] std::vector<LaneIsa> SupportedLaneIsas();
/// The kernel the lanes run now: the best supported one (or the one the environment variable
/// QUADTUNE_LANE_ISA names, if supported) unless SetLaneIsa chose another.
[[nodiscard]] LaneIsa ActiveLaneIsa();
/// Makes every lane kernel run on `isa` from now on (for tests and benchmarks; the bits do not change).
/// Throws std::invalid_argument when the CPU cannot run it.
void SetLaneIsa(LaneIsa isa);

}  // namespace quadtune
