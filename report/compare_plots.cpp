#include "report/compare_plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "report/compare_tables.hpp"
#include "report/frequency_plots.hpp"
#include "report/step_plots.hpp"

namespace quadtune {
namespace {

const char* kAxes[] = {"x", "y", "z"};

// The paper's colours (Fig. 11 and Fig. 13: PID red, cascade green, DCLIPID blue).
std::string Colour(const std::string& family) {
  if (family == "dclipid") return "#1f77b4";
  if (family == "cascade") return "#2ca02c";
  return "#d62728";
}

std::string Label(const ControllerResults& r, const ExperimentRun& run) {
  std::string label = FamilyTitle(r.controller.family);
  if (run.figures.result.diverged()) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, " (diverged at t = %.1f s)", run.figures.result.end_time_s);
    label += buffer;
  }
  return label;
}

// Largest |value| over the runs that did not diverge (for a y range that a diverged run does not blow up).
double Extent(const std::vector<const std::vector<double>*>& values) {
  double m = 0.0;
  for (const auto* v : values) {
    for (const double x : *v) {
      if (std::isfinite(x)) m = std::max(m, std::abs(x));
    }
  }
  return m;
}

bool AnyDiverged(const std::vector<ControllerResults>& results, ExperimentRun ControllerResults::*run) {
  return std::any_of(results.begin(), results.end(),
                     [&](const ControllerResults& r) { return (r.*run).figures.result.diverged(); });
}

// Position per axis against time, the setpoint dashed (step and sine).
PlotFigure Tracking(const std::vector<ControllerResults>& results, ExperimentRun ControllerResults::*run,
                    const std::string& title, const char* setpoint_label, const char* key_position) {
  PlotFigure f{.title = title};
  const bool diverged = AnyDiverged(results, run);
  for (int i = 0; i < 3; ++i) {
    PlotPanel p{.x_label = "time t [s]", .y_label = std::string("position ") + kAxes[i] + " [m]"};
    p.key_position = key_position;
    const ExperimentRun& first = results.front().*run;
    p.curves.push_back({.label = setpoint_label, .x = first.series.time_s, .y = first.series.setpoint_W_m[i],
                        .colour = "#000000", .width = 1.5, .dashed = true});
    std::vector<const std::vector<double>*> stable{&first.series.setpoint_W_m[i]};
    for (const ControllerResults& r : results) {
      const ExperimentRun& e = r.*run;
      p.curves.push_back({.label = Label(r, e), .x = e.series.time_s, .y = e.series.position_W_m[i],
                          .colour = Colour(r.controller.family), .width = 2.0});
      if (!e.figures.result.diverged()) stable.push_back(&e.series.position_W_m[i]);
    }
    if (diverged) {
      const double m = 1.5 * Extent(stable);
      p.y_range = std::make_pair(-m, m);
    }
    f.panels.push_back(std::move(p));
  }
  return f;
}

PlotFigure HoverError(const std::vector<ControllerResults>& results, const std::string& title) {
  PlotFigure f{.title = title};
  const bool diverged = AnyDiverged(results, &ControllerResults::hover);
  for (int i = 0; i < 3; ++i) {
    PlotPanel p{.x_label = "time t [s]", .y_label = std::string("error ") + kAxes[i] + " - " + kAxes[i] + "_sp [m]"};
    p.key_position = "top left";
    std::vector<const std::vector<double>*> stable;
    for (const ControllerResults& r : results) {
      const PositionSeries& s = r.hover.series;
      std::vector<double> e(s.time_s.size());
      for (std::size_t k = 0; k < e.size(); ++k) e[k] = s.position_W_m[i][k] - s.setpoint_W_m[i][k];
      p.curves.push_back({.label = Label(r, r.hover), .x = s.time_s, .y = std::move(e),
                          .colour = Colour(r.controller.family), .width = 1.5});
    }
    for (std::size_t r = 0; r < results.size(); ++r) {
      if (!results[r].hover.figures.result.diverged()) stable.push_back(&p.curves[r].y);
    }
    if (diverged && !stable.empty()) {
      const double m = std::max(1.3 * Extent(stable), 0.05);
      p.y_range = std::make_pair(-m, m);
    }
    const auto& mean = results.front().hover.scenario.environment.wind.mean;
    for (std::size_t l = 0; l < mean.size(); ++l) {
      char label[64];
      std::snprintf(label, sizeof label, "level %zu: %.1f m/s", l + 1, mean[l].velocity_W_m_s.norm());
      p.markers.push_back({mean[l].start_s, label, 0.06});
    }
    f.panels.push_back(std::move(p));
  }
  return f;
}

