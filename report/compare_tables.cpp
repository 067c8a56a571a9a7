#include "report/compare_tables.hpp"

#include <algorithm>
#include <cstdio>
#include <functional>

#include "core/format.hpp"
#include "io/number_text.hpp"
#include "study/paper_numbers.hpp"

namespace quadtune {
namespace {

const char* kAxes[] = {"x", "y", "z"};

enum class Better { kLower, kHigher, kNone };

// One row of an experiment table: how to get the simulated cell from a controller's results (and the
// other results of its set, for figures relative to another controller).
struct RowSpec {
  std::string experiment;  // PaperNumbers() key; "" = the paper reports nothing for this row
  std::string metric, label, axis, unit;
  int decimals = 2;
  Better better = Better::kLower;
  std::function<TableCell(const ControllerResults&, const std::vector<ControllerResults>&)> sim;
};

TableCell Number(double value) { return TableCell{.value = value}; }
TableCell Text(std::string text) { return TableCell{.text = std::move(text)}; }
TableCell DivergedCell(const SimulationResult& r) { return Text(Format("diverged at t = %.1f s", r.end_time_s)); }

// A figure of a whole run: the divergence if it diverged.
TableCell RunCell(const ExperimentRun& run, double value) {
  return run.figures.result.diverged() ? DivergedCell(run.figures.result) : Number(value);
}

// A figure of one wind level: valid if the run got through that level.
TableCell LevelCell(const ExperimentRun& run, std::size_t level, double value) {
  const SimulationResult& r = run.figures.result;
  if (!run.figures.hover || level >= run.figures.hover->size()) return Number(NAN);
  if (r.diverged() && r.end_time_s < (*run.figures.hover)[level].end_s) return DivergedCell(r);
  return Number(value);
}

const ControllerResults* Find(const std::vector<ControllerResults>& set, std::string_view family) {
  for (const ControllerResults& r : set) {
    if (r.controller.family == family) return &r;
  }
  return nullptr;
}

TableCell PaperCell(const std::string& experiment, const std::string& metric, const std::string& axis,
                    std::string_view family) {
  if (experiment.empty()) return Text("n/a");
  const PaperNumber* n = FindPaperNumber(experiment, metric, axis, family);
  if (!n) return Number(NAN);
  if (n->diverged) return Text("diverged*");
  TableCell c = Number(*n->low);
  if (*n->high != *n->low) c.high = *n->high;
  c.text = std::string(n->text);  // exactly as printed in the paper
  return c;
}

// The key a cell ranks by, smaller is better: ±value (ranges by their upper end), a missing figure
// after every value, a diverged run last.
double RankKey(const TableCell& c, Better better) {
  if (c.text.starts_with("diverged")) return INFINITY;
  const double v = std::isfinite(c.high) ? c.high : c.value;
  if (std::isnan(v)) return 1e300;
  return better == Better::kHigher ? -v : v;
}

std::string Best(const std::vector<std::pair<std::string, TableCell>>& cells, Better better, int decimals) {
  if (better == Better::kNone || cells.empty()) return "";
  std::vector<std::pair<double, std::string>> ranked;
  for (const auto& [family, cell] : cells) ranked.emplace_back(RankKey(cell, better), family);
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  if (ranked.front().first >= 1e300) return "none";
  // Equal at the printed precision: a tie.
  const double quantum = 0.5 * std::pow(10.0, -decimals);
  std::string best = FamilyTitle(ranked.front().second);
  bool tie = false;
  for (std::size_t i = 1; i < ranked.size(); ++i) {
    const double a = ranked[i].first, b = ranked.front().first;
    if (a == b || std::abs(a - b) < quantum) {
      best += ", " + FamilyTitle(ranked[i].second);
      tie = true;
    }
  }
  return tie ? "tie: " + best : best;
}

std::vector<TableColumn> ExperimentColumns(const std::vector<ResultSet>& sets, bool paper) {
  std::vector<TableColumn> columns;
  for (std::string_view family : kCompareFamilies) {
    const std::string f(family);
    for (const ResultSet& set : sets) columns.push_back({f + "_" + set.name, FamilyTitle(f) + " " + set.name});
    if (paper) columns.push_back({f + "_paper", FamilyTitle(f) + " paper"});
  }
  return columns;
}

Table ExperimentTable(std::string id, std::string title, const std::vector<RowSpec>& specs,
                      const std::vector<ResultSet>& sets) {
  Table t{.id = std::move(id), .title = std::move(title), .columns = ExperimentColumns(sets, true)};
  for (const RowSpec& spec : specs) {
    TableRow row{.metric = spec.metric, .label = spec.label, .axis = spec.axis, .unit = spec.unit,
                 .decimals = spec.decimals};
    std::vector<std::pair<std::string, TableCell>> primary;
    for (std::string_view family : kCompareFamilies) {
      for (std::size_t s = 0; s < sets.size(); ++s) {
        const ControllerResults* r = Find(*sets[s].results, family);
        TableCell cell = r ? spec.sim(*r, *sets[s].results) : Number(NAN);
        if (s == 0 && r) primary.emplace_back(std::string(family), cell);
        row.cells.push_back(std::move(cell));
      }
      row.cells.push_back(PaperCell(spec.experiment, spec.metric, spec.axis, family));
    }
    row.best = Best(primary, spec.better, spec.decimals);
    t.rows.push_back(std::move(row));
  }
  return t;
}

Table StepTable(const std::vector<ResultSet>& sets) {
  std::vector<RowSpec> specs;
  auto step = [](int i, auto field) {
    return [i, field](const ControllerResults& r, const std::vector<ControllerResults>&) {
      return RunCell(r.step, field((*r.step.figures.step)[i]));
    };
  };
  for (int i = 0; i < 3; ++i) {
    specs.push_back({"step", "rise_time_s", "rise time 10-90 %", kAxes[i], "s", 2, Better::kLower,
                     step(i, [](const StepMetrics& m) { return m.rise_time_s; })});
  }
  for (int i = 0; i < 3; ++i) {
    specs.push_back({"step", "overshoot_percent", "overshoot", kAxes[i], "%", 1, Better::kLower,
                     step(i, [](const StepMetrics& m) { return m.overshoot_percent; })});
  }
  for (int i = 0; i < 3; ++i) {
    specs.push_back({"step", "oscillation_count", "oscillations (maxima > 1.02 m)", kAxes[i], "", 0, Better::kLower,
                     step(i, [](const StepMetrics& m) { return static_cast<double>(m.oscillation_count); })});
  }
  for (int i = 0; i < 3; ++i) {
    specs.push_back({"", "first_crossing_time_s", "first reaches 1 m", kAxes[i], "s", 2, Better::kLower,
                     step(i, [](const StepMetrics& m) { return m.first_crossing_time_s; })});
  }
  for (int i = 0; i < 3; ++i) {
    specs.push_back({"", "settling_time_s", "settling into +-2 %", kAxes[i], "s", 2, Better::kLower,
                     step(i, [](const StepMetrics& m) { return m.settling_time_s; })});
  }
  Table t = ExperimentTable("fig8_step", "Fig. 8a-c: 1 m step on x, y and z at once (10 s, no wind, the airframe as it is)",
                            specs, sets);
  t.notes = {"rise time 10 % -> 90 % of the step (MATLAB stepinfo), overshoot above the 1 m target, oscillations = "
             "local maxima above 1.02 m (docs/experiments.md §4.2); the paper shows no conventional PID in Fig. 8.",
             "paper text: the cascade rises 0.50 s slower on average and has two more oscillations in total."};
  return t;
}

Table SineTable(const std::vector<ResultSet>& sets) {
  std::vector<RowSpec> specs;
  for (int i = 0; i < 3; ++i) {
    specs.push_back({"sine", "delay_s", "delay (cross-correlation)", kAxes[i], "s", 2, Better::kLower,
                     [i](const ControllerResults& r, const std::vector<ControllerResults>&) {
                       return RunCell(r.sine, (*r.sine.figures.sine)[i].delay_s);
                     }});
  }
  for (int i = 0; i < 3; ++i) {
    specs.push_back({"sine", "max_error_m", "max error", kAxes[i], "m", 3, Better::kLower,
                     [i](const ControllerResults& r, const std::vector<ControllerResults>&) {
                       return RunCell(r.sine, (*r.sine.figures.sine)[i].max_error_m);
                     }});
  }
  Table t = ExperimentTable("fig8_sine", "Fig. 8d-f: tracking 0.1*sin(1 rad/s * t) m on x, y and z (40 s, no wind)",
                            specs, sets);
  t.notes = {"delay = the lag in [0, 2] s maximising the cross-correlation with the reference, max error = max |r - y|, "
             "both over whole periods from t = 2*pi s on. The paper gives no amplitude or frequency; 0.1*sin(t) m "
             "fits its baseline figures (docs/experiments.md §4.1).",
             "paper text: the cascade lags 0.63 s more on average (its own per-axis values give 0.93 s) and its max "
             "error is 0.056 m larger."};
  return t;
}

Table HoverTable(const std::vector<ResultSet>& sets, const WindCalibration& c) {
  std::vector<RowSpec> specs;
  const char* level_names[] = {"max error, level 1 (1.0 m/s, 0-40 s)", "max error, level 2 (2.5 m/s, 40-90 s)",
                               "max error, level 3 (3.6 m/s, 90-100 s)"};
  const char* level_keys[] = {"max_error_level1_m", "max_error_level2_m", "max_error_level3_m"};
  for (std::size_t l = 0; l < 3; ++l) {
    for (int i = 0; i < 3; ++i) {
      specs.push_back({"hover", level_keys[l], level_names[l], kAxes[i], "m", 3, Better::kLower,
                       [l, i](const ControllerResults& r, const std::vector<ControllerResults>&) {
                         const auto& levels = r.hover.figures.hover;
                         return LevelCell(r.hover, l, levels && l < levels->size() ? (*levels)[l].max_error_m[i] : NAN);
                       }});
    }
  }
  const char* amplitude_keys[] = {"oscillation_amplitude_level1_m", "oscillation_amplitude_level2_m"};
  const char* amplitude_names[] = {"typical oscillation, level 1", "typical oscillation, level 2"};
  for (std::size_t l = 0; l < 2; ++l) {
    specs.push_back({"hover", amplitude_keys[l], amplitude_names[l], "", "m", 3, Better::kLower,
                     [l](const ControllerResults& r, const std::vector<ControllerResults>&) {
                       const auto& levels = r.hover.figures.hover;
                       if (!levels || l >= levels->size()) return Number(NAN);
                       const double* rms = (*levels)[l].rms_error_m;
                       return LevelCell(r.hover, l, std::sqrt(2.0) * std::max({rms[0], rms[1], rms[2]}));
                     }});
  }
  Table t = ExperimentTable("table4_wind_hover",
                            "Table 4: hover at (0, 0, 2) m in a fan wind along +x, 1.0 -> 2.5 m/s (40 s) -> 3.6 m/s "
                            "(90 s), 100 s, Dryden turbulence",
                            specs, sets);
  t.notes = {
      "wind force calibrated (docs/experiments.md §4.1 item 3): " +
          (c.scales_linear ? "linear rotor drag d_xy = " + Format("%.3g", c.CalibratedAero().linear_drag_xy_1_s) + " 1/s"
                           : "quadratic drag x " + Format("%.3g", c.drag_scale)) +
          " so that the cascade PID's level-1 max x error is " + Format("%.3f", c.achieved_m[0]) + " m (paper " +
          Format("%.2f", c.target_m) + " m); motors T_m = " + Format("%.3g", c.motor_time_constant_s) + " s" +
          (c.position_noise_m > 0.0 ? ", position noise sigma = " + Format("%.3g", c.position_noise_m) + " m" : "") +
          ". The paper's figures are real flights (GPS/T265 noise, fan turbulence): only the ranking and the ratios "
          "between controllers are comparable, not the values.",
      "diverged* = the paper reports 'starting to shake, drone landing'; DCLIPID level 3: the paper adds that Y "
      "starts to diverge. typical oscillation: sim = sqrt(2) x RMS error of the worst axis in that level "
      "(the amplitude of a sine with that RMS); paper = its text ('oscillating at about ...')."};
  return t;
}

Table WaypointTable(const std::vector<ResultSet>& sets) {
  std::vector<RowSpec> specs;
  specs.push_back({"waypoint", "arrival_time_s", "time to reach the target", "", "s", 1, Better::kLower,
                   [](const ControllerResults& r, const std::vector<ControllerResults>&) {
                     const double t = r.waypoint.figures.arrival ? r.waypoint.figures.arrival->arrival_time_s : NAN;
                     if (!r.waypoint.figures.result.diverged() && std::isnan(t)) return Text("not arrived");
                     return RunCell(r.waypoint, t);
                   }});
  specs.push_back({"", "first_arrival_time_s", "first within 0.3 m of the target", "", "s", 1, Better::kLower,
                   [](const ControllerResults& r, const std::vector<ControllerResults>&) {
                     return RunCell(r.waypoint, r.band.first_arrival_s);
                   }});
  specs.push_back({"waypoint", "error_band_m", "error band after arrival", "", "m", 2, Better::kLower,
                   [](const ControllerResults& r, const std::vector<ControllerResults>&) {
                     TableCell c = RunCell(r.waypoint, r.band.min_m);
                     if (c.text.empty()) c.high = r.band.max_m;
                     return c;
                   }});
  specs.push_back({"", "mean_error_after_arrival_m", "mean error after arrival", "", "m", 3, Better::kLower,
                   [](const ControllerResults& r, const std::vector<ControllerResults>&) {
                     return RunCell(r.waypoint, r.band.mean_m);
                   }});
  for (int i = 0; i < 3; ++i) {
    specs.push_back({"", "max_axis_error_after_arrival_m", "max |error| after arrival", kAxes[i], "m", 3,
                     Better::kLower, [i](const ControllerResults& r, const std::vector<ControllerResults>&) {
                       return RunCell(r.waypoint, r.band.max_axis_error_m[i]);
                     }});
  }
  for (int i = 0; i < 3; ++i) {
    specs.push_back({"waypoint", "error_reduction_m", "error reduction vs cascade", kAxes[i], "m", 3, Better::kNone,
                     [i](const ControllerResults& r, const std::vector<ControllerResults>& set) {
                       if (r.controller.family != "dclipid") return Text("n/a");
                       const ControllerResults* cascade = Find(set, "cascade");
                       if (!cascade || r.waypoint.figures.result.diverged() ||
                           cascade->waypoint.figures.result.diverged()) {
                         return Number(NAN);
                       }
                       return Number(cascade->band.max_axis_error_m[i] - r.band.max_axis_error_m[i]);
                     }});
  }
  Table t = ExperimentTable("fig11_waypoint",
                            "Fig. 11: flight from (0, 0, 0) to (5, 5, 5) m in level-2 wind (2.5 m/s along +x, "
                            "Dryden turbulence, calibrated drag), 45 s",
                            specs, sets);
  t.notes = {"time to reach = first time the distance to the target falls below 0.3 m for good (docs/experiments.md §4.1); "
             "band, mean and max |error| after arrival: from the first time within 0.3 m to the end (overshoots count); "
             "error reduction (DCLIPID column) = cascade's max |error| per axis after arrival minus "
             "DCLIPID's (the paper does not define its figure). The paper's flight was outdoors in natural wind.",
             "paper text: PID overshoots the target, the cascade has negligible overshoot."};
  return t;
}

const char* kLoopNames[] = {"rate roll", "rate pitch", "rate yaw", "position x", "position y", "position z"};

Table MarginTable(const std::vector<ResultSet>& sets, const MarginLimits& limits) {
  Table t{.id = "loop_margins",
          .title = "Loop margins at hover (sine-dwell loop breaking at the plant input, analysis/margins.hpp)",
          .columns = ExperimentColumns(sets, false)};
  struct Quantity {
    const char* metric;
    const char* label;
    const char* unit;
    const char* violation;
    Better better;
  };
  const Quantity quantities[] = {{"gain_margin_db", "gain margin GM", "dB", "gain_margin_db", Better::kHigher},
                                 {"phase_margin_deg", "phase margin PM", "deg", "phase_margin_deg", Better::kHigher},
                                 {"peak_sensitivity_db", "peak sensitivity Ms", "dB", "peak_sensitivity_db",
                                  Better::kLower}};
  for (int loop = 0; loop < 6; ++loop) {
    for (const Quantity& q : quantities) {
      TableRow row{.metric = q.metric, .label = q.label, .axis = kLoopNames[loop], .unit = q.unit, .decimals = 1};
      std::vector<std::pair<std::string, TableCell>> primary;
      for (std::string_view family : kCompareFamilies) {
        for (std::size_t s = 0; s < sets.size(); ++s) {
          const ControllerResults* r = Find(*sets[s].results, family);
          TableCell cell = Number(NAN);
          if (r) {
            const LoopMargins& m = loop < 3 ? r->margins.rate[loop] : r->margins.position[loop - 3];
            const double v = q.metric == std::string("gain_margin_db")     ? m.gain_margin_db
                             : q.metric == std::string("phase_margin_deg") ? m.phase_margin_deg
                                                                           : m.peak_sensitivity_db;
            cell = std::isinf(v) ? Text("none") : Number(v);
            for (const MarginViolation& violation : CheckMarginLimits(m, limits)) {
              if (violation.quantity == "valid") cell = Text("invalid");
              if (violation.quantity == q.violation) cell.flagged = true;
            }
          }
          if (s == 0 && r) {
            TableCell ranked = cell;
            if (ranked.text == "none") ranked = Number(INFINITY);  // no crossover: unlimited margin
            primary.emplace_back(std::string(family), ranked);
          }
          row.cells.push_back(cell);
        }
      }
      row.best = Best(primary, q.better, row.decimals);
      t.rows.push_back(std::move(row));
    }
  }
  char limit_text[200];
  std::snprintf(limit_text, sizeof limit_text, "'!' breaks a limit: GM >= %.0f dB, PM >= %.0f deg, Ms <= %.0f dB.",
                limits.min_gain_margin_db, limits.min_phase_margin_deg, limits.max_peak_sensitivity_db);
  t.notes = {std::string(limit_text) + " GM/PM 'none': no phase/gain crossover in the swept range (the margin is "
                                       "unlimited there). The rate loop of PID is its angle loop (it has no rate loop).",
             "DCLIPID's figures are describing-function estimates at the injected amplitude (2 rad/s^2 rate, "
             "0.2 m/s^2 position); the paper reports no margins."};
  return t;
}

}  // namespace

std::string FamilyTitle(const std::string& family) {
  if (family == "dclipid") return "DCLIPID";
  if (family == "pid") return "PID";
  return family;
}

std::vector<Table> BuildTables(const std::vector<ResultSet>& sets, const WindCalibration& calibration,
                               const MarginLimits& limits) {
  return {StepTable(sets), SineTable(sets), HoverTable(sets, calibration), WaypointTable(sets),
          MarginTable(sets, limits)};
}

std::string CellText(const TableCell& cell, int decimals) {
  if (!cell.text.empty()) return cell.text;
  if (std::isnan(cell.value)) return "-";
  char format[16];
  std::snprintf(format, sizeof format, "%%.%df", decimals);
  std::string text = Format(format, cell.value);
  if (std::isfinite(cell.high)) text += "-" + Format(format, cell.high);
  if (cell.flagged) text += " !";
  return text;
}

void PrintTable(std::ostream& out, const Table& table) {
  std::vector<std::string> labels;
  std::size_t label_width = 6;
  for (const TableRow& r : table.rows) {
    std::string label = r.label;
    if (!r.axis.empty()) label += " " + r.axis;
    if (!r.unit.empty()) label += " [" + r.unit + "]";
    label_width = std::max(label_width, label.size());
    labels.push_back(std::move(label));
  }
  std::vector<std::size_t> widths;
  for (std::size_t c = 0; c < table.columns.size(); ++c) {
    std::size_t w = table.columns[c].header.size();
    for (const TableRow& r : table.rows) w = std::max(w, CellText(r.cells[c], r.decimals).size());
    widths.push_back(w);
  }
  auto pad_right = [](std::string s, std::size_t w) { return s.size() < w ? s + std::string(w - s.size(), ' ') : s; };
  auto pad_left = [](std::string s, std::size_t w) { return s.size() < w ? std::string(w - s.size(), ' ') + s : s; };
  out << table.title << "\n";
  std::string header = pad_right("metric", label_width);
  for (std::size_t c = 0; c < table.columns.size(); ++c) header += " | " + pad_left(table.columns[c].header, widths[c]);
  header += " | best";
  out << header << "\n" << std::string(header.size() + 8, '-') << "\n";
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const TableRow& row = table.rows[r];
    out << pad_right(labels[r], label_width);
    for (std::size_t c = 0; c < table.columns.size(); ++c) out << " | " << pad_left(CellText(row.cells[c], row.decimals), widths[c]);
    out << " | " << row.best << "\n";
  }
  for (const std::string& note : table.notes) out << "  " << note << "\n";
  out << "\n";
}

