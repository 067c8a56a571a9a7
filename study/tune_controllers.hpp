// `compare --tune`: every controller family tuned with the same cost, budget and seed — the problem's
// scenarios, spread, limits, simulation and optimiser settings — starting from its own gains. The
// problem's own family keeps the problem's parameter list, ties and bounds; the other families search
// all their tunable parameters, tied with the same axis symmetry the problem declares (y follows x,
// pitch follows roll), in their default search ranges.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "cost/objective.hpp"
#include "cost/problem.hpp"
#include "optimize/tuner.hpp"

namespace quadtune {

/// `problem` with `initial` as the starting gains; for another family than the problem's (or for every
/// family with `all_parameters`), the tuned list and bounds are cleared (all tunable parameters,
/// default ranges) and the ties are the problem's axis symmetry carried over. `rule` (if not null)
/// receives what was done, in words.
Problem FamilyProblem(const Problem& problem, const ControllerParams& initial, std::string* rule = nullptr,
                      bool all_parameters = false);

/// The (component → component) maps of the ties that differ in one dotted component, e.g. ("y", "x"),
/// ("pitch", "roll").
std::vector<std::pair<std::string, std::string>> SymmetryOfTies(
    const std::vector<std::pair<std::string, std::string>>& ties);

/// (follower, leader) ties for the tunable parameters of `params` under the symmetry maps.
std::vector<std::pair<std::string, std::string>> SymmetryTies(
    const ControllerParams& params, const std::vector<std::pair<std::string, std::string>>& symmetry);

struct FamilyTuning {
  std::string family;
  std::string rule;  ///< which parameters were searched, in words
  Problem problem;   ///< as tuned
  std::vector<ParameterInfo> parameters;  ///< searched, in vector order
  TunerSummary summary;
  ControllerParams tuned;
  double bundled_cost = 0.0;  ///< the objective at the starting gains as given
  Evaluation check;           ///< the tuned gains on every run of the problem
};

/// Tunes `initial` on FamilyProblem(problem, initial, all_parameters) with `options` (throws std::invalid_argument for
/// a problem the objective rejects).
FamilyTuning TuneFamily(const Problem& problem, const ControllerParams& initial, const TunerOptions& options,
                        bool all_parameters = false);

}  // namespace quadtune