PlotFigure WaypointDistance(const std::vector<ControllerResults>& results, const std::string& title) {
  PlotFigure f{.title = title, .height_px = 800};
  PlotPanel whole{.x_label = "time t [s]", .y_label = "distance to (5, 5, 5) m [m]"};
  PlotPanel zoom{.x_label = "time t [s]", .y_label = "distance to the target [m] (zoom)"};
  zoom.y_range = std::make_pair(0.0, 1.2);
  const double radius = results.front().waypoint.scenario.arrival_radius_m;
  for (const ControllerResults& r : results) {
    const PositionSeries& s = r.waypoint.series;
    std::vector<double> d(s.time_s.size());
    for (std::size_t k = 0; k < d.size(); ++k) {
      double sum = 0.0;
      for (int i = 0; i < 3; ++i) sum += std::pow(s.position_W_m[i][k] - s.setpoint_W_m[i][k], 2);
      d[k] = std::sqrt(sum);
    }
    const PlotCurve c{.label = Label(r, r.waypoint), .x = s.time_s, .y = d, .colour = Colour(r.controller.family),
                      .width = 2.0};
    whole.curves.push_back(c);
    zoom.curves.push_back(c);
    const double arrival = r.waypoint.figures.arrival ? r.waypoint.figures.arrival->arrival_time_s : NAN;
    if (std::isfinite(arrival)) {
      char label[64];
      std::snprintf(label, sizeof label, "%s arrives %.1f s", FamilyTitle(r.controller.family).c_str(), arrival);
      zoom.markers.push_back({arrival, label, 0.94 - 0.08 * static_cast<double>(zoom.markers.size())});
    }
  }
  if (!results.front().waypoint.series.time_s.empty()) {
    const auto& t = results.front().waypoint.series.time_s;
    zoom.curves.push_back({.label = "arrival radius", .x = {t.front(), t.back()}, .y = {radius, radius},
                           .colour = "#000000", .width = 1.0, .dashed = true});
  }
  if (AnyDiverged(results, &ControllerResults::waypoint)) whole.y_range = std::make_pair(0.0, 15.0);
  f.panels = {std::move(whole), std::move(zoom)};
  return f;
}

}  // namespace

std::vector<NamedFigure> CompareFigures(const std::vector<ControllerResults>& results, const std::string& airframe_name,
                                        const std::string& label, const std::string& suffix) {
  if (results.empty()) return {};
  const std::string where = airframe_name + ", " + label;
  std::vector<NamedFigure> figures = {
      {"step_responses" + suffix,
       Tracking(results, &ControllerResults::step, "1 m step on x, y, z (paper Fig. 8a-c): " + where, "setpoint", "bottom right")},
      {"sine_tracking" + suffix,
       Tracking(results, &ControllerResults::sine, "tracking 0.1 sin(t) m (paper Fig. 8d-f): " + where, "reference", "outside right top")},
      {"wind_hover_error" + suffix,
       HoverError(results, "hover at (0, 0, 2) m in fan wind along +x (paper Table 4): " + where)},
      {"waypoint_distance" + suffix,
       WaypointDistance(results, "flight to (5, 5, 5) m in level-2 wind (paper Fig. 11): " + where)},
  };
  // Rate and attitude steps per body axis, the controllers overlaid (pid has no rate loop).
  for (const bool rate : {true, false}) {
    std::vector<LabelledInnerLoopSteps> runs;
    for (const ControllerResults& r : results) {
      const auto& steps = rate ? r.steps.rate : std::optional(r.steps.attitude);
      if (steps) runs.push_back({FamilyTitle(r.controller.family), Colour(r.controller.family), *steps});
    }
    if (runs.empty()) continue;
    const std::string loop = rate ? "rate" : "attitude";
    figures.push_back({loop + "_steps" + suffix,
                       InnerLoopStepFigure(runs, loop + " loop stepped alone per body axis (" +
                                                     (rate ? "1 rad/s" : "10 deg") + "), hover: " + where)});
  }
  // Bode and Nyquist of each loop, the controllers overlaid (those whose measurement has dwells).
  for (const auto kind : {LoopId::Kind::kRate, LoopId::Kind::kPosition}) {
    for (int axis = 0; axis < 3; ++axis) {
      const LoopId loop{kind, axis};
      std::vector<LabelledLoop> loops;
      for (const ControllerResults& r : results) {
        const LoopMargins& m = kind == LoopId::Kind::kRate ? r.margins.rate[axis] : r.margins.position[axis];
        if (!m.response.empty()) loops.push_back({FamilyTitle(r.controller.family), &m, Colour(r.controller.family)});
      }
      if (loops.empty()) continue;
      const std::string title = LoopName(loop) + " loop at hover: " + where;
      figures.push_back({"bode_" + LoopKey(loop) + suffix, BodeFigure(loops, "Bode, " + title)});
      figures.push_back({"nyquist_" + LoopKey(loop) + suffix, NyquistFigure(loops, "Nyquist, " + title)});
    }
  }
  return figures;
}

std::string CompareFrequencyResponseCsv(const std::vector<ControllerResults>& results) {
  std::vector<ResponseRows> rows;
  for (const ControllerResults& r : results) {
    for (int axis = 0; axis < 3; ++axis) {
      rows.push_back({r.controller.family, LoopKey({LoopId::Kind::kRate, axis}), &r.margins.rate[axis]});
    }
    for (int axis = 0; axis < 3; ++axis) {
      rows.push_back({r.controller.family, LoopKey({LoopId::Kind::kPosition, axis}), &r.margins.position[axis]});
    }
  }
  return FrequencyResponseCsv("controller", rows);
}

}  // namespace quadtune