namespace {
std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    quoted += c;
    if (c == '"') quoted += '"';
  }
  return quoted + "\"";
}

// Full precision in files (the printed table rounds).
std::string CsvCell(const TableCell& cell) {
  if (!cell.text.empty() && !std::isfinite(cell.value)) return CsvField(cell.text);
  if (std::isnan(cell.value)) return "";
  if (!cell.text.empty()) return CsvField(cell.text);  // a paper figure exactly as printed
  std::string text = ShortestText(cell.value);
  if (std::isfinite(cell.high)) text += "-" + ShortestText(cell.high);
  if (cell.flagged) text += " !";
  return CsvField(text);
}
}  // namespace

void WriteTableCsv(std::ostream& out, const Table& table) {
  out << "metric,axis,unit";
  for (const TableColumn& c : table.columns) out << "," << c.key;
  out << ",best\n";
  for (const TableRow& r : table.rows) {
    out << CsvField(r.metric) << "," << CsvField(r.axis) << "," << CsvField(r.unit);
    for (const TableCell& cell : r.cells) out << "," << CsvCell(cell);
    out << "," << CsvField(r.best) << "\n";
  }
}

void WriteTableJson(JsonWriter& j, const Table& table) {
  j.BeginObject().Field("id", table.id).Field("title", table.title);
  j.Key("columns").BeginArray();
  for (const TableColumn& c : table.columns) j.BeginObject().Field("key", c.key).Field("header", c.header).EndObject();
  j.EndArray();
  j.Key("rows").BeginArray();
  for (const TableRow& r : table.rows) {
    j.BeginObject().Field("metric", r.metric).Field("label", r.label).Field("axis", r.axis).Field("unit", r.unit);
    for (std::size_t c = 0; c < table.columns.size(); ++c) {
      const TableCell& cell = r.cells[c];
      j.Key(table.columns[c].key);
      if (std::isfinite(cell.high)) {
        j.BeginArray().Number(cell.value).Number(cell.high).EndArray();
      } else if (!std::isnan(cell.value)) {
        j.Number(cell.value);
      } else if (!cell.text.empty()) {
        j.String(cell.text);
      } else {
        j.Null();
      }
      if (cell.flagged) j.BoolField(table.columns[c].key + "_breaks_limit", true);
    }
    j.Field("best", r.best);
    j.EndObject();
  }
  j.EndArray();
  j.Key("notes").BeginArray();
  for (const std::string& n : table.notes) j.String(n);
  j.EndArray();
  j.EndObject();
}

}  // namespace quadtune
