#include "report/simulate_report.hpp"

#include <cmath>
#include <cstdio>

#include "io/json_writer.hpp"
#include "io/number_text.hpp"

namespace quadtune {
namespace {

const char* kAxes[] = {"x", "y", "z"};
const char* kBodyAxes[] = {"roll", "pitch", "yaw"};

// A fixed-width cell; "-" for a figure that was not reached (NaN).
std::string Cell(double value, int width, const char* format) {
  char buffer[64];
  if (std::isfinite(value)) {
    std::snprintf(buffer, sizeof buffer, format, width, value);
  } else {
    std::snprintf(buffer, sizeof buffer, "%*s", width, "-");
  }
  return buffer;
}

void PrintHeader(std::ostream& out, const RunInfo& info) {
  out << "airframe:   " << info.airframe_name << " (" << info.airframe_file << ")\n";
  if (!info.commands_file.empty()) {
    out << "replay:     " << info.commands_file << ", physics step " << ShortestText(info.step_s) << " s\n";
  } else {
    out << "controller: " << info.family << " (" << info.gains_file << ")\n";
    out << "scenario:   " << info.scenario << ", " << ShortestText(info.duration_s) << " s\n";
  }
}

void PrintStatus(std::ostream& out, const SimulationResult& r) {
  out << "status:     " << ToString(r.status) << " (t = " << ShortestText(r.end_time_s) << " s, " << r.steps
      << " steps)\n";
}

void PrintOutputs(std::ostream& out, const RunInfo& info) {
  if (!info.out_file.empty()) out << "trajectory: " << info.out_file << " (" << info.rows << " rows)\n";
  if (!info.plot_file.empty()) out << "plot:       " << info.plot_file << "\n";
  if (!info.rate_plot_file.empty()) out << "            " << info.rate_plot_file << " (rate steps)\n";
  if (!info.attitude_plot_file.empty()) out << "            " << info.attitude_plot_file << " (attitude steps)\n";
}

// One row per loop and axis: the loop's step in deg/s or deg, the StepMeter figures, the mean error at
// the end, the share of samples with a motor at a limit and the commands' extremes.
void PrintInnerLoopSteps(std::ostream& out, const InnerLoopStepSet& steps) {
  out << "inner-loop steps from hover (rate: acro-like, attitude: angle-mode-like; the position loops hold the "
         "thrust):\n";
  out << "loop      axis   step [deg(/s)]  rise [s]  overshoot [%]  settling [s]  ss error  at limit [%]  "
         "cmd/max range\n";
  auto row = [&](const InnerLoopStepResponse& s) {
    char head[64];
    std::snprintf(head, sizeof head, "%-9s %-6s", InnerLoopName(s.options.loop), BodyAxisName(s.options.axis));
    out << head << Cell(s.options.amplitude * 180.0 / M_PI, 15, "%*.1f") << Cell(s.metrics.rise_time_s, 10, "%*.3f")
        << Cell(s.metrics.overshoot_percent, 15, "%*.2f") << Cell(s.metrics.settling_time_s, 14, "%*.3f")
        << Cell(s.steady_state_error * 180.0 / M_PI, 10, "%*.1e") << Cell(100.0 * s.saturated_fraction, 14, "%*.2f")
        << "  " << Cell(s.min_command_fraction, 4, "%*.2f") << "-" << Cell(s.max_command_fraction, 4, "%-*.2f");
    if (s.result.diverged()) out << "  diverged at t = " << ShortestText(s.result.end_time_s) << " s";
    out << "\n";
  };
  if (steps.rate) {
    for (const InnerLoopStepResponse& s : *steps.rate) row(s);
  } else {
    out << "rate      (none: pid has no rate loop)\n";
  }
  for (const InnerLoopStepResponse& s : steps.attitude) row(s);
  out << "(rise 10-90 %, settling into +-2 % of the step from the step, ss error = mean setpoint - response over "
         "the last 10 % [deg(/s)])\n";
}

void JsonInnerLoop(JsonWriter& j, const std::array<InnerLoopStepResponse, 3>& axes) {
  j.BeginObject();
  for (const InnerLoopStepResponse& s : axes) {
    j.Key(BodyAxisName(s.options.axis)).BeginObject();
    j.Field("amplitude", s.options.amplitude).Field("unit", InnerLoopUnit(s.options.loop));
    j.Field("step_time_s", s.options.step_time_s).Field("duration_s", s.options.duration_s);
    j.Field("status", StatusCode(s.result.status));
    j.Field("rise_time_s", s.metrics.rise_time_s).Field("overshoot_percent", s.metrics.overshoot_percent);
    j.Field("settling_time_s", s.metrics.settling_time_s).Field("steady_state_error", s.steady_state_error);
    j.Field("final_error", s.metrics.final_error_m).Field("peak_time_s", s.peak_time_s);
    j.Field("saturated_fraction", s.saturated_fraction);
    j.Field("min_command_fraction", s.min_command_fraction).Field("max_command_fraction", s.max_command_fraction);
    j.EndObject();
  }
  j.EndObject();
}

void JsonRunInfo(JsonWriter& j, const RunInfo& info) {
  j.Key("airframe").BeginObject().Field("name", info.airframe_name).Field("file", info.airframe_file).EndObject();
  if (info.commands_file.empty()) {
    j.Key("controller").BeginObject().Field("family", info.family).Field("gains_file", info.gains_file).EndObject();
    j.Key("scenario").BeginObject().Field("name", info.scenario).Field("duration_s", info.duration_s).EndObject();
  }
  j.Field("physics_step_s", info.step_s);
}

void JsonResult(JsonWriter& j, const SimulationResult& r) {
  j.Field("status", StatusCode(r.status)).Field("status_text", ToString(r.status));
  j.BoolField("diverged", r.diverged()).Field("end_time_s", r.end_time_s).IntegerField("steps", r.steps);
}

void JsonOutputs(JsonWriter& j, const RunInfo& info) {
  j.IntegerField("rows", info.rows);
  j.Key("outputs").BeginObject();
  j.Key("trajectory_csv");
  info.out_file.empty() ? j.Null() : j.String(info.out_file);
  j.Key("plot");
  info.plot_file.empty() ? j.Null() : j.String(info.plot_file);
  if (info.commands_file.empty()) {
    j.Key("plot_rate_steps");
    info.rate_plot_file.empty() ? j.Null() : j.String(info.rate_plot_file);
    j.Key("plot_attitude_steps");
    info.attitude_plot_file.empty() ? j.Null() : j.String(info.attitude_plot_file);
  }
  j.EndObject();
}

template <class Vector>
void JsonVector(JsonWriter& j, const char* key, const Vector& v) {
  j.Key(key).BeginArray();
  for (Eigen::Index i = 0; i < v.size(); ++i) j.Number(v[i]);
  j.EndArray();
}

}  // namespace

std::string StatusCode(SimulationStatus status) {
  switch (status) {
    case SimulationStatus::kCompleted: return "completed";
    case SimulationStatus::kNonFinite: return "non_finite";
    case SimulationStatus::kPositionRunaway: return "position_runaway";
    case SimulationStatus::kRateRunaway: return "rate_runaway";
    case SimulationStatus::kTiltRunaway: return "tilt_runaway";
  }
  return "unknown";
}

void PrintScenarioText(std::ostream& out, const RunInfo& info, const ScenarioFigures& f, const InnerLoopStepSet* steps) {
  PrintHeader(out, info);
  PrintStatus(out, f.result);
  if (f.step) {
    out << "step response (10-90 % rise, overshoot above target, settling into +-2 %, oscillations = maxima "
           "above the band):\n";
    out << "axis    rise [s]  overshoot [%]  settling [s]  oscillations  final error [m]\n";
    for (int i = 0; i < 3; ++i) {
      const StepMetrics& m = (*f.step)[i];
      char count[16];
      std::snprintf(count, sizeof count, "%12d", m.oscillation_count);
      out << kAxes[i] << "   " << Cell(m.rise_time_s, 11, "%*.3f") << Cell(m.overshoot_percent, 15, "%*.2f")
          << Cell(m.settling_time_s, 14, "%*.3f") << "  " << count << Cell(m.final_error_m, 17, "%*.2e") << "\n";
    }
    out << "('-': not reached)\n";
  }
  if (f.sine) {
    out << "sine tracking (whole periods from the second one on):\n";
    out << "axis   delay [s]  max error [m]\n";
    for (int i = 0; i < 3; ++i) {
      const SineMetrics& m = (*f.sine)[i];
      out << kAxes[i] << "   " << Cell(m.delay_s, 11, "%*.4f") << Cell(m.max_error_m, 15, "%*.5f") << "\n";
    }
  }
  if (f.arrival) {
    const ArrivalMetrics& a = *f.arrival;
    out << "waypoint arrival (for good within the arrival radius): t = " << Cell(a.arrival_time_s, 1, "%*.3f")
        << " s, error after arrival max " << Cell(a.max_error_after_m, 1, "%*.4f") << " m, mean "
        << Cell(a.mean_error_after_m, 1, "%*.4f") << " m\n";
  }
  if (f.hover) {
    out << "hover in wind, per wind level (max and RMS |error| per axis):\n";
    out << "level  from [s]   to [s]   max x [m]  max y [m]  max z [m]   rms x [m]  rms y [m]  rms z [m]\n";
    for (std::size_t l = 0; l < f.hover->size(); ++l) {
      const HoverLevelMetrics& h = (*f.hover)[l];
      char level[32];
      std::snprintf(level, sizeof level, "%5zu", l + 1);
      out << level << Cell(h.start_s, 10, "%*.1f") << Cell(h.end_s, 9, "%*.1f");
      for (int i = 0; i < 3; ++i) out << Cell(h.max_error_m[i], i == 0 ? 12 : 11, "%*.4f");
      for (int i = 0; i < 3; ++i) out << Cell(h.rms_error_m[i], i == 0 ? 12 : 11, "%*.4f");
      out << "\n";
    }
  }
  char saturation[64];
  std::snprintf(saturation, sizeof saturation, "%.2f %%", 100.0 * f.saturated_fraction);
  out << "motor commands at a limit: " << saturation << " of samples\n";
  char effort[64];
  std::snprintf(effort, sizeof effort, "%.2f", f.control_effort_rad_s);
  out << "control effort (RMS of commands - hover speed): " << effort << " rad/s\n";
  if (f.hsic_state_counts) {
    out << "HSIC states (samples per state):\n";
    out << "axis  ";
    for (int s = 1; s <= 7; ++s) out << "         λ" << s;
    out << "\n";
    for (int a = 0; a < 3; ++a) {
      char name[16];
      std::snprintf(name, sizeof name, "%-6s", kBodyAxes[a]);
      out << name;
      for (const std::uint64_t n : (*f.hsic_state_counts)[a]) {
        char cell[24];
        std::snprintf(cell, sizeof cell, "%11llu", static_cast<unsigned long long>(n));
        out << cell;
      }
      out << "\n";
    }
  }
  if (steps) PrintInnerLoopSteps(out, *steps);
  PrintOutputs(out, info);
}

void PrintScenarioJson(std::ostream& out, const RunInfo& info, const ScenarioFigures& f, const InnerLoopStepSet* steps) {
  JsonWriter j(out);
  j.BeginDocument("simulate").Field("mode", "closed_loop");
  JsonRunInfo(j, info);
  JsonResult(j, f.result);
  j.Field("saturated_fraction", f.saturated_fraction).Field("control_effort_rad_s", f.control_effort_rad_s);
  j.Key("step");
  if (f.step) {
    j.BeginObject();
    for (int i = 0; i < 3; ++i) {
      const StepMetrics& m = (*f.step)[i];
      j.Key(kAxes[i]).BeginObject();
      j.Field("rise_time_s", m.rise_time_s).Field("first_crossing_time_s", m.first_crossing_time_s);
      j.Field("overshoot_percent", m.overshoot_percent).Field("settling_time_s", m.settling_time_s);
      j.IntegerField("oscillation_count", m.oscillation_count).IntegerField("extrema_outside_band", m.extrema_outside_band);
      j.Field("final_error_m", m.final_error_m).Field("iae_m_s", m.iae_m_s).Field("ise_m2_s", m.ise_m2_s);
      j.Field("itae_m_s2", m.itae_m_s2);
      j.EndObject();
    }
    j.EndObject();
  } else {
    j.Null();
  }
  j.Key("sine");
  if (f.sine) {
    j.BeginObject();
    for (int i = 0; i < 3; ++i) {
      const SineMetrics& m = (*f.sine)[i];
      j.Key(kAxes[i]).BeginObject().Field("delay_s", m.delay_s).Field("max_error_m", m.max_error_m).EndObject();
    }
    j.EndObject();
  } else {
    j.Null();
  }
  j.Key("arrival");
  if (f.arrival) {
    j.BeginObject().Field("arrival_time_s", f.arrival->arrival_time_s);
    j.Field("max_error_after_m", f.arrival->max_error_after_m).Field("mean_error_after_m", f.arrival->mean_error_after_m);
    j.EndObject();
  } else {
    j.Null();
  }
  j.Key("hover");
  if (f.hover) {
    j.BeginArray();
    for (const HoverLevelMetrics& h : *f.hover) {
      j.BeginObject().Field("start_s", h.start_s).Field("end_s", h.end_s);
      JsonVector(j, "max_error_m", Eigen::Map<const Eigen::Vector3d>(h.max_error_m));
      JsonVector(j, "rms_error_m", Eigen::Map<const Eigen::Vector3d>(h.rms_error_m));
      j.EndObject();
    }
    j.EndArray();
  } else {
    j.Null();
  }
  j.Key("hsic_state_counts");
  if (f.hsic_state_counts) {
    j.BeginObject();
    for (int a = 0; a < 3; ++a) {
      j.Key(kBodyAxes[a]).BeginArray();
      for (const std::uint64_t n : (*f.hsic_state_counts)[a]) j.Integer(static_cast<std::int64_t>(n));
      j.EndArray();
    }
    j.EndObject();
  } else {
    j.Null();
  }
  j.Key("inner_loop_steps");
  if (steps) {
    j.BeginObject().Key("rate");
    if (steps->rate) {
      JsonInnerLoop(j, *steps->rate);
    } else {
      j.Null();
    }
    j.Key("attitude");
    JsonInnerLoop(j, steps->attitude);
    j.EndObject();
  } else {
    j.Null();
  }
  JsonOutputs(j, info);
  j.EndObject();
  out << "\n";
}

void PrintReplayText(std::ostream& out, const RunInfo& info, const SimulationResult& result,
                     const PlantState& s) {
  PrintHeader(out, info);
  PrintStatus(out, result);
  char line[256];
  std::snprintf(line, sizeof line, "end state:  position (%.6f, %.6f, %.6f) m, velocity (%.6f, %.6f, %.6f) m/s\n",
                s.position_W_m.x(), s.position_W_m.y(), s.position_W_m.z(), s.velocity_W_m_s.x(),
                s.velocity_W_m_s.y(), s.velocity_W_m_s.z());
  out << line;
  std::snprintf(line, sizeof line, "            q (%.6f, %.6f, %.6f, %.6f), rates (%.6f, %.6f, %.6f) rad/s\n",
                s.attitude_WB[0], s.attitude_WB[1], s.attitude_WB[2], s.attitude_WB[3], s.rate_B_rad_s.x(),
                s.rate_B_rad_s.y(), s.rate_B_rad_s.z());
  out << line;
  std::snprintf(line, sizeof line, "            rotors (%.3f, %.3f, %.3f, %.3f) rad/s\n", s.rotor_speed_rad_s[0],
                s.rotor_speed_rad_s[1], s.rotor_speed_rad_s[2], s.rotor_speed_rad_s[3]);
  out << line;
  PrintOutputs(out, info);
}

void PrintReplayJson(std::ostream& out, const RunInfo& info, const SimulationResult& result,
                     const PlantState& s) {
  JsonWriter j(out);
  j.BeginDocument("simulate").Field("mode", "replay");
  JsonRunInfo(j, info);
  j.Field("commands_file", info.commands_file);
  JsonResult(j, result);
  j.Key("end_state").BeginObject().Field("t_s", result.end_time_s);
  JsonVector(j, "position_W_m", s.position_W_m);
  JsonVector(j, "velocity_W_m_s", s.velocity_W_m_s);
  JsonVector(j, "attitude_WB", s.attitude_WB);
  JsonVector(j, "rate_B_rad_s", s.rate_B_rad_s);
  JsonVector(j, "rotor_speed_rad_s", s.rotor_speed_rad_s);
  j.EndObject();
  JsonOutputs(j, info);
  j.EndObject();
  out << "\n";
}

}  // namespace quadtune
