// Runs a check once on every lane kernel this CPU can run (core/lane_isa.hpp: baseline, AVX2, AVX-512),
// so that each compiled body is held to the scalar code's bits, not only the one the CPU would pick.
#pragma once

#include <string>

#include <gtest/gtest.h>

#include "core/lane_isa.hpp"

namespace quadtune::test {

template <class Check>
void OnEveryLaneIsa(Check&& check) {
  const LaneIsa before = ActiveLaneIsa();
  for (const LaneIsa isa : SupportedLaneIsas()) {
    SCOPED_TRACE("lane kernel " + std::string(LaneIsaName(isa)));
    SetLaneIsa(isa);
    check();
  }
  SetLaneIsa(before);
}

}  // namespace quadtune::test
