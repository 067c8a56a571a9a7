#include "report/tune_report.hpp"

#include <cmath>
#include <cstdio>
#include <map>

#include "report/compare_report.hpp"
#include "core/format.hpp"
#include "io/gains_file.hpp"
#include "io/json_writer.hpp"
#include "io/number_text.hpp"

namespace quadtune {
namespace {

const char* kAxes[] = {"x", "y", "z"};

struct FieldValue {
  double value = NAN;
  FieldInfo info;
};

std::map<std::string, FieldValue> Fields(const ControllerParams& params) {
  std::map<std::string, FieldValue> fields;
  std::visit(
      [&](const auto& p) {
        using P = std::decay_t<decltype(p)>;
        P::VisitFields(p, [&](const std::string& key, const double& value, const FieldInfo& info) {
          fields[key] = {value, info};
        });
      },
      params);
  return fields;
}

std::string Cell(double value) { return std::isfinite(value) ? ShortestText(value) : std::string(); }

std::string Shown(double value) {
  if (std::isnan(value)) return "-";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", value);
  return buffer;
}

// "−43.1 %" (relative change), or "" where it means nothing.
std::string Change(const MetricRow& r) {
  if (r.initial == r.tuned) return "=";
  const std::string change = PercentChange(r.initial, r.tuned);
  return change == "-" ? "" : change;
}

void JsonStage(JsonWriter& j, const char* key, const StageSummary& s, const StageOptions& o, bool enabled) {
  j.Key(key).BeginObject();
  j.BoolField("enabled", enabled).Field("algorithm", o.algorithm);
  if (o.algorithm == "GN_MLSL_LDS" || o.algorithm == "AUGLAG") j.Field("local_algorithm", o.local_algorithm);
  j.IntegerField("max_evaluations", o.max_evaluations).Field("max_time_s", o.max_time_s);
  j.Field("relative_x_tolerance", o.relative_x_tolerance).Field("relative_f_tolerance", o.relative_f_tolerance);
  j.IntegerField("seed", static_cast<std::int64_t>(o.seed)).IntegerField("population", o.population);
  j.Field("termination", TerminationCode(s.termination)).Field("message", s.message);
  j.Field("initial_cost", s.initial_cost).Field("best_cost", s.best_cost).Field("best_violation", s.best_violation);
  j.IntegerField("evaluations", s.evaluations).IntegerField("cached_evaluations", s.cached_evaluations);
  j.Field("wall_time_s", s.wall_time_s);
  j.EndObject();
}

void JsonMarginLimits(JsonWriter& j, const char* key, const MarginLimits& l) {
  j.Key(key).BeginObject().Field("min_gain_margin_db", l.min_gain_margin_db);
  j.Field("min_phase_margin_deg", l.min_phase_margin_deg).Field("max_peak_sensitivity_db", l.max_peak_sensitivity_db);
  j.EndObject();
}

void JsonMarginCheck(JsonWriter& j, const MarginCheck& c) {
  j.Key("margin_limits").BeginObject();
  j.BoolField("hold", c.hold()).Field("checked_by", "full sweep, nominal airframe at hover");
  JsonMarginLimits(j, "limits", c.limits);
  JsonMarginLimits(j, "coarse_guard", c.guard);
  j.Key("violations").BeginArray();
  for (const std::string& v : c.violations) j.String(v);
  j.EndArray();
  j.BoolField("initial_hold", c.initial_violations.empty());
  j.Field("wall_time_s", c.wall_time_s);
  j.Key("loops").BeginArray();
  for (const LoopMarginCheck& l : c.loops) {
    j.BeginObject().Field("loop", LoopKey(l.loop));
    for (const auto& [key, m] : {std::pair{"initial", &l.initial}, std::pair{"tuned", &l.tuned},
                                 std::pair{"tuned_coarse", &l.tuned_coarse}}) {
      j.Key(key);
      WriteLoopMarginsJson(j, *m, c.limits);
    }
    j.EndObject();
  }
  j.EndArray().EndObject();
}

}  // namespace

std::vector<MetricRow> MarginRows(const MarginCheck& check) {
  std::vector<MetricRow> rows;
  for (const LoopMarginCheck& c : check.loops) {
    auto add = [&](const char* metric, const char* unit, double LoopMargins::*field, bool lower) {
      const double initial = c.initial.valid ? c.initial.*field : NAN, tuned = c.tuned.valid ? c.tuned.*field : NAN;
      rows.push_back({LoopKey(c.loop), metric, "", unit, initial, tuned, lower});
    };
    add("gain_margin_db", "dB", &LoopMargins::gain_margin_db, false);
    add("phase_margin_deg", "deg", &LoopMargins::phase_margin_deg, false);
    add("peak_sensitivity_db", "dB", &LoopMargins::peak_sensitivity_db, true);
    add("delay_margin_s", "s", &LoopMargins::delay_margin_s, false);
  }
  return rows;
}

void PrintMarginCheck(std::ostream& out, const MarginCheck& check) {
  if (!check.enabled) return;
  std::string limits;
  auto limit = [&](const char* text, double value, const char* unit) {
    if (std::isfinite(value)) limits += (limits.empty() ? "" : ", ") + std::string(text) + ShortestText(value) + unit;
  };
  limit("GM >= ", check.limits.min_gain_margin_db, " dB");
  limit("PM >= ", check.limits.min_phase_margin_deg, " deg");
  limit("Ms <= ", check.limits.max_peak_sensitivity_db, " dB");
  out << "margins:    " << limits << " on";
  for (const LoopMarginCheck& c : check.loops) out << " " << LoopKey(c.loop);
  out << " (full sweep, nominal airframe at hover, " << ShortestText(std::round(check.wall_time_s * 10.0) / 10.0)
      << " s; 'inf': no crossover)\n";
  if (check.hold()) {
    out << "            met by the tuned gains\n";
  } else {
    out << "            NOT MET by the tuned gains:\n";
    for (const std::string& v : check.violations) out << "              " << v << "\n";
  }
  if (!check.initial_violations.empty()) {
    out << "            (the initial gains break them: " << check.initial_violations.size() << " violation"
        << (check.initial_violations.size() == 1 ? "" : "s") << ")\n";
  }
}

std::vector<MetricRow> CompareFigures(const Scenario& scenario, const ScenarioFigures& a, const ScenarioFigures& b,
                                      const HardLimits& limits) {
  std::vector<MetricRow> rows;
  const std::string& name = scenario.name;
  auto add = [&](std::string metric, std::string axis, std::string unit, double x, double y, bool lower = true) {
    rows.push_back({name, std::move(metric), std::move(axis), std::move(unit), x, y, lower});
  };
  add("cost", "", "", Objective::RunCostOf(scenario, a, limits), Objective::RunCostOf(scenario, b, limits));
  add("diverged", "", "", a.result.diverged() ? 1.0 : 0.0, b.result.diverged() ? 1.0 : 0.0);
  add("end_time_s", "", "s", a.result.end_time_s, b.result.end_time_s, false);
  if (a.step && b.step) {
    for (int i = 0; i < 3; ++i) {
      if (scenario.amplitude_m[i] == 0.0) continue;
      const StepMetrics &m = (*a.step)[i], &n = (*b.step)[i];
      add("rise_time_s", kAxes[i], "s", m.rise_time_s, n.rise_time_s);
      add("overshoot_percent", kAxes[i], "%", m.overshoot_percent, n.overshoot_percent);
      add("settling_time_s", kAxes[i], "s", m.settling_time_s, n.settling_time_s);
      add("oscillation_count", kAxes[i], "", m.oscillation_count, n.oscillation_count);
      add("final_error_m", kAxes[i], "m", m.final_error_m, n.final_error_m);
      add("iae_m_s", kAxes[i], "m*s", m.iae_m_s, n.iae_m_s);
      add("ise_m2_s", kAxes[i], "m^2*s", m.ise_m2_s, n.ise_m2_s);
      add("itae_m_s2", kAxes[i], "m*s^2", m.itae_m_s2, n.itae_m_s2);
    }
  }
  if (a.sine && b.sine) {
    for (int i = 0; i < 3; ++i) {
      add("delay_s", kAxes[i], "s", (*a.sine)[i].delay_s, (*b.sine)[i].delay_s);
      add("max_error_m", kAxes[i], "m", (*a.sine)[i].max_error_m, (*b.sine)[i].max_error_m);
    }
  }
  if (a.arrival && b.arrival) {
    add("arrival_time_s", "", "s", a.arrival->arrival_time_s, b.arrival->arrival_time_s);
    add("max_error_after_m", "", "m", a.arrival->max_error_after_m, b.arrival->max_error_after_m);
    add("mean_error_after_m", "", "m", a.arrival->mean_error_after_m, b.arrival->mean_error_after_m);
  }
  if (a.hover && b.hover && a.hover->size() == b.hover->size()) {
    for (std::size_t l = 0; l < a.hover->size(); ++l) {
      const std::string level = "level" + std::to_string(l + 1) + ".";
      for (int i = 0; i < 3; ++i) {
        add(level + "max_error_m", kAxes[i], "m", (*a.hover)[l].max_error_m[i], (*b.hover)[l].max_error_m[i]);
        add(level + "rms_error_m", kAxes[i], "m", (*a.hover)[l].rms_error_m[i], (*b.hover)[l].rms_error_m[i]);
      }
    }
  }
  add("saturated_fraction", "", "", a.saturated_fraction, b.saturated_fraction);
  add("control_effort_rad_s", "", "rad/s", a.control_effort_rad_s, b.control_effort_rad_s);
  return rows;
}

std::string BeforeAfterCsv(const std::vector<MetricRow>& rows) {
  std::string csv = "scenario,metric,axis,unit,initial,tuned\n";
  for (const MetricRow& r : rows) {
    csv += r.scenario + "," + r.metric + "," + r.axis + "," + r.unit + "," + Cell(r.initial) + "," + Cell(r.tuned) + "\n";
  }
  return csv;
}

void PrintBeforeAfter(std::ostream& out, const std::vector<MetricRow>& rows) {
  char line[256];
  std::snprintf(line, sizeof line, "%-12s %-22s %-4s %-7s %12s %12s %9s\n", "scenario", "metric", "axis", "unit",
                "initial", "tuned", "change");
  out << line;
  for (const MetricRow& r : rows) {
    std::snprintf(line, sizeof line, "%-12s %-22s %-4s %-7s %12s %12s %9s\n", r.scenario.c_str(), r.metric.c_str(),
                  r.axis.empty() ? "-" : r.axis.c_str(), r.unit.empty() ? "-" : r.unit.c_str(), Shown(r.initial).c_str(),
                  Shown(r.tuned).c_str(), Change(r).c_str());
    out << line;
  }
  out << "('-': not reached)\n";
}

void PrintFirmwareValues(std::ostream& out, const std::string& firmware, const std::vector<FirmwareRow>& rows) {
  if (rows.empty()) return;
  out << "\n" << firmware << " parameters of the initial and the tuned gains (what quadtune export writes; "
      << "unchanged ones left out):\n";
  char line[256];
  std::snprintf(line, sizeof line, "  %-18s %12s %12s %9s  %-20s %s\n", "name", "initial", "tuned", "change", "range",
                "unit");
  out << line;
  int same = 0;
  bool inside = true;
  for (const FirmwareRow& r : rows) {
    inside = inside && r.tuned >= r.min && r.tuned <= r.max;
    if (r.initial == r.tuned) {
      ++same;
      continue;
    }
    const std::string range = "[" + Shown(r.min) + ", " + Shown(r.max) + "]";
    std::snprintf(line, sizeof line, "  %-18s %12s %12s %9s  %-20s %s\n", r.name.c_str(), Shown(r.initial).c_str(),
                  Shown(r.tuned).c_str(), PercentChange(r.initial, r.tuned).c_str(), range.c_str(),
                  r.unit.empty() ? "-" : r.unit.c_str());
    out << line;
  }
  out << "  (" << same << " more unchanged; "
      << (inside ? "every tuned value inside its range: export needs no --clamp)\n"
                 : "NOT every tuned value inside its range: export refuses them without --clamp)\n");
}

std::vector<ParameterRow> ParameterRows(const Objective& objective, const TunerSummary& summary) {
  const Problem& problem = objective.problem();
  const auto initial = Fields(problem.initial);
  const auto tuned = Fields(objective.ParamsFromVector(summary.best_x));
  std::vector<ParameterRow> rows;
  for (const ParameterInfo& p : objective.parameters()) {
    const FieldValue& f = initial.at(p.name);
    const double k = f.info.file_scale;
    rows.push_back({p.name, FileUnit(p.name, f.info), p.lower * k, p.upper * k, p.log_scale && p.lower > 0.0,
                    f.value * k, tuned.at(p.name).value * k, ""});
  }
  for (const auto& [follower, leader] : problem.ties) {
    const FieldValue& f = initial.at(follower);
    const double k = f.info.file_scale;
    rows.push_back({follower, FileUnit(follower, f.info), NAN, NAN, false, f.value * k, tuned.at(follower).value * k,
                    leader});
  }
  return rows;
}

std::string TerminationCode(TerminationReason reason) {
  switch (reason) {
    case TerminationReason::kConverged: return "converged";
    case TerminationReason::kMaxEvaluations: return "max_evaluations";
    case TerminationReason::kMaxTime: return "max_time";
    case TerminationReason::kStopped: return "stopped";
    case TerminationReason::kSkipped: return "skipped";
    case TerminationReason::kFailure: return "failure";
  }
  return "unknown";
}

void WriteSummaryJson(std::ostream& out, const TuneReport& r, const TunerSummary& s) {
  JsonWriter j(out);
  j.BeginDocument("tune");
  j.Key("problem").BeginObject().Field("name", r.problem_name).Field("file", r.problem_file);
  j.Field("description", r.description).EndObject();
  j.Key("airframe").BeginObject().Field("name", r.airframe_name).Field("file", r.airframe_file).EndObject();
  j.Key("controller").BeginObject().Field("family", r.family).Field("initial_gains_file", r.initial_gains_file);
  j.EndObject();
  j.Field("termination", TerminationCode(s.termination)).Field("termination_text", ToString(s.termination));
  j.BoolField("interrupted", r.interrupted);
  j.Field("initial_cost", s.initial_cost).Field("best_cost", s.best_cost);
  j.Field("initial_gains_cost", r.initial_gains_cost);
  j.Field("best_violation", s.best_violation).BoolField("feasible", s.best_violation <= 1e-6);
  j.IntegerField("evaluations", s.evaluations);
  j.IntegerField("cached_evaluations", s.global.cached_evaluations + s.local.cached_evaluations);
  j.Field("wall_time_s", s.wall_time_s).IntegerField("threads", r.options.threads);
  j.BoolField("resumed", r.resumed).IntegerField("resumed_evaluations", r.resumed_evaluations);
  j.Key("stages").BeginObject();
  JsonStage(j, "global", s.global, r.options.global, r.options.run_global);
  JsonStage(j, "local", s.local, r.options.local, r.options.run_local);
  j.EndObject();
  j.Key("parameters").BeginArray();
  for (const ParameterRow& p : r.parameters) {
    j.BeginObject().Field("name", p.name).Field("unit", p.unit);
    if (p.leader.empty()) {
      j.Field("lower", p.lower).Field("upper", p.upper).BoolField("log_scale", p.log_scale);
    } else {
      j.Field("tied_to", p.leader);
    }
    j.Field("initial", p.initial).Field("tuned", p.tuned).EndObject();
  }
  j.EndArray();
  j.Key("check").BeginObject().BoolField("diverged", !r.check.flies()).Field("cost", r.check.evaluation.cost);
  j.Key("runs").BeginArray();
  for (const RunCost& run : r.check.evaluation.runs) {
    j.BeginObject().Field("scenario", run.scenario).IntegerField("airframe", run.spread_index);
    j.Field("cost", run.cost).BoolField("diverged", run.diverged).Field("overshoot_percent", run.overshoot_percent);
    j.Field("saturated_fraction", run.saturated_fraction).EndObject();
  }
  j.EndArray().EndObject();
  j.Key("before_after").BeginArray();
  for (const MetricRow& m : r.before_after) {
    j.BeginObject().Field("scenario", m.scenario).Field("metric", m.metric).Field("axis", m.axis);
    j.Field("unit", m.unit).Field("initial", m.initial).Field("tuned", m.tuned).EndObject();
  }
  j.EndArray();
  if (r.check.margins.enabled) JsonMarginCheck(j, r.check.margins);
  j.Key("firmware").BeginObject().Field("name", r.firmware);
  j.Key("parameters").BeginArray();
  for (const FirmwareRow& f : r.firmware_values) {
    j.BeginObject().Field("name", f.name).Field("unit", f.unit).Field("initial", f.initial).Field("tuned", f.tuned);
    j.Field("min", f.min).Field("max", f.max).EndObject();
  }
  j.EndArray().EndObject();
  j.Key("notes").BeginArray();
  for (const std::string& note : r.notes) j.String(note);
  j.EndArray();
  j.Field("out_dir", r.out_dir);
  j.Key("outputs").BeginArray();
  for (const std::string& name : r.outputs) j.String(name);
  j.EndArray();
  j.EndObject();
}

}  // namespace quadtune
