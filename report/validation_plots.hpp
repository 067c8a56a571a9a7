// The figures of `quadtune validate` (docs/validation.md §3): how the cases' costs are distributed, which
// dispersed quantities the failures follow (a failure map of the two that drive them most), and how the
// cases' loop margins are distributed against their limits.
#pragma once

#include "analysis/margins.hpp"
#include "optimize/validation.hpp"
#include "report/plot.hpp"

namespace quadtune {

/// Per scenario a histogram of the cases' weighted cost; last, the distribution function of the case
/// cost with the failed cases marked. Needs at least one case.
[[nodiscard]] PlotFigure CostDistributionFigure(const ValidationResult& result);

/// The two dispersed quantities whose failure rate varies most across their tenths, one against the
/// other, each case a point (failed ones red). With one dispersed quantity: it against the case cost.
[[nodiscard]] PlotFigure FailureMapFigure(const ValidationResult& result);

/// Per margin loop, histograms of the gain and phase margins with the limits marked (cases measured
/// with margins only; loops without a crossover in the sweep count at the sweep's edge and are not drawn).
[[nodiscard]] PlotFigure MarginDistributionFigure(const ValidationResult& result, const MarginLimits& limits);

}  // namespace quadtune
