#include "app/progress_line.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string_view>
#include <utility>

namespace quadtune::app {

std::string DurationText(double seconds) {
  char buffer[32];
  if (seconds < 60.0) {
    std::snprintf(buffer, sizeof buffer, "%.0f s", seconds);
  } else {
    const long s = std::lround(seconds);
    std::snprintf(buffer, sizeof buffer, "%ld:%02ld min", s / 60, s % 60);
  }
  return buffer;
}

SearchProgressLine::SearchProgressLine(std::ostream& err, bool enabled, const TunerOptions& options, std::string label)
    : err_(err), enabled_(enabled), options_(options), label_(std::move(label)),
      planned_(1 + (options.run_global ? options.global.max_evaluations : 0) +
               (options.run_local ? options.local.max_evaluations : 0)) {}

void SearchProgressLine::Update(const TuneProgress& p, bool stopping) {
  if (!enabled_) return;
  const bool local = std::string_view(p.stage) == "local";
  if (local && !in_local_) in_local_ = true, global_done_ = last_global_;
  if (!local) last_global_ = p.evaluations;
  const Clock::time_point now = Clock::now();
  if (drawn_ && now - last_draw_ < std::chrono::milliseconds(200) && p.evaluations != p.max_evaluations) return;
  last_draw_ = now;
  const int done = 1 + (in_local_ ? global_done_ : 0) + p.evaluations;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double remaining = done > 0 ? std::max(0, planned_ - done) * elapsed / done : 0.0;
  char line[320];
  std::snprintf(line, sizeof line, "%s%s%s %s  %d/%d evaluations  best %.6g  %s elapsed, ~%s left%s", label_.c_str(),
                label_.empty() ? "" : " ", p.stage, (local ? options_.local : options_.global).algorithm.c_str(),
                p.evaluations, p.max_evaluations, p.best_cost, DurationText(elapsed).c_str(),
                DurationText(remaining).c_str(), stopping ? "  (stopping)" : "");
  std::string text = line;
  const std::size_t width = text.size();
  if (text.size() < width_) text.append(width_ - text.size(), ' ');
  width_ = width;
  err_ << "\r" << text << std::flush;
  drawn_ = true;
}

void SearchProgressLine::Finish() {
  if (drawn_) err_ << "\n";
  drawn_ = false;
}

}  // namespace quadtune::app
