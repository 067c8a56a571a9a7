#include "report/compare_report.hpp"

#include <cmath>
#include <cstdio>

#include "core/format.hpp"
#include "report/compare_tables.hpp"
#include "study/paper_numbers.hpp"
#include "io/number_text.hpp"
#include "report/simulate_report.hpp"

namespace quadtune {
namespace {

const char* kAxes[] = {"x", "y", "z"};

void Vector3(JsonWriter& j, const char* key, const double (&v)[3]) {
  j.Key(key).BeginArray().Number(v[0]).Number(v[1]).Number(v[2]).EndArray();
}

void RunStatus(JsonWriter& j, const ExperimentRun& run) {
  const SimulationResult& r = run.figures.result;
  j.Field("scenario", run.scenario.name).Field("duration_s", run.scenario.duration_s);
  j.Field("status", StatusCode(r.status)).BoolField("diverged", r.diverged()).Field("end_time_s", r.end_time_s);
  j.Field("saturated_fraction", run.figures.saturated_fraction);
  j.Field("control_effort_rad_s", run.figures.control_effort_rad_s);
}


}  // namespace

void WriteLoopMarginsJson(JsonWriter& j, const LoopMargins& m, const MarginLimits& limits) {
  j.BeginObject().BoolField("valid", m.valid).Field("note", m.note).Field("amplitude", m.amplitude);
  j.BoolField("describing_function", m.describing_function);
  j.Field("gain_margin_db", m.gain_margin_db).Field("lower_gain_margin_db", m.lower_gain_margin_db);
  j.Field("phase_margin_deg", m.phase_margin_deg).Field("delay_margin_s", m.delay_margin_s);
  j.Field("peak_sensitivity", m.peak_sensitivity).Field("peak_sensitivity_db", m.peak_sensitivity_db);
  j.Field("peak_sensitivity_rad_s", m.peak_sensitivity_rad_s);
  j.Key("phase_crossover_rad_s");
  m.phase_crossover_rad_s ? j.Number(*m.phase_crossover_rad_s) : j.Null();
  j.Key("gain_crossover_rad_s");
  m.gain_crossover_rad_s ? j.Number(*m.gain_crossover_rad_s) : j.Null();
  j.IntegerField("dwells", static_cast<std::int64_t>(m.response.size()));
  j.Key("violations").BeginArray();
  for (const MarginViolation& v : CheckMarginLimits(m, limits)) j.String(v.message);
  j.EndArray();
  j.Key("warnings").BeginArray();
  for (const std::string& w : m.warnings) j.String(w);
  j.EndArray();
  j.EndObject();
}

void PrintCalibration(std::ostream& out, const WindCalibration& c) {
  out << "wind calibration (docs/experiments.md §4.1 item 3): the paper's wind figures are flights (GPS/T265 noise, fan\n"
         "turbulence), so the simulated wind force is scaled until the cascade PID's level-1 max error along the wind\n"
         "(x) is the paper's "
      << Format("%.2f", c.target_m) << " m; every controller then flies with the same scale.\n";
  const AeroModel a = c.CalibratedAero();
  out << "  drag model: " << (c.base_from_airframe ? "the airframe's own" : "linear rotor drag plus RflySim's body drag")
      << " (linear d_xy/d_z " << ShortestText(c.base_aero.linear_drag_xy_1_s) << "/"
      << ShortestText(c.base_aero.linear_drag_z_1_s) << " 1/s, quadratic "
      << ShortestText(c.base_aero.quadratic_drag_N_per_m2_s2) << " N/(m/s)^2, aerodynamic centre "
      << ShortestText(c.base_aero.centre_offset_m) << " m);\n    the factor scales its "
      << (c.scales_linear ? "linear rotor drag (force proportional to the airspeed)" : "quadratic drag") << "\n";
  out << "  calibrated factor: " << Format("%.4g", c.drag_scale) << " -> ";
  if (c.scales_linear) {
    out << "d_xy = " << Format("%.4g", a.linear_drag_xy_1_s) << " 1/s, d_z = " << Format("%.4g", a.linear_drag_z_1_s)
        << " 1/s";
  } else {
    out << "quadratic drag " << Format("%.4g", a.quadratic_drag_N_per_m2_s2) << " N/(m/s)^2";
  }
  out << ", after " << c.trace.size() << " runs of the 40 s level-1 hover"
      << (c.converged ? "" : " (NOT converged to 0.5 %: closest point taken)") << "\n";
  out << "  cascade level-1 max error at that factor: x " << Format("%.3f", c.achieved_m[0]) << ", y "
      << Format("%.3f", c.achieved_m[1]) << ", z " << Format("%.3f", c.achieved_m[2])
      << " m\n  (paper 0.12, 0.14, 0.17 m): the wind acts along x; the paper's y and z errors come from what the simulation\n"
         "  does not model (sensor noise, fan turbulence), so only x is matched.\n";
  out << "  motors in the wind tests: T_m = " << ShortestText(c.motor_time_constant_s) << " s"
      << "; position noise sigma = " << ShortestText(c.position_noise_m) << " m"
      << "; Dryden turbulence (MIL-F-8785C) on the mean wind.\n";
  out << "  => in Table 4 and Fig. 11 only the ranking and the ratios between controllers are comparable with the "
         "paper.\n\n";
}

std::string CalibrationCsv(const WindCalibration& c) {
  std::string csv = "drag_scale,max_error_x_m,max_error_y_m,max_error_z_m,diverged\n";
  for (const CalibrationPoint& p : c.trace) {
    csv += ShortestText(p.drag_scale);
    for (const double e : p.max_error_m) csv += "," + ShortestText(e);
    csv += p.diverged ? ",true\n" : ",false\n";
  }
  return csv;
}

void WriteCalibrationJson(JsonWriter& j, const WindCalibration& c) {
  j.BeginObject().Field("drag_scale", c.drag_scale).BoolField("converged", c.converged);
  j.Field("target_level1_x_m", c.target_m);
  Vector3(j, "achieved_level1_m", c.achieved_m);
  const double paper[3] = {0.12, 0.14, 0.17};
  Vector3(j, "paper_level1_cascade_m", paper);
  j.BoolField("base_from_airframe", c.base_from_airframe).BoolField("scales_linear_drag", c.scales_linear);
  const AeroModel a = c.CalibratedAero();
  j.Key("calibrated_aero").BeginObject().Field("linear_drag_xy_1_s", a.linear_drag_xy_1_s);
  j.Field("linear_drag_z_1_s", a.linear_drag_z_1_s).Field("quadratic_drag_N_per_m2_s2", a.quadratic_drag_N_per_m2_s2);
  j.Field("centre_offset_m", a.centre_offset_m).EndObject();
  j.Field("motor_time_constant_s", c.motor_time_constant_s).Field("position_noise_m", c.position_noise_m);
  j.IntegerField("evaluations", static_cast<std::int64_t>(c.trace.size()));
  j.Field("comparable", "only the ranking and the ratios between controllers");
  j.EndObject();
}

void WriteResultsJson(JsonWriter& j, const std::vector<ControllerResults>& results) {
  j.BeginObject();
  for (const ControllerResults& r : results) {
    j.Key(r.controller.family).BeginObject().Field("gains_file", r.controller.gains_file);
    j.Key("step").BeginObject();
    RunStatus(j, r.step);
    for (int i = 0; i < 3; ++i) {
      const StepMetrics& m = (*r.step.figures.step)[i];
      j.Key(kAxes[i]).BeginObject();
      j.Field("rise_time_s", m.rise_time_s).Field("first_crossing_time_s", m.first_crossing_time_s);
      j.Field("overshoot_percent", m.overshoot_percent).Field("settling_time_s", m.settling_time_s);
      j.IntegerField("oscillation_count", m.oscillation_count).IntegerField("extrema_outside_band", m.extrema_outside_band);
      j.Field("final_error_m", m.final_error_m).Field("itae_m_s2", m.itae_m_s2).EndObject();
    }
    j.EndObject();
    j.Key("sine").BeginObject();
    RunStatus(j, r.sine);
    for (int i = 0; i < 3; ++i) {
      const SineMetrics& m = (*r.sine.figures.sine)[i];
      j.Key(kAxes[i]).BeginObject().Field("delay_s", m.delay_s).Field("max_error_m", m.max_error_m).EndObject();
    }
    j.EndObject();
    j.Key("wind_hover").BeginObject();
    RunStatus(j, r.hover);
    j.Key("levels").BeginArray();
    for (const HoverLevelMetrics& h : *r.hover.figures.hover) {
      j.BeginObject().Field("start_s", h.start_s).Field("end_s", h.end_s);
      const bool reached = !r.hover.figures.result.diverged() || r.hover.figures.result.end_time_s >= h.end_s;
      j.BoolField("completed", reached);
      Vector3(j, "max_error_m", h.max_error_m);
      Vector3(j, "rms_error_m", h.rms_error_m);
      j.EndObject();
    }
    j.EndArray().EndObject();
    j.Key("waypoint").BeginObject();
    RunStatus(j, r.waypoint);
    j.Field("arrival_time_s", r.waypoint.figures.arrival ? r.waypoint.figures.arrival->arrival_time_s : NAN);
    j.Key("band_after_arrival_m").BeginArray().Number(r.band.min_m).Number(r.band.max_m).EndArray();
    j.Field("mean_error_after_arrival_m", r.band.mean_m);
    Vector3(j, "max_axis_error_after_arrival_m", r.band.max_axis_error_m);
    j.EndObject();
    j.Key("margins").BeginObject();
    const char* rate[] = {"rate_roll", "rate_pitch", "rate_yaw"};
    const char* position[] = {"position_x", "position_y", "position_z"};
    for (int i = 0; i < 3; ++i) {
      j.Key(rate[i]);
      WriteLoopMarginsJson(j, r.margins.rate[i]);
    }
    for (int i = 0; i < 3; ++i) {
      j.Key(position[i]);
      WriteLoopMarginsJson(j, r.margins.position[i]);
    }
    j.EndObject();
    j.EndObject();
  }
  j.EndObject();
}

void PrintTuning(std::ostream& out, const FamilyTuning& t, const TunerOptions& o, const std::string& gains_file) {
  const TunerSummary& s = t.summary;
  const bool feasible = s.best_violation <= 0.0;
  int diverged = 0;
  for (const RunCost& run : t.check.runs) diverged += run.diverged ? 1 : 0;
  out << "tuned " << FamilyTitle(t.family) << ": " << t.rule << "; " << t.parameters.size() << " searched";
  if (!t.problem.ties.empty()) out << " + " << t.problem.ties.size() << " tied";
  out << "\n  " << (o.run_global ? o.global.algorithm + " (" + std::to_string(o.global.max_evaluations) + ")" : "")
      << (o.run_global && o.run_local ? " + " : "")
      << (o.run_local ? o.local.algorithm + " (" + std::to_string(o.local.max_evaluations) + ")" : "") << ", seed "
      << o.global.seed << "; cost " << Format("%.6g", t.bundled_cost) << " -> " << Format("%.6g", s.best_cost) << " in "
      << s.evaluations << " evaluations, " << Format("%.1f", s.wall_time_s) << " s, "
      << (feasible ? "limits met" : "limits NOT met (violation " + Format("%.3g", s.best_violation) + ")") << ", "
      << (diverged == 0 ? "no run of the problem diverges" : std::to_string(diverged) + " runs of the problem diverge")
      << "; gains: " << gains_file << "\n";
}

void WriteTuningJson(JsonWriter& j, const FamilyTuning& t, const TunerOptions& o, const std::string& gains_file) {
  const TunerSummary& s = t.summary;
  j.BeginObject().Field("rule", t.rule).Field("gains_file", gains_file);
  j.Key("parameters").BeginArray();
  for (std::size_t i = 0; i < t.parameters.size(); ++i) {
    const ParameterInfo& p = t.parameters[i];
    j.BeginObject().Field("name", p.name).Field("unit", p.unit).Field("lower", p.lower).Field("upper", p.upper);
    j.Field("initial", s.initial_x.size() > static_cast<Eigen::Index>(i) ? s.initial_x[static_cast<Eigen::Index>(i)] : NAN);
    j.Field("tuned", s.best_x.size() > static_cast<Eigen::Index>(i) ? s.best_x[static_cast<Eigen::Index>(i)] : NAN);
    j.EndObject();
  }
  j.EndArray();
  j.Key("ties").BeginArray();
  for (const auto& [follower, leader] : t.problem.ties) j.BeginArray().String(follower).String(leader).EndArray();
  j.EndArray();
  j.Key("global").BeginObject().Field("algorithm", o.global.algorithm).BoolField("run", o.run_global);
  j.IntegerField("max_evaluations", o.global.max_evaluations).IntegerField("evaluations", s.global.evaluations);
  j.IntegerField("seed", static_cast<std::int64_t>(o.global.seed)).EndObject();
  j.Key("local").BeginObject().Field("algorithm", o.local.algorithm).BoolField("run", o.run_local);
  j.IntegerField("max_evaluations", o.local.max_evaluations).IntegerField("evaluations", s.local.evaluations);
  j.EndObject();
  j.Field("bundled_cost", t.bundled_cost).Field("start_cost", s.initial_cost).Field("best_cost", s.best_cost);
  j.Field("best_violation", s.best_violation).IntegerField("evaluations", s.evaluations);
  j.Field("wall_time_s", s.wall_time_s).Field("termination", ToString(s.termination));
  int diverged = 0;
  for (const RunCost& run : t.check.runs) diverged += run.diverged ? 1 : 0;
  j.IntegerField("diverged_runs", diverged);
  j.EndObject();
}

std::string TuningCsv(const std::vector<FamilyTuning>& tunings) {
  std::string csv = "family,parameters,tied,evaluations,initial_cost,best_cost,wall_time_s,feasible,termination,rule\n";
  for (const FamilyTuning& t : tunings) {
    csv += t.family + "," + std::to_string(t.parameters.size()) + "," + std::to_string(t.problem.ties.size()) + "," +
           std::to_string(t.summary.evaluations) + "," + ShortestText(t.bundled_cost) + "," +
           ShortestText(t.summary.best_cost) + "," + ShortestText(t.summary.wall_time_s) + "," +
           (t.summary.best_violation <= 0.0 ? "true" : "false") + "," + ToString(t.summary.termination) + ",\"" +
           t.rule + "\"\n";
  }
  return csv;
}

void WritePaperJson(JsonWriter& j) {
  j.BeginArray();
  for (const PaperNumber& n : PaperNumbers()) {
    j.BeginObject().Field("experiment", n.experiment).Field("metric", n.metric).Field("axis", n.axis);
    j.Field("family", n.family);
    j.Key("low");
    n.low ? j.Number(*n.low) : j.Null();
    j.Key("high");
    n.high ? j.Number(*n.high) : j.Null();
    j.BoolField("diverged", n.diverged).Field("text", n.text).Field("source", n.source).Field("remark", n.remark);
    j.EndObject();
  }
  j.EndArray();
}

}  // namespace quadtune
