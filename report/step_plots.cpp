#include "report/step_plots.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/format.hpp"

namespace quadtune {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
const char* const kRunColours[] = {"#1f77b4", "#2ca02c", "#d62728", "#ff7f0e", "#9467bd"};
const char* const kMotorColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd"};

std::string RunColour(const std::vector<LabelledInnerLoopSteps>& runs, std::size_t r) {
  return runs[r].colour.empty() ? kRunColours[r % 5] : runs[r].colour;
}

// Seconds, or "-" where not reached.
std::string Seconds(double t) { return std::isfinite(t) ? Format("%.3f s", t) : "-"; }

std::vector<double> Scaled(const std::vector<double>& v, double k) {
  std::vector<double> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = k * v[i];
  return out;
}

std::string RunLabel(const LabelledInnerLoopSteps& run, const InnerLoopStepResponse& s) {
  std::string label = run.label;
  if (s.result.diverged()) label += Format(" (diverged at t = %.2f s)", s.result.end_time_s);
  const double overshoot = s.metrics.overshoot_percent;
  return label + ": rise " + Seconds(s.metrics.rise_time_s) + ", OS " +
         (std::isfinite(overshoot) ? Format("%.1f %%", overshoot) : std::string("-")) + ", settled " +
         Seconds(s.metrics.settling_time_s);
}

PlotPanel ResponsePanel(const std::vector<LabelledInnerLoopSteps>& runs, int axis) {
  const InnerLoopStepResponse& first = runs.front().axes[axis];
  const InnerLoop loop = first.options.loop;
  const bool single = runs.size() == 1;
  PlotPanel p{.x_label = "time t [s]",
              .y_label = std::string(BodyAxisName(axis)) + (loop == InnerLoop::kRate ? " rate [deg/s]" : " angle [deg]")};
  p.curves.push_back({.label = "setpoint", .x = first.time_s, .y = Scaled(first.setpoint, kDeg), .colour = "#000000",
                      .width = 1.5, .dashed = true});
  // The ±2 % band of the settling time, from the step on.
  const double a = first.options.amplitude, t0 = first.options.step_time_s, t1 = first.time_s.back();
  for (const double level : {0.98, 1.02}) {
    p.curves.push_back({.label = level < 1.0 ? "+-2 % band" : "", .x = {t0, t1}, .y = {kDeg * level * a, kDeg * level * a},
                        .colour = "#999999", .width = 1.0, .dashed = true});
  }
  // y range: the responses (a diverged one cut at −1 … 2 steps) with room for the key on the side the
  // step leaves free (below a step up, above a step down).
  const double step = kDeg * std::fabs(a), sign = a > 0.0 ? 1.0 : -1.0;
  double low = 0.0, high = step;  // in the step's direction
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const InnerLoopStepResponse& s = runs[r].axes[axis];
    p.curves.push_back({.label = single ? runs[r].label : RunLabel(runs[r], s), .x = s.time_s,
                        .y = Scaled(s.response, kDeg), .colour = RunColour(runs, r),
                        .width = r + 1 == runs.size() ? 2.0 : 1.5});
    for (const double y : p.curves.back().y) {
      if (!std::isfinite(y)) continue;
      low = std::min(low, std::max(sign * y, -step));
      high = std::max(high, std::min(sign * y, 2.0 * step));
    }
  }
  const double key_room = (single ? 0.45 : 0.3 + 0.12 * static_cast<double>(runs.size())) * (high - low);
  const double from = low - key_room, to = high + 0.08 * (high - low);
  p.y_range = sign > 0.0 ? std::make_pair(from, to) : std::make_pair(-to, -from);
  p.key_position = sign > 0.0 ? "bottom right" : "top right";
  if (single) {  // the figures at their instants; with several runs the key carries them
    const InnerLoopStepResponse& s = first;
    if (s.result.diverged()) p.curves.back().label += Format(" (diverged at t = %.2f s)", s.result.end_time_s);
    if (std::isfinite(s.rise_start_s)) p.markers.push_back({.x = s.rise_start_s, .label = "10 %", .label_height = 0.86});
    if (std::isfinite(s.rise_end_s)) {
      p.markers.push_back({.x = s.rise_end_s, .label = "90 %: rise " + Seconds(s.metrics.rise_time_s), .label_height = 0.79});
    }
    if (std::isfinite(s.peak_time_s) && s.metrics.overshoot_percent > 0.05) {
      p.markers.push_back({.x = s.peak_time_s, .label = Format("peak: overshoot %.1f %%", s.metrics.overshoot_percent),
                           .label_height = 0.72});
    }
    if (std::isfinite(s.metrics.settling_time_s)) {
      p.markers.push_back({.x = t0 + s.metrics.settling_time_s, .label = "settled " + Seconds(s.metrics.settling_time_s),
                           .label_height = 0.65});
    } else {
      p.curves.back().label += " (not settled)";
    }
  }
  return p;
}

