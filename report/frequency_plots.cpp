#include "report/frequency_plots.hpp"

#include <cmath>
#include <complex>
#include <sstream>
#include <stdexcept>

#include "core/format.hpp"
#include "io/number_text.hpp"

namespace quadtune {
namespace {

constexpr double kPi = 3.14159265358979323846;

double Db(double magnitude) { return 20.0 * std::log10(magnitude); }

void RequireLoops(const std::vector<LabelledLoop>& loops, const char* what) {
  if (loops.empty()) throw std::invalid_argument(std::string(what) + ": expected at least one measured loop");
  for (const LabelledLoop& l : loops) {
    if (l.margins == nullptr || l.margins->response.empty()) {
      throw std::invalid_argument(std::string(what) + ": loop '" + l.label + "' has no measured dwells");
    }
  }
}

// "PM 64.6°" or, with several loops, "tuned: PM 64.6°".
std::string MarkerLabel(const LabelledLoop& l, std::size_t loops, const std::string& text) {
  return loops > 1 && !l.label.empty() ? l.label + ": " + text : text;
}

PlotCurve Line(const std::string& label, std::vector<double> x, std::vector<double> y, const std::string& colour,
               bool dashed = false, double width = 1.8) {
  return PlotCurve{
      .label = label, .x = std::move(x), .y = std::move(y), .colour = colour, .width = width, .dashed = dashed};
}

// The measured frequency range of the loops.
std::pair<double, double> Range(const std::vector<LabelledLoop>& loops) {
  double lo = INFINITY, hi = 0.0;
  for (const LabelledLoop& l : loops) {
    lo = std::min(lo, l.margins->response.front().frequency_rad_s);
    hi = std::max(hi, l.margins->response.back().frequency_rad_s);
  }
  return {lo, hi};
}

// A horizontal reference line across the measured frequency range of the loops.
PlotCurve Level(const std::vector<LabelledLoop>& loops, double y, const std::string& label) {
  const auto [lo, hi] = Range(loops);
  return Line(label, {lo, hi}, {y, y}, "#000000", true, 1.0);
}

// A marker at ω with its label on the side where it fits (left of the line in the right third of a log axis).
PlotMarker Marker(double w, const std::pair<double, double>& range, std::string label, double height) {
  const double at = std::log(w / range.first) / std::log(range.second / range.first);
  return {.x = w, .label = std::move(label), .label_height = height, .label_left = at > 0.67};
}

// The phase of a loop for display: shifted by a whole number of turns so that it lies in (−360°, 0] at
// the highest dwell, where loops of one kind agree (unwrapping from the lowest dwell, as the measurement
// does, can leave two loops a turn apart when one starts just above −360° and the other just below 0°).
std::vector<double> DisplayPhase(const LoopMargins& m) {
  const double last = m.response.back().phase_deg;
  const double shift = -360.0 * std::ceil(last / 360.0);
  std::vector<double> phase;
  for (const FrequencyPoint& p : m.response) phase.push_back(p.phase_deg + shift);
  return phase;
}

// Stagger marker labels of several loops so that they do not overwrite each other.
double LabelHeight(std::size_t index) { return 0.94 - 0.09 * static_cast<double>(index % 4); }

}  // namespace

const char* OverlayColour(std::size_t index) {
  static const char* const kColours[] = {"#7f7f7f", "#1f77b4", "#2ca02c", "#d62728", "#ff7f0e", "#9467bd"};
  return kColours[index % 6];
}

std::string FrequencyResponseCsv(const std::string& source_column, const std::vector<ResponseRows>& loops) {
  std::ostringstream csv;
  csv << source_column << "," << kFrequencyResponseColumns << "\n";
  for (const ResponseRows& rows : loops) {
    for (const FrequencyPoint& p : rows.margins->response) {
      const std::complex<double> L = p.open_loop, T = L / (1.0 + L);
      csv << rows.source << "," << rows.loop << "," << ShortestText(p.frequency_rad_s) << ","
          << ShortestText(p.frequency_rad_s / (2.0 * kPi)) << "," << ShortestText(L.real()) << ","
          << ShortestText(L.imag()) << "," << ShortestText(p.magnitude_db) << "," << ShortestText(p.phase_deg) << ","
          << ShortestText(Db(p.sensitivity)) << "," << ShortestText(Db(std::abs(T))) << ","
          << ShortestText(std::arg(T) * 180.0 / kPi) << "," << ShortestText(p.harmonic_distortion) << ","
          << ShortestText(p.residual) << "\n";
    }
  }
  return csv.str();
}

PlotFigure BodeFigure(const std::vector<LabelledLoop>& loops, const std::string& title) {
  RequireLoops(loops, "BodeFigure");
  PlotFigure f{.title = title, .width_px = 1000, .height_px = 1000};
  PlotPanel magnitude{.x_label = "", .y_label = "|L| open loop [dB]"};
  PlotPanel phase{.x_label = "", .y_label = "phase of L [deg]"};
  PlotPanel sensitivity{.x_label = "frequency omega [rad/s]", .y_label = "|S| solid, |T| dashed [dB]"};
  const std::pair<double, double> range = Range(loops);
  for (PlotPanel* p : {&magnitude, &phase, &sensitivity}) {
    p->log_x = true;
    p->x_range = range;
  }
  magnitude.key_position = "top right";
  phase.key_position = "bottom left";
  sensitivity.key_position = "bottom left";
  magnitude.curves.push_back(Level(loops, 0.0, ""));
  phase.curves.push_back(Level(loops, -180.0, ""));
  sensitivity.curves.push_back(Level(loops, 0.0, ""));
  for (std::size_t i = 0; i < loops.size(); ++i) {
    const LabelledLoop& l = loops[i];
    const LoopMargins& m = *l.margins;
    std::vector<double> w, mag, s, t;
    const std::vector<double> ph = DisplayPhase(m);
    for (const FrequencyPoint& p : m.response) {
      w.push_back(p.frequency_rad_s);
      mag.push_back(p.magnitude_db);
      s.push_back(Db(p.sensitivity));
      t.push_back(Db(std::abs(p.open_loop / (1.0 + p.open_loop))));
    }
    const std::string key = l.label.empty() ? "L" : l.label;
    magnitude.curves.push_back(Line(key, w, mag, l.colour));
    phase.curves.push_back(Line(key, w, ph, l.colour));
    sensitivity.curves.push_back(Line(l.label.empty() ? "S" : l.label + " S", w, s, l.colour));
    sensitivity.curves.push_back(Line(l.label.empty() ? "T" : l.label + " T", w, t, l.colour, true, 1.2));
    if (m.gain_crossover_rad_s) {
      magnitude.markers.push_back(Marker(*m.gain_crossover_rad_s, range,
                                         MarkerLabel(l, loops.size(), Format("PM %.1f deg", m.phase_margin_deg)),
                                         LabelHeight(i)));
    }
    if (m.phase_crossover_rad_s) {
      phase.markers.push_back(Marker(*m.phase_crossover_rad_s, range,
                                     MarkerLabel(l, loops.size(), Format("GM %.1f dB", m.gain_margin_db)),
                                     LabelHeight(i)));
    }
    if (m.lower_phase_crossover_rad_s) {
      phase.markers.push_back(Marker(*m.lower_phase_crossover_rad_s, range,
                                     MarkerLabel(l, loops.size(), Format("lower GM %.1f dB", m.lower_gain_margin_db)),
                                     LabelHeight(i) - 0.45));
    }
    if (m.peak_sensitivity > 0.0) {
      sensitivity.markers.push_back(Marker(m.peak_sensitivity_rad_s, range,
                                           MarkerLabel(l, loops.size(), Format("Ms %.2f", m.peak_sensitivity)),
                                           LabelHeight(i)));
    }
  }
  f.panels = {std::move(magnitude), std::move(phase), std::move(sensitivity)};
  return f;
}

PlotFigure NyquistFigure(const std::vector<LabelledLoop>& loops, const std::string& title) {
  RequireLoops(loops, "NyquistFigure");
  PlotFigure f{.title = title, .width_px = 800, .height_px = 800};
  PlotPanel p{.x_label = "Re L", .y_label = "Im L"};
  p.x_range = {{-3.0, 1.5}};
  p.y_range = {{-2.5, 2.0}};
  p.equal_axes = true;
  p.key_position = "top left";
  auto circle = [](double centre, double radius, std::vector<double>& x, std::vector<double>& y) {
    for (int k = 0; k <= 180; ++k) {
      const double a = 2.0 * kPi * k / 180.0;
      x.push_back(centre + radius * std::cos(a));
      y.push_back(radius * std::sin(a));
    }
  };
  std::vector<double> ux, uy;
  circle(0.0, 1.0, ux, uy);
  p.curves.push_back(Line("|L| = 1", ux, uy, "#bbbbbb", true, 1.0));
  for (std::size_t i = 0; i < loops.size(); ++i) {
    const LabelledLoop& l = loops[i];
    const LoopMargins& m = *l.margins;
    std::vector<double> re, im;
    for (const FrequencyPoint& q : m.response) {
      re.push_back(q.open_loop.real());
      im.push_back(q.open_loop.imag());
    }
    p.curves.push_back(Line(l.label.empty() ? "L(j omega)" : l.label, re, im, l.colour));
    if (m.peak_sensitivity > 0.0) {
      std::vector<double> cx, cy;
      circle(-1.0, 1.0 / m.peak_sensitivity, cx, cy);
      p.curves.push_back(Line(MarkerLabel(l, loops.size(), Format("1/Ms = %.2f", 1.0 / m.peak_sensitivity)), cx, cy,
                              l.colour, true, 1.0));
    }
  }
  p.curves.push_back(
      PlotCurve{.label = "-1", .x = {-1.0}, .y = {0.0}, .colour = "#d62728", .width = 2.0, .points = true});
  f.panels = {std::move(p)};
  return f;
}

}  // namespace quadtune
