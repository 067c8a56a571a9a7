// The progress line of a search (tune, compare --tune): stage, algorithm, evaluations, best cost, elapsed and
// remaining time, redrawn in place on stderr at most five times a second. Drawn only when enabled (the
// commands enable it when stderr is a terminal and --quiet is not given), so logs and pipes stay clean.
#pragma once

#include <chrono>
#include <cstddef>
#include <ostream>
#include <string>

#include "optimize/tuner.hpp"

namespace quadtune::app {

/// "12 s" below a minute, else "3:05 min".
std::string DurationText(double seconds);

class SearchProgressLine {
 public:
  /// `label` opens the line ("tuning dclipid:"); `options` gives the stages' algorithms and budgets, from which
  /// the remaining time is estimated. `options` must outlive this.
  SearchProgressLine(std::ostream& err, bool enabled, const TunerOptions& options, std::string label = "");

  /// Redraws the line for `progress` (not more often than every 200 ms, but always at a stage's last
  /// evaluation); `stopping` adds "(stopping)" while a Ctrl-C is being honoured.
  void Update(const TuneProgress& progress, bool stopping = false);
  /// Ends the line (a newline) if one was drawn.
  void Finish();

 private:
  using Clock = std::chrono::steady_clock;
  std::ostream& err_;
  bool enabled_;
  const TunerOptions& options_;
  std::string label_;
  int planned_;  // evaluations of both stages and the initial point
  Clock::time_point start_ = Clock::now(), last_draw_{};
  bool in_local_ = false, drawn_ = false;
  int global_done_ = 0, last_global_ = 0;
  std::size_t width_ = 0;  // of the last line drawn, to blank what a shorter one leaves
};

}  // namespace quadtune::app
