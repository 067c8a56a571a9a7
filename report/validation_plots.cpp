#include "report/validation_plots.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/format.hpp"

namespace quadtune {
namespace {

constexpr const char* kPassedColour = "#8c8c8c";
constexpr const char* kFailedColour = "#d62728";
constexpr const char* kLineColour = "#1f77b4";

// Whether values spread over more than two decades of positive numbers: then a logarithmic axis shows them
// (a few diverged runs cost 10⁶ where the rest cost 10).
bool SpansDecades(const std::vector<double>& values) {
  double lo = INFINITY, hi = 0.0;
  for (const double v : values) {
    if (!std::isfinite(v)) continue;
    if (v <= 0.0) return false;
    lo = std::min(lo, v), hi = std::max(hi, v);
  }
  return hi > 100.0 * lo;
}

// A histogram as a stepped outline over `bins` equal bins (equal in log10 when `log`) of the finite values.
PlotCurve Histogram(std::vector<double> values, int bins, const std::string& colour, bool log) {
  std::erase_if(values, [](double v) { return !std::isfinite(v); });
  PlotCurve c{.label = "", .x = {}, .y = {}, .colour = colour};
  if (values.empty()) return c;
  auto axis = [&](double v) { return log ? std::log10(v) : v; };
  auto value = [&](double a) { return log ? std::pow(10.0, a) : a; };
  const auto [lo_it, hi_it] = std::minmax_element(values.begin(), values.end());
  double lo = axis(*lo_it), hi = axis(*hi_it);
  if (hi <= lo) lo -= 0.5, hi += 0.5;  // one value: one bin around it
  std::vector<int> counts(static_cast<std::size_t>(bins), 0);
  for (const double v : values) {
    const int b = std::min(bins - 1, static_cast<int>((axis(v) - lo) / (hi - lo) * bins));
    ++counts[static_cast<std::size_t>(b)];
  }
  const double width = (hi - lo) / bins;
  c.x.push_back(value(lo)), c.y.push_back(0.0);
  for (int b = 0; b < bins; ++b) {
    const double left = lo + b * width, count = counts[static_cast<std::size_t>(b)];
    c.x.push_back(value(left)), c.y.push_back(count);
    c.x.push_back(value(left + width)), c.y.push_back(count);
  }
  c.x.push_back(value(hi)), c.y.push_back(0.0);
  return c;
}

// A histogram panel of `values`, on a logarithmic axis when they span decades.
PlotPanel HistogramPanel(const std::vector<double>& values, const std::string& x_label, const std::string& colour) {
  const bool log = SpansDecades(values);
  PlotPanel p{.x_label = x_label + (log ? " (log scale)" : ""), .y_label = "cases"};
  p.curves.push_back(Histogram(values, 30, colour, log));
  if (p.curves.front().x.empty()) p.curves.front() = {.label = "", .x = {0.0}, .y = {0.0}, .colour = colour};
  p.log_x = log && p.curves.front().x.size() > 1;
  p.key_position = "off";
  return p;
}

std::vector<double> ScenarioCosts(const ValidationResult& r, std::size_t scenario) {
  std::vector<double> v;
  for (const ValidationCase& c : r.cases) v.push_back(c.runs[scenario].cost);
  return v;
}

}  // namespace

PlotFigure CostDistributionFigure(const ValidationResult& r) {
  PlotFigure f;
  const std::size_t n = r.cases.size();
  f.title = Format("validate: %zu cases, %d failed (%.3g %%, 95 %% interval %.3g .. %.3g %%)", n, r.failures,
                   100.0 * r.failure_probability, 100.0 * r.lower_95, 100.0 * r.upper_95);
  const std::size_t scenarios = r.cases.front().runs.size();
  for (std::size_t s = 0; s < scenarios; ++s) {
    f.panels.push_back(HistogramPanel(ScenarioCosts(r, s), r.cases.front().runs[s].scenario + ": weighted run cost", kLineColour));
  }
  // The distribution function of the case cost, passed and failed cases drawn apart.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return r.cases[a].cost < r.cases[b].cost; });
  PlotPanel cdf{.x_label = "case cost (sum over the scenarios)", .y_label = "fraction of cases with a cost <= x"};
  PlotCurve passed{.label = "passed", .x = {}, .y = {}, .colour = kPassedColour, .width = 1.0, .dashed = false, .points = true};
  PlotCurve failed{.label = "failed", .x = {}, .y = {}, .colour = kFailedColour, .width = 1.0, .dashed = false, .points = true};
  for (std::size_t i = 0; i < n; ++i) {
    const ValidationCase& c = r.cases[order[i]];
    if (!std::isfinite(c.cost)) continue;
    PlotCurve& curve = c.failed ? failed : passed;
    curve.x.push_back(c.cost);
    curve.y.push_back(static_cast<double>(i + 1) / static_cast<double>(n));
  }
  for (PlotCurve* curve : {&passed, &failed}) {
    if (!curve->x.empty()) cdf.curves.push_back(std::move(*curve));
  }
  cdf.key_position = "bottom right";
  std::vector<double> costs;
  for (const ValidationCase& c : r.cases) costs.push_back(c.cost);
  cdf.log_x = SpansDecades(costs);
  if (cdf.log_x) cdf.x_label += " (log scale)";
  cdf.y_range = std::make_pair(0.0, 1.0);
  f.panels.push_back(std::move(cdf));
  f.columns = f.panels.size() > 2 ? 2 : 1;
  f.height_px = 320 * static_cast<int>((f.panels.size() + f.columns - 1) / f.columns) + 80;
  return f;
}

PlotFigure FailureMapFigure(const ValidationResult& r) {
  // The spread of each varying quantity's failure rate over its tenths: how strongly failures follow it.
  std::vector<std::pair<double, std::size_t>> drive;
  for (std::size_t q = 0; q < r.quantity_names.size(); ++q) {
    std::vector<double> edges;
    const std::vector<double> rates = FailureRateByTenth(r, q, edges);
    if (edges.empty() || edges.front() == edges.back()) continue;  // not dispersed
    const auto [lo, hi] = std::minmax_element(rates.begin(), rates.end());
    drive.emplace_back(*hi - *lo, q);
  }
  std::stable_sort(drive.begin(), drive.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  PlotFigure f;
  f.width_px = 900, f.height_px = 760;
  PlotPanel p;
  PlotCurve passed{.label = "passed", .x = {}, .y = {}, .colour = kPassedColour, .width = 1.0, .dashed = false, .points = true};
  PlotCurve failed{.label = "failed", .x = {}, .y = {}, .colour = kFailedColour, .width = 1.0, .dashed = false, .points = true};
  const bool two = drive.size() >= 2;
  const std::size_t qx = drive.empty() ? 0 : drive[0].second, qy = two ? drive[1].second : 0;
  for (const ValidationCase& c : r.cases) {
    if (r.quantity_names.empty()) break;
    PlotCurve& curve = c.failed ? failed : passed;
    curve.x.push_back(c.quantities[qx]);
    curve.y.push_back(two ? c.quantities[qy] : c.cost);
  }
  if (r.quantity_names.empty()) {
    f.title = "failure map: no dispersed quantity";
  } else {
    p.x_label = r.quantity_names[qx];
    p.y_label = two ? r.quantity_names[qy] : "case cost";
    f.title = Format("failure map: %d of %zu cases failed; the quantities the failures follow most", r.failures, r.cases.size());
  }
  for (PlotCurve* curve : {&passed, &failed}) {
    if (!curve->x.empty()) p.curves.push_back(std::move(*curve));
  }
  if (p.curves.empty()) p.curves.push_back({.label = "", .x = {0.0}, .y = {0.0}, .colour = kPassedColour});
  f.panels.push_back(std::move(p));
  return f;
}

PlotFigure MarginDistributionFigure(const ValidationResult& r, const MarginLimits& limits) {
  PlotFigure f;
  f.title = "loop margins of the cases (coarse sweep), limits marked";
  f.columns = 2;
  const std::size_t loops = r.cases.front().margins.size();
  for (std::size_t l = 0; l < loops; ++l) {
    const std::string loop = LoopName(r.cases.front().margins[l].loop);
    std::vector<double> gm, pm;
    for (const ValidationCase& c : r.cases) {
      const CaseMargin& m = c.margins[l];
      if (!m.valid) continue;
      gm.push_back(m.gain_margin_db);
      pm.push_back(m.phase_margin_deg);
    }
    PlotPanel g = HistogramPanel(gm, loop + ": gain margin [dB]", kLineColour);
    if (std::isfinite(limits.min_gain_margin_db)) {
      g.markers.push_back({.x = limits.min_gain_margin_db, .label = Format("GM >= %.3g dB", limits.min_gain_margin_db)});
    }
    PlotPanel ph = HistogramPanel(pm, loop + ": phase margin [deg]", kLineColour);
    if (std::isfinite(limits.min_phase_margin_deg)) {
      ph.markers.push_back({.x = limits.min_phase_margin_deg, .label = Format("PM >= %.3g deg", limits.min_phase_margin_deg)});
    }
    f.panels.push_back(std::move(g));
    f.panels.push_back(std::move(ph));
  }
  f.height_px = 300 * static_cast<int>(std::max<std::size_t>(loops, 1)) + 80;
  return f;
}

}  // namespace quadtune
