#include "core/lane_isa.hpp"

#include <atomic>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace quadtune {
namespace {

bool Supported(LaneIsa isa) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  // libgcc's CPU check also asks the operating system (XGETBV) whether it saves the AVX / AVX-512 registers.
  switch (isa) {
    case LaneIsa::kBaseline: return true;
    case LaneIsa::kAvx2: return __builtin_cpu_supports("avx2");
    case LaneIsa::kAvx512: return __builtin_cpu_supports("avx512f");
  }
  return false;
#else
  return isa == LaneIsa::kBaseline;
#endif
}

LaneIsa Best() {
  for (const LaneIsa isa : {LaneIsa::kAvx512, LaneIsa::kAvx2}) {
    if (Supported(isa)) return isa;
  }
  return LaneIsa::kBaseline;
}

// The best kernel, or the one QUADTUNE_LANE_ISA names (baseline, avx2, avx512) when the CPU has it: for
// timing one kernel against another in a whole command (an unknown or unsupported name is ignored).
LaneIsa AtStartUp() {
  const char* chosen = std::getenv("QUADTUNE_LANE_ISA");
  if (chosen != nullptr) {
    for (const LaneIsa isa : {LaneIsa::kBaseline, LaneIsa::kAvx2, LaneIsa::kAvx512}) {
      if (LaneIsaName(isa) == chosen && Supported(isa)) return isa;
    }
  }
  return Best();
}

// Relaxed: which kernel runs never changes a result, only its speed.
std::atomic<LaneIsa>& Active() {
  static std::atomic<LaneIsa> active{AtStartUp()};
  return active;
}

}  // namespace

std::string_view LaneIsaName(LaneIsa isa) {
  switch (isa) {
    case LaneIsa::kBaseline: return "baseline";
    case LaneIsa::kAvx2: return "avx2";
    case LaneIsa::kAvx512: return "avx512";
  }
  return "?";
}

std::vector<LaneIsa> SupportedLaneIsas() {
  std::vector<LaneIsa> isas;
  for (const LaneIsa isa : {LaneIsa::kBaseline, LaneIsa::kAvx2, LaneIsa::kAvx512}) {
    if (Supported(isa)) isas.push_back(isa);
  }
  return isas;
}

LaneIsa ActiveLaneIsa() { return Active().load(std::memory_order_relaxed); }

void SetLaneIsa(LaneIsa isa) {
  if (!Supported(isa)) {
    throw std::invalid_argument("SetLaneIsa: this CPU cannot run the " + std::string(LaneIsaName(isa)) + " lanes");
  }
  Active().store(isa, std::memory_order_relaxed);
}

}  // namespace quadtune
