// The post-tune check (docs/architecture.md "Tuner"): the tuned gains flown on every run of the problem
// (every scenario on every airframe of its spread), the runs where they diverge, and the problem's margin
// limits re-checked on the full sweep, which the search only estimated (CoarseMarginOptions). What
// `quadtune tune` reports after the search, usable without it.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "analysis/margins.hpp"
#include "cost/objective.hpp"

namespace quadtune {

/// The margins of one loop with the problem's margin limits: the full sweep for both gains, and the
/// coarse estimate the objective made of the tuned gains.
struct LoopMarginCheck {
  LoopId loop;
  LoopMargins initial, tuned;  ///< full sweep (FullMarginOptions)
  LoopMargins tuned_coarse;    ///< the objective's estimate (CoarseMarginOptions)
};

/// The re-check of the margin limits after the search (only when the problem has margin limits).
struct MarginCheck {
  bool enabled = false;
  MarginLimits limits;  ///< the problem's
  MarginLimits guard;   ///< how much stricter the search's coarse check was
  std::vector<LoopMarginCheck> loops;
  std::vector<std::string> violations;          ///< of the tuned gains, full sweep (empty: the limits hold)
  std::vector<std::string> initial_violations;  ///< of the initial gains, full sweep
  double wall_time_s = 0.0;                     ///< of the full sweeps
  [[nodiscard]] bool hold() const { return violations.empty(); }
};

/// Full-sweep margins of the initial and tuned gains on every margin loop of the objective's problem
/// (nominal airframe at hover), with the objective's coarse estimate of the tuned gains; `threads`
/// measure the loops in parallel (the figures do not depend on it). Not enabled, and nothing measured,
/// when the problem has no margin limits. A loop the controller's rates do not allow to sweep is an
/// invalid measurement with its reason in LoopMargins::note.
[[nodiscard]] MarginCheck CheckMargins(const Objective& objective, const ControllerParams& tuned, int threads = 1);

/// One loop's frequency response for the initial and the tuned gains (tune's Bode and Nyquist figures).
struct LoopResponses {
  LoopId loop;
  LoopMargins initial, tuned;
  bool full_sweep = false;  ///< the margin check's full sweep; else the objective's coarse estimate
};

/// All six loops (rate roll, pitch, yaw, position x, y, z) of the initial and tuned gains on the nominal
/// airframe: the full sweeps of `check` where it measured them, the coarse estimate elsewhere
/// (CoarseMarginOptions, 13–19 dwells; ≈ 0.1–0.2 s a loop against ≈ 0.2–1.5 s for the full sweep).
[[nodiscard]] std::vector<LoopResponses> MeasureResponses(const Objective& objective, const ControllerParams& tuned,
                                                          const MarginCheck& check, int threads = 1);

/// What the tuned gains do on the problem they were tuned for.
struct TunedGainsCheck {
  Evaluation evaluation;  ///< every run of the problem (Objective::EvaluateDetailed of the tuned point)
  MarginCheck margins;    ///< the margin limits on the full sweep
  std::vector<LoopResponses> responses;  ///< MeasureResponses
  /// The runs that diverge, in run order: "step (nominal airframe)", "sine (spread airframe 2)"
  /// (spread airframes counted from 1).
  std::vector<std::string> diverged;
  /// No run diverges (the margin limits are a separate verdict: margins.hold()).
  [[nodiscard]] bool flies() const { return diverged.empty(); }
};

/// The check of the point `tuned_x` of `objective` (e.g. TunerSummary::best_x): every run, the divergent
/// ones named, CheckMargins and MeasureResponses. `threads` fly the runs and measure the loops in parallel; the result
/// does not depend on it (but for MarginCheck::wall_time_s).
[[nodiscard]] TunedGainsCheck CheckTunedGains(const Objective& objective, const Eigen::VectorXd& tuned_x,
                                              int threads = 1);

/// "step (nominal airframe)" or "step (spread airframe N)" for a run of a problem with `spread`.
[[nodiscard]] std::string RunLabel(const RunCost& run, const Spread& spread);

}  // namespace quadtune