PlotPanel MotorPanel(const std::vector<LabelledInnerLoopSteps>& runs, int axis) {
  const InnerLoopStepResponse& first = runs.front().axes[axis];
  const bool single = runs.size() == 1;
  PlotPanel p{.x_label = "time t [s]",
              .y_label = std::string("motor commands, ") + BodyAxisName(axis) + " step [Omega_cmd / Omega_max]"};
  p.key_position = "top right";
  const double low = first.speed_min_rad_s / first.speed_max_rad_s;
  const double t0 = first.time_s.front(), t1 = first.time_s.back();
  p.curves.push_back({.label = "speed limits", .x = {t0, t1}, .y = {1.0, 1.0}, .colour = "#d62728", .width = 1.0,
                      .dashed = true});
  p.curves.push_back({.label = "", .x = {t0, t1}, .y = {low, low}, .colour = "#d62728", .width = 1.0, .dashed = true});
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const InnerLoopStepResponse& s = runs[r].axes[axis];
    for (int m = 0; m < 4; ++m) {
      PlotCurve c{.x = s.time_s, .width = single ? 1.5 : 1.0};
      c.y.resize(s.time_s.size());
      for (std::size_t k = 0; k < s.time_s.size(); ++k) c.y[k] = s.CommandFraction(k, m);
      const std::string at_limit = Format("at a limit %.1f %%", 100.0 * s.saturated_fraction);
      if (single) {
        c.label = "motor " + std::to_string(m + 1) + (m == 3 ? " (" + at_limit + ")" : "");
        c.colour = kMotorColours[m];
      } else {
        c.label = m == 0 ? runs[r].label + " (4 motors, " + at_limit + ")" : "";
        c.colour = RunColour(runs, r);
      }
      p.curves.push_back(std::move(c));
    }
  }
  p.y_range = std::make_pair(std::min(0.0, low) - 0.05, 1.1);
  return p;
}

}  // namespace

PlotFigure InnerLoopStepFigure(const std::vector<LabelledInnerLoopSteps>& runs, const std::string& title) {
  if (runs.empty()) throw std::invalid_argument("InnerLoopStepFigure: expected at least one run");
  const InnerLoop loop = runs.front().axes[0].options.loop;
  for (const LabelledInnerLoopSteps& run : runs) {
    for (int axis = 0; axis < 3; ++axis) {
      const InnerLoopStepResponse& s = run.axes[axis];
      if (s.options.loop != loop || s.options.axis != axis || s.time_s.empty()) {
        throw std::invalid_argument("InnerLoopStepFigure: expected the roll, pitch and yaw " +
                                    std::string(InnerLoopName(loop)) + " steps of every run, found another step in '" +
                                    run.label + "'");
      }
    }
  }
  PlotFigure f{.title = title, .width_px = 1500, .height_px = 900, .columns = 3};
  for (int axis = 0; axis < 3; ++axis) f.panels.push_back(ResponsePanel(runs, axis));
  for (int axis = 0; axis < 3; ++axis) f.panels.push_back(MotorPanel(runs, axis));
  return f;
}

void PlotInnerLoopSteps(const std::vector<LabelledInnerLoopSteps>& runs, const std::string& title, OutputFile& output) {
  PlotPanels(InnerLoopStepFigure(runs, title), output);
}

std::string InnerLoopStepBrief(const InnerLoopStepResponse& s) {
  const char* unit = InnerLoopUnit(s.options.loop);
  const double overshoot = s.metrics.overshoot_percent;
  return "rise " + Seconds(s.metrics.rise_time_s) + ", overshoot " +
         (std::isfinite(overshoot) ? Format("%.1f %%", overshoot) : std::string("-")) + ", settled " +
         Seconds(s.metrics.settling_time_s) + ", ss error " + Format("%.1e %s", s.steady_state_error, unit) +
         ", at a limit " + Format("%.1f %%", 100.0 * s.saturated_fraction);
}

}  // namespace quadtune
