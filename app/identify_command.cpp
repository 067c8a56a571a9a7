#include "app/identify_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <utility>

#include <boost/program_options.hpp>

#include "app/command_line.hpp"
#include "app/cli.hpp"
#include "core/format.hpp"
#include "io/input_error.hpp"
#include "io/json_writer.hpp"
#include "io/motor_log.hpp"
#include "io/number_text.hpp"
#include "io/output_file.hpp"
#include "report/html_pages.hpp"
#include "report/plot.hpp"
#include "optimize/motor_identification.hpp"

namespace po = boost::program_options;

namespace quadtune::app {
namespace {

po::options_description Options() {
  po::options_description d("Options", 110, 60);
  d.add_options()
      ("log", po::value<std::string>()->value_name("LOG"),
       "the log (required): a thrust-stand or any CSV, a Betaflight blackbox CSV, a PX4 ULog (.ulg) or an "
       "ArduPilot DataFlash log (.bin).")
      ("format", po::value<std::string>()->value_name("F")->default_value("auto"),
       "auto | rcbenchmark | csv | blackbox | ulog | dataflash. auto recognises a ULog or DataFlash log by its "
       "first bytes (motor commands and rotor speeds found by their topics), a blackbox CSV by its header "
       "(motor[i] against eRPM[i] or omega), an RCbenchmark/Tyto thrust-stand export by its header ('Time (s)', "
       "'ESC signal', 'Motor Optical Speed (rad/s)'); any other CSV needs --time, --command, --speed.")
      ("time", po::value<std::string>()->value_name("COL"), "time column (header name).")
      ("command", po::value<std::vector<std::string>>()->value_name("COL")->composing(),
       "command column(s), one per motor: repeat the option or give a comma list (motor[0],motor[1]).")
      ("speed", po::value<std::vector<std::string>>()->value_name("COL")->composing(),
       "rotor speed column(s), in the same order as --command. Thrust-stand default: the optical speed "
       "column (the electrical one when the optical is all zero).")
      ("time-unit", po::value<std::string>()->value_name("U"),
       "s | ms | us. Default: from the header ('Time (s)', 'time_us'), else s.")
      ("command-unit", po::value<std::string>()->value_name("U"),
       "pwm_us | dshot | normalized (the mapping onto the throttle is below). Default: '(us)' or '_us' in the "
       "header means PWM, else recognised from the values (0..1 normalised, 800..2200 PWM, 0..2047 DShot) and "
       "said so on stderr.")
      ("speed-unit", po::value<std::string>()->value_name("U"),
       "rpm | rad_s | erpm (electrical RPM; needs --poles). Default: from the header ('(rad/s)', '_rpm'), else rad/s.")
      ("poles", po::value<int>()->value_name("N")->default_value(0),
       "motor magnet count for erpm: an even number >= 2 (e.g. 14).")
      ("motor", po::value<int>()->value_name("N"), "fit only motor N (0-based index into the column lists). "
       "Default: every motor, one model for all.")
      ("start", po::value<double>()->value_name("S"), "use only samples at log time >= S [s].")
      ("end", po::value<double>()->value_name("S"), "use only samples at log time <= S [s].")
      ("step-threshold", po::value<double>()->value_name("G")->default_value(0.05, "0.05"),
       "a command change of at least G (fraction of full throttle) between two samples is a step.")
      ("max-delay", po::value<double>()->value_name("S")->default_value(0.1, "0.1"), "largest delay searched [s].")
      ("symmetric", po::bool_switch(), "one time constant for rising and falling speed (default: separate "
                                        "constants when both directions have usable steps).")
      ("shared-map", po::bool_switch(), "one throttle map k, p for all steps in the joint fit (default: a local "
                                         "map per step; real maps bend).")
      ("loss", po::value<std::string>()->value_name("L")->default_value("huber"),
       "huber | cauchy | none: per-sample robust loss at 3 noise sigma (for glitches).")
      ("out", po::value<std::string>()->value_name("DIR"),
       "write into DIR: motor.yaml (the airframe motor section with 95 % intervals), report.txt, fit.csv "
       "(measured and fitted speed per step), step_NN.png (one plot per step, needs gnuplot) and report.html (all of it "
       "on one self-contained page).")
      ("no-plots", po::bool_switch(), "with --out: skip the PNG plots.")
      ("json", po::bool_switch(), "print ONE JSON object with every figure on stdout; the table goes to stderr.")
      ("force", po::bool_switch(), "overwrite existing files in --out (never done without it).")
      ("help,h", "this help.");
  return d;
}

std::vector<std::string> SplitList(const po::variables_map& vm, const char* key) {
  std::vector<std::string> out;
  if (!vm.count(key)) return out;
  for (const std::string& item : vm[key].as<std::vector<std::string>>()) {
    std::size_t pos = 0;
    while (pos <= item.size()) {
      const std::size_t comma = std::min(item.find(',', pos), item.size());
      std::string name = item.substr(pos, comma - pos);
      while (!name.empty() && name.front() == ' ') name.erase(0, 1);
      while (!name.empty() && name.back() == ' ') name.pop_back();
      if (name.empty()) throw UsageError(std::string("--") + key + ": expected column names, found an empty name in " + Quoted(item));
      out.push_back(name);
      pos = comma + 1;
    }
  }
  return out;
}

// ---- motor.yaml ----

std::string Num(double v) { return Format("%.6g", v); }

std::string Interval(const Estimate& e) { return "[" + Num(e.lower_95) + ", " + Num(e.upper_95) + "]"; }

std::string Yaml(const MotorIdentificationSummary& s, const MotorLog& log) {
  const MotorModel m = s.Model();
  const MotorFit& j = s.joint;
  int used = 0;
  for (const StepResult& r : s.steps) used += r.used;
  std::ostringstream y;
  y << "# Motor/ESC model identified by `quadtune identify` from " << log.path.string() << "\n"
    << "# (" << log.format << "; command";
  for (const std::string& c : log.command_columns) y << " '" << c << "'";
  y << " as " << log.command_unit << ": " << ThrottleMappingText(log.command_unit) << "; speed";
  for (const std::string& c : log.speed_columns) y << " '" << c << "'";
  y << ").\n"
    << "# " << used << " of " << s.steps.size() << " steps used (" << j.directions << " responses); joint fit RMSE "
    << Format("%.3g", j.rmse_rad_s) << " rad/s, R^2 " << Format("%.5f", j.r_squared) << ".\n"
    << "# *_ci95_s and the 95 % in the comments: intervals from the covariance of the joint fit (Student t), widened x"
    << Format("%.2f", j.interval_inflation) << " for correlated residuals;\n"
    << "# they are statistical: the step-to-step spread of the constants (report.txt) can be wider.\n";
  auto spread = [&](const char* what, const StepSpread& sp) {
    if (sp.steps > 0) {
      y << Format("# %s of the steps alone: %.4g .. %.4g s (median %.4g s, %d steps)\n", what, sp.min, sp.max, sp.median,
                  sp.steps);
    }
  };
  spread(j.separate_fall ? "rise time constants" : "time constants", s.TimeConstantSpread(false));
  if (j.separate_fall) spread("fall time constants", s.TimeConstantSpread(true));
  spread("delays", s.DelaySpread());
  for (const std::string& note : s.notes) y << "# note: " << note << "\n";
  y << "motor:\n";
  auto line = [&](const char* key, double value, const std::string& comment) {
    std::string text = std::string("  ") + key + ": " + Num(value);
    if (!comment.empty()) {
      text.resize(std::max<std::size_t>(text.size() + 1, 40), ' ');
      text += "# " + comment;
    }
    y << text << "\n";
  };
  auto interval = [&](const char* key, const Estimate& e) {
    if (e.has_interval) y << "  " << key << ": " << Interval(e) << "\n";
  };
  // The airframe loader takes intervals for T_m and τ (time_constant_ci95_s, delay_ci95_s: what the
  // robustness spreads draw from); the other intervals go in comments so that the section pastes as is.
  auto in_comment = [](const Estimate& e) { return e.has_interval ? ", 95 %: " + Interval(e) : std::string(); };
  line("time_constant_s", m.time_constant_s,
       j.separate_fall ? "rising speed [s]" : "[s], from " + j.directions + " steps, both directions");
  interval("time_constant_ci95_s", j.time_constant_s);
  if (j.separate_fall) line("time_constant_fall_s", m.time_constant_fall_s, "falling speed [s]" + in_comment(j.time_constant_fall_s));
  line("delay_s", m.delay_s, j.delay_at_bound ? "[s] at the search bound" : "[s], includes sensor/logging latency");
  interval("delay_ci95_s", j.delay_s);
  line("speed_min_rad_s", m.speed_min_rad_s, "observed (0.5 percentile), not a tested limit");
  line("speed_max_rad_s", m.speed_max_rad_s, "observed (99.5 percentile), not a tested limit");
  line("throttle_slope_rad_s", m.throttle_slope_rad_s,
       Format("k per unit throttle (%.4g rad/s per %s unit)", m.throttle_slope_rad_s / CommandUnitsPerThrottle(log.command_unit),
              log.command_unit.c_str()) + in_comment(s.map.slope_rad_s));
  line("throttle_offset_rad_s", m.throttle_offset_rad_s, "p: speed = k * throttle + p" + in_comment(s.map.offset_rad_s));
  return y.str();
}

// ---- fit.csv ----

std::string FitCsv(const MotorIdentificationSummary& s) {
  std::string out = "step,t_s,throttle,measured_rad_s,step_fit_rad_s,joint_model_rad_s\n";
  for (std::size_t i = 0; i < s.steps.size(); ++i) {
    const StepResult& r = s.steps[i];
    for (std::size_t k = 0; k < r.time_s.size(); ++k) {
      out += std::to_string(i + 1) + "," + Text17(r.time_s[k]) + "," + Text17(r.throttle[k]) + "," +
             Text17(r.measured_rad_s[k]) + "," + (r.fitted_rad_s.empty() ? "" : Text17(r.fitted_rad_s[k])) + "," +
             (r.joint_rad_s.empty() ? "" : Text17(r.joint_rad_s[k])) + "\n";
    }
  }
  return out;
}

// ---- plots (one gnuplot run draws every step) ----

// A gnuplot double-quoted string (lines joined by \n), with its own quotes and backslashes escaped.
std::string GnuplotText(const std::vector<std::string>& lines) {
  std::string text = "\"";
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (i > 0) text += "\\n";
    for (const char c : lines[i]) {
      if (c == '"' || c == '\\') text += '\\';
      text += c;
    }
  }
  return text + "\"";
}

std::string StepTitle(const MotorIdentificationSummary& s, std::size_t i) {
  const StepResult& r = s.steps[i];
  std::vector<std::string> lines = {Format("step %zu: %s, throttle %.3f -> %.3f at t = %.3f s", i + 1,
                                           r.channel_name.c_str(), r.step.throttle_from, r.step.throttle_to,
                                           r.step.step_times_s.front())};
  if (r.fit.fitted) {
    std::string fit = Format("this step: T_m %.1f ms", 1e3 * r.fit.time_constant_s.value);
    if (r.fit.separate_fall) fit += Format(", T_fall %.1f ms", 1e3 * r.fit.time_constant_fall_s.value);
    fit += Format(", delay %.1f ms, RMSE %.1f rad/s", 1e3 * r.fit.delay_s.value, r.fit.rmse_rad_s);
    lines.push_back(fit);
  }
  if (!r.used) lines.push_back("EXCLUDED from the fits: " + r.excluded_because);
  return GnuplotText(lines);
}

void Plot(const MotorIdentificationSummary& s, std::vector<std::unique_ptr<OutputFile>>& plots) {
  TempFile data("quadtune-identify-data");
  {
    std::ofstream d(data.path());
    for (const StepResult& r : s.steps) {
      const double t0 = r.step.step_times_s.front();
      for (std::size_t k = 0; k < r.time_s.size(); ++k) {
        d << Format("%.9g %.9g %s %s %.6g\n", r.time_s[k] - t0, r.measured_rad_s[k],
                    r.fitted_rad_s.empty() ? "NaN" : Format("%.9g", r.fitted_rad_s[k]).c_str(),
                    r.joint_rad_s.empty() ? "NaN" : Format("%.9g", r.joint_rad_s[k]).c_str(), r.throttle[k]);
      }
      d << "\n\n";
    }
    if (!d) throw InputError(data.path().string() + ": expected a writable temporary file, found a write error");
  }
  std::ostringstream g;
  const bool svg = !plots.empty() && plots.front()->path().extension() == ".svg";
  g << (svg ? "set terminal svg size 1000,650 dynamic enhanced font 'Sans,11' background rgb 'white'\n"
            : "set terminal pngcairo size 1000,650 enhanced font 'Sans,10'\n")
    << "set grid\nset key bottom right box opaque\nset xlabel 'time from the step [s]'\n"
       "set ylabel 'rotor speed [rad/s]'\nset y2label 'throttle'\nset ytics nomirror\nset y2tics\n";
  for (std::size_t i = 0; i < s.steps.size(); ++i) {
    const StepResult& r = s.steps[i];
    const std::string file = GnuplotQuoted(data.path().string());
    g << "set output " << GnuplotQuoted(plots[i]->temp_path().string()) << "\n"
      << "set title " << StepTitle(s, i) << " noenhanced\n"
      << "plot " << file << " index " << i << " using 1:2 with points pt 7 ps 0.6 lc rgb '#1f77b4' title 'measured'";
    if (!r.fitted_rad_s.empty()) {
      g << ", '' index " << i << " using 1:3 with lines lw 2 lc rgb '#d62728' title 'fit of this step'";
    }
    if (!r.joint_rad_s.empty()) {
      g << ", '' index " << i << " using 1:4 with lines lw 1.5 dt 2 lc rgb '#2ca02c' title "
        << (r.used ? "'joint fit'" : "'joint model (prediction)'");
    }
    g << ", '' index " << i << " using 1:5 axes x1y2 with steps lw 1 lc rgb '#7f7f7f' title 'command (throttle)'\n";
  }
  g << "set output\n";
  std::vector<const OutputFile*> outputs;
  for (const auto& p : plots) outputs.push_back(p.get());
  RunGnuplot(g.str(), outputs, "the step plots (Debian package gnuplot-nox; or pass --no-plots)");
}

// ---- JSON ----


void JsonFit(JsonWriter& j, const MotorFit& f, double units_per_throttle) {
  if (!f.fitted) {
    j.Null();
    return;
  }
  j.BeginObject().Field("directions", f.directions).BoolField("separate_fall", f.separate_fall);
  JsonEstimate(j, "time_constant_s", f.time_constant_s);
  if (f.separate_fall) {
    JsonEstimate(j, "time_constant_fall_s", f.time_constant_fall_s);
  } else {
    j.Key("time_constant_fall_s").Null();
  }
  JsonEstimate(j, "delay_s", f.delay_s);
  j.BoolField("delay_at_bound", f.delay_at_bound);
  j.Key("maps").BeginArray();
  for (const LocalThrottleMap& m : f.maps) {
    j.BeginObject();
    JsonEstimate(j, "initial_speed_rad_s", m.initial_speed_rad_s);
    JsonEstimate(j, "throttle_slope_rad_s", m.slope_rad_s);
    JsonEstimate(j, "throttle_offset_rad_s", m.offset_rad_s);
    j.Field("slope_rad_s_per_command_unit", m.slope_rad_s.value / units_per_throttle);
    j.Field("throttle_min", m.throttle_min).Field("throttle_max", m.throttle_max).EndObject();
  }
  j.EndArray();
  j.IntegerField("steps", f.steps).IntegerField("samples", f.samples).IntegerField("parameters", f.parameters);
  j.IntegerField("iterations", f.iterations).Field("initial_cost", f.initial_cost).Field("final_cost", f.final_cost);
  j.Field("rmse_rad_s", f.rmse_rad_s).Field("r_squared", f.r_squared).Field("noise_rad_s", f.noise_rad_s);
  j.IntegerField("outliers", f.outliers).Field("residual_correlation", f.residual_correlation);
  j.Field("interval_inflation", f.interval_inflation).Field("grid_time_constant_s", f.grid_time_constant_s);
  j.Field("grid_delay_s", f.grid_delay_s).Field("solve_time_s", f.solve_time_s).Field("message", f.message);
  j.EndObject();
}

void JsonQuality(JsonWriter& j, const StepQuality& q) {
  j.Key("quality").BeginObject().IntegerField("samples", q.samples).Field("duration_s", q.duration_s);
  j.Field("sample_rate_hz", q.sample_rate_hz).Field("median_interval_s", q.median_interval_s);
  j.Field("max_interval_s", q.max_interval_s).Key("gaps").BeginArray();
  for (const LoggingGap& g : q.gaps) j.BeginObject().Field("start_s", g.start_s).Field("length_s", g.length_s).EndObject();
  j.EndArray();
  j.Key("gap_over_response");
  if (q.gap_over_response.length_s > 0.0) {
    j.BeginObject().Field("start_s", q.gap_over_response.start_s).Field("length_s", q.gap_over_response.length_s);
    j.Field("after_step_s", q.gap_after_step_s).EndObject();
  } else {
    j.Null();
  }
  j.Field("throttle_range", q.throttle_range).Field("speed_range_rad_s", q.speed_range_rad_s);
  j.Field("noise_rad_s", q.noise_rad_s).Field("signal_to_noise", q.signal_to_noise);
  j.Field("saturated_fraction", q.saturated_fraction).Key("flags").BeginArray();
  for (unsigned bit = 1; bit <= (1u << 15); bit <<= 1) {
    if (q.flags & bit) j.String(StepFlagText(static_cast<StepFlag>(bit)));
  }
  j.EndArray().BoolField("usable", q.usable()).EndObject();
}

void Json(std::ostream& out, const MotorIdentificationSummary& s, const MotorLog& log,
          const std::vector<std::string>& outputs) {
  const double units = CommandUnitsPerThrottle(log.command_unit);
  JsonWriter j(out);
  j.BeginDocument("identify").Field("log", log.path.string()).Field("format", log.format);
  j.Field("time_column", log.time_column).Key("command_columns").BeginArray();
  for (const std::string& c : log.command_columns) j.String(c);
  j.EndArray().Key("speed_columns").BeginArray();
  for (const std::string& c : log.speed_columns) j.String(c);
  j.EndArray().Field("time_unit", log.time_unit).Field("command_unit", log.command_unit);
  j.Field("speed_unit", log.speed_unit).Field("throttle_mapping", ThrottleMappingText(log.command_unit));
  j.IntegerField("rows", log.rows);
  int used = 0;
  for (const StepResult& r : s.steps) used += r.used;
  j.IntegerField("steps_found", static_cast<std::int64_t>(s.steps.size())).IntegerField("steps_used", used);
  j.Key("steps").BeginArray();
  for (std::size_t i = 0; i < s.steps.size(); ++i) {
    const StepResult& r = s.steps[i];
    j.BeginObject().IntegerField("index", static_cast<std::int64_t>(i + 1)).Field("channel", r.channel_name);
    j.IntegerField("motor", r.step.channel).Key("step_times_s").BeginArray();
    for (const double t : r.step.step_times_s) j.Number(t);
    j.EndArray().Field("throttle_from", r.step.throttle_from).Field("throttle_to", r.step.throttle_to);
    j.Field("direction", r.step.rises && r.step.falls ? "both" : r.step.rises ? "up" : "down");
    j.Field("start_s", r.time_s.empty() ? 0.0 : r.time_s.front()).Field("end_s", r.time_s.empty() ? 0.0 : r.time_s.back());
    JsonQuality(j, r.step.quality);
    j.Key("after_gap");
    if (r.gap_checked) {
      j.BeginObject().Field("done_measured", r.done_after_gap_measured).Field("done_model", r.done_after_gap_model);
      j.EndObject();
    } else {
      j.Null();
    }
    j.BoolField("used", r.used).Key("excluded_because");
    if (r.used) {
      j.Null();
    } else {
      j.String(r.excluded_because);
    }
    j.Key("fit");
    JsonFit(j, r.fit, units);
    j.EndObject();
  }
  j.EndArray().Key("joint");
  JsonFit(j, s.joint, units);
  const MotorModel m = s.Model();
  j.Key("motor").BeginObject().Field("time_constant_s", m.time_constant_s);
  auto interval = [&](const char* key, const Estimate& e) {
    j.Key(key);
    if (e.has_interval) {
      j.BeginArray().Number(e.lower_95).Number(e.upper_95).EndArray();
    } else {
      j.Null();
    }
  };
  interval("time_constant_ci95_s", s.joint.time_constant_s);
  if (s.joint.separate_fall) {
    j.Field("time_constant_fall_s", m.time_constant_fall_s);
    interval("time_constant_fall_ci95_s", s.joint.time_constant_fall_s);
  }
  j.Field("delay_s", m.delay_s);
  interval("delay_ci95_s", s.joint.delay_s);
  j.Field("speed_min_rad_s", m.speed_min_rad_s).Field("speed_max_rad_s", m.speed_max_rad_s);
  j.Field("throttle_slope_rad_s", m.throttle_slope_rad_s);
  interval("throttle_slope_ci95_rad_s", s.map.slope_rad_s);
  j.Field("throttle_offset_rad_s", m.throttle_offset_rad_s);
  interval("throttle_offset_ci95_rad_s", s.map.offset_rad_s);
  j.EndObject();
  auto spread = [&](const char* key, const StepSpread& sp) {
    j.Key(key);
    if (sp.steps == 0) {
      j.Null();
      return;
    }
    j.BeginObject().Field("min", sp.min).Field("median", sp.median).Field("max", sp.max).IntegerField("steps", sp.steps);
    j.EndObject();
  };
  j.Key("step_spread").BeginObject();
  spread("time_constant_s", s.TimeConstantSpread(false));
  spread("time_constant_fall_s", s.joint.separate_fall ? s.TimeConstantSpread(true) : StepSpread{});
  spread("delay_s", s.DelaySpread());
  j.EndObject();
  j.Key("throttle_map").BeginObject().IntegerField("points", s.map.points);
  j.Field("max_deviation_rad_s", s.map.max_deviation_rad_s);
  j.Field("slope_rad_s_per_command_unit", s.map.slope_rad_s.value / units).EndObject();
  j.Key("notes").BeginArray();
  for (const std::string& n : log.notes) j.String(n);
  for (const std::string& n : s.notes) j.String(n);
  j.EndArray().Key("outputs").BeginArray();
  for (const std::string& o : outputs) j.String(o);
  j.EndArray().Field("time_s", s.total_time_s).EndObject();
  out << "\n";
}

std::string StepsSummary(const std::vector<MotorStep>& steps) {
  std::string text;
  for (std::size_t i = 0; i < steps.size() && i < 3; ++i) text += (i ? ", " : " at ") + Format("%.3f s", steps[i].step_times_s.front());
  return text;
}

}  // namespace

void JsonEstimate(JsonWriter& j, const char* key, const Estimate& e) {
  j.Key(key).BeginObject().Field("value", e.value);
  if (e.has_interval) {
    j.Field("standard_error", e.standard_error).Key("ci95").BeginArray().Number(e.lower_95).Number(e.upper_95).EndArray();
  } else {
    j.Key("standard_error").Null().Key("ci95").Null();
  }
  j.EndObject();
}

std::string IdentifyHelp() {
  std::ostringstream h;
  h << "quadtune identify: fit the motor/ESC model of the simulator to logged command steps:\n"
       "  dOmega/dt = (k * G(t - delay) + p - Omega) / T_m     (T_m separate for rising and falling speed)\n"
       "with G the throttle in [0, 1]. Gives T_m, the delay and the throttle map k, p with 95 % intervals, and\n"
       "writes the motor section of an airframe file.\n\n"
       "Usage:\n"
       "  quadtune identify --log LOG [--format auto|rcbenchmark|csv|blackbox|ulog|dataflash]\n"
       "                    [--time COL --command COL --speed COL ...]\n"
       "                    [--motor N] [--start S] [--end S] [--out DIR] [--json] [--force]\n\n"
    << Options()
    << "\nCommand units, mapped onto the throttle G in [0, 1] of the model:\n"
       "  pwm_us      G = (us - 1000)/1000      1000 us = zero throttle, 2000 us = full (not clipped)\n"
       "  dshot       G = (value - 48)/1999     48 = zero throttle, 2047 = full; 0 = disarmed and 1..47 are\n"
       "                                        DShot special commands: the motor is not driven\n"
       "  normalized  G = value                 0..1\n"
       "Speed units: rad_s; rpm (x 2 pi/60); erpm (electrical RPM: divided by the pole pairs, --poles N / 2);\n"
       "erpm100 (Betaflight's blackbox eRPM[n] field, eRPM/100: blackbox.c, dshot.c; needs --poles).\n"
       "Flight logs: PX4 ULog actuator_motors.control[i] (else actuator_outputs.output[i] as PWM) against\n"
       "esc_status.esc[k].esc_rpm (slot k to motor by actuator_function); ArduPilot RCOU.C<n> (n from\n"
       "SERVO<n>_FUNCTION) against ESC[instance].RPM; the command held onto the speed samples. Rotor speed\n"
       "logged under 100 Hz cannot resolve the motor lag: the log is refused with its rate and how to log faster\n"
       "(PX4: SDLOG_PROFILE high rate; ArduPilot and Betaflight: bidirectional DShot telemetry).\n"
       "Time units: s, ms, us. Inside everything is SI: seconds, rad/s, k in rad/s per unit throttle.\n\n"
       "What it does: finds the command steps (changes >= --step-threshold), cuts out the log around each,\n"
       "checks each step's data (samples, sample rate, gaps, excitation, saturation) and LEAVES OUT steps with\n"
       "a logging gap over the response (the rise cannot be seen: fitting it anyway gives false, fast constants),\n"
       "steps to or from a stopped or disarmed motor (start-up and coasting are not this model) and steps with\n"
       "no response above the noise. Each usable step is fitted alone (grid over T_m and delay, then Ceres),\n"
       "then all together: shared T_m and delay, each step its own local map (the global k, p of motor.yaml is a\n"
       "line through those). The delay is continuous (the command switch moves between samples), and includes\n"
       "the sensor's and logger's own latency. Intervals come from ceres::Covariance, widened for correlated\n"
       "residuals; the step-to-step spread printed beside them can be wider (the lag varies with speed).\n\n"
       "Printed (stdout, or stderr with --json): one row per step (quality, own fit, status) and the joint fit.\n"
       "motor.yaml holds exactly the airframe keys (time_constant_s, time_constant_fall_s when separate,\n"
       "delay_s, speed_min_rad_s, speed_max_rad_s, throttle_slope_rad_s, throttle_offset_rad_s) and the interval\n"
       "keys the airframe loader reads, time_constant_ci95_s and delay_ci95_s: [lo, hi] (robustness spreads draw\n"
       "from them); the other intervals are in comments. Paste its motor: section into an airframe file.\n\n"
       "Samples kept (inside --start/--end) must be physical: a rotor speed beyond +-1e5 rad/s (+-954930 rpm)\n"
       "or a command whose throttle G lies outside [-1, 2] (PWM 0..3000 us, DShot up to 4046) is a logging\n"
       "glitch and refused with its line and column (cut it out with --start/--end); a fit that is not finite\n"
       "is no fit, and nothing is written.\n\n"
       "Exit codes: 0 ok; 1 bad input (one line on stderr naming FILE:LINE[:COLUMN]: missing columns, text\n"
       "where numbers must be, time going back, an all-zero speed column, a sample beyond the limits, fewer\n"
       "than two steps, no usable step, no finite fit); 2 usage (also one column in two roles, a number that\n"
       "is not finite, an unexpected argument). Outputs appear only when complete and never replace a file\n"
       "without --force.\n\n"
       "Examples (from the checkout folder, with ../shared beside it):\n"
       "  quadtune identify --log ../shared/data/motor-logs/SO_V5_TimeConstant_Test_2023-12-16_130840.csv \\\n"
       "                    --out id-so-v5\n"
       "  quadtune identify --log ../shared/data/motor-logs/LOG00258_motors_extract.csv --start 1.4 --end 2.1 \\\n"
       "                    --out id-log258 --json\n"
       "  quadtune identify --log ../shared/data/ulog/sample_px4_events.ulg     (refused: ESC telemetry at 4 Hz)\n"
       "The first is a Tyto thrust stand (recognised automatically; its rising steps have logging gaps and are\n"
       "left out); the second a Betaflight blackbox CSV (motor[i] and omegaUnfiltered[i] found by their names):\n"
       "--start/--end keep the four motor pulses of the throw (the last one decays into the first 0.2 s of the\n"
       "closed-loop flight) and leave out the rest of the flight.\n";
  return h.str();
}

int RunIdentify(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (std::find(args.begin(), args.end(), "--vehicle") != args.end()) return RunIdentifyVehicle(args, out, err);
  const std::optional<po::variables_map> parsed = ParseCommandLine(args, Options(), IdentifyHelp(), out);
  if (!parsed) return kExitOk;  // --help
  const po::variables_map& vm = *parsed;
  if (!vm.count("log")) throw UsageError("--log: expected the log file to fit, found none");
  const bool json = vm["json"].as<bool>();
  const bool force = vm["force"].as<bool>();
  std::ostream& text = json ? err : out;

  MotorLogRequest request;
  request.format = vm["format"].as<std::string>();
  if (vm.count("time")) request.time_column = vm["time"].as<std::string>();
  request.command_columns = SplitList(vm, "command");
  request.speed_columns = SplitList(vm, "speed");
  if (vm.count("time-unit")) request.time_unit = vm["time-unit"].as<std::string>();
  if (vm.count("command-unit")) request.command_unit = vm["command-unit"].as<std::string>();
  if (vm.count("speed-unit")) request.speed_unit = vm["speed-unit"].as<std::string>();
  request.poles = vm["poles"].as<int>();
  if (vm.count("motor")) request.motor = vm["motor"].as<int>();
  if (vm.count("start")) request.start_s = vm["start"].as<double>();
  if (vm.count("end")) request.end_s = vm["end"].as<double>();

  MotorIdentificationOptions options;
  options.steps.step_threshold = vm["step-threshold"].as<double>();
  options.delay_max_s = vm["max-delay"].as<double>();
  options.separate_fall = !vm["symmetric"].as<bool>();
  options.shared_throttle_map = vm["shared-map"].as<bool>();
  const std::string loss = vm["loss"].as<std::string>();
  if (loss == "huber") {
    options.loss = RobustLoss::kHuber;
  } else if (loss == "cauchy") {
    options.loss = RobustLoss::kCauchy;
  } else if (loss == "none") {
    options.loss = RobustLoss::kNone;
  } else {
    throw UsageError("--loss: expected huber|cauchy|none, found " + Quoted(loss));
  }
  try {
    options.Validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--step-threshold/--max-delay: ") + e.what());
  }
  if (vm["no-plots"].as<bool>() && !vm.count("out")) throw UsageError("--no-plots: expected --out beside it");

  // Outputs are reserved before any work (an existing file without --force fails now).
  std::optional<std::filesystem::path> folder;
  std::unique_ptr<OutputFile> yaml, report, csv, html;
  if (vm.count("out")) {
    folder = vm["out"].as<std::string>();
    RequireOutputFolder(*folder);
    yaml = std::make_unique<OutputFile>(*folder / "motor.yaml", force);
    report = std::make_unique<OutputFile>(*folder / "report.txt", force);
    csv = std::make_unique<OutputFile>(*folder / "fit.csv", force);
    html = std::make_unique<OutputFile>(*folder / "report.html", force);
  }

  const std::filesystem::path log_path = vm["log"].as<std::string>();
  const MotorLog log = ReadMotorLog(log_path, request);
  err << "identify: " << log_path.string() << ": " << log.format << ", " << log.rows << " rows, "
      << log.channels.size() << (log.channels.size() == 1 ? " motor" : " motors") << " (command as "
      << log.command_unit << ", speed in " << log.speed_unit << ")\n";
  for (const std::string& note : log.notes) err << "identify: note: " << note << "\n";

  const std::vector<MotorStep> steps = DetectMotorSteps(log.channels, options.steps);
  if (steps.size() < 2) {
    std::string columns;
    for (const std::string& c : log.command_columns) columns += (columns.empty() ? "" : ", ") + Quoted(c);
    throw MakeInputError(log_path, 0, "",
                         "at least two command steps (a change of >= " + Format("%g", options.steps.step_threshold) +
                             " of full throttle between two samples) in " + columns,
                         std::to_string(steps.size()) + StepsSummary(steps));
  }
  std::vector<std::unique_ptr<OutputFile>> plots;
  if (folder && !vm["no-plots"].as<bool>()) {
    for (std::size_t i = 0; i < steps.size(); ++i) {
      plots.push_back(std::make_unique<OutputFile>(*folder / Format("step_%02zu.png", i + 1), force));
    }
  }
  err << "identify: " << steps.size() << " steps found; fitting\n";
  MotorIdentificationSummary summary;
  try {
    summary = IdentifyMotor(log.channels, options);
  } catch (const std::invalid_argument& e) {
    throw InputError(log_path.string() + ": " + OneLine(e.what()));
  }
  const std::string table = summary.FullReport();
  text << table;
  if (!summary.usable()) {
    const bool any_usable = std::any_of(summary.steps.begin(), summary.steps.end(),
                                        [](const StepResult& r) { return r.step.quality.usable(); });
    throw InputError(log_path.string() +
                     (any_usable ? ": expected a joint fit of the usable steps, found none: "
                                 : ": expected at least one usable step, found none: ") +
                     summary.joint.message);
  }
  // The last guard before motor.yaml: a value that is not finite is never written.
  const MotorModel model = summary.Model();
  for (const auto& [key, value] : {std::pair("time_constant_s", model.time_constant_s),
                                   std::pair("time_constant_fall_s", model.time_constant_fall_s),
                                   std::pair("delay_s", model.delay_s),
                                   std::pair("throttle_slope_rad_s", model.throttle_slope_rad_s),
                                   std::pair("throttle_offset_rad_s", model.throttle_offset_rad_s)}) {
    if (!std::isfinite(value)) {
      throw InputError(log_path.string() + ": " + key + ": expected a finite value from the fit, found " +
                       ShortestText(value) + " (nothing written)");
    }
  }

  std::vector<std::string> written;
  if (folder) {
    const std::string yaml_text = Yaml(summary, log);
    yaml->stream() << yaml_text;
    report->stream() << "quadtune identify " << log_path.string() << "\n" << table;
    csv->stream() << FitCsv(summary);
    std::vector<HtmlFigure> figures;
    if (!plots.empty()) {
      Plot(summary, plots);
      // The same plots as SVG for report.html, drawn into scratch files that go with `svgs`.
      const TempFile scratch("quadtune-identify-svg");
      std::vector<std::unique_ptr<OutputFile>> svgs;
      for (std::size_t i = 0; i < plots.size(); ++i) {
        svgs.push_back(std::make_unique<OutputFile>(scratch.path().string() + Format("_%02zu.svg", i + 1), true));
      }
      Plot(summary, svgs);
      for (std::size_t i = 0; i < svgs.size(); ++i) {
        figures.push_back({Format("step %zu: ", i + 1) + plots[i]->path().filename().string(), DrawnText(*svgs[i])});
      }
    }
    HtmlPage page{.title = "quadtune identify: motor and ESC lag of " + log_path.filename().string(),
                  .command_line = TypedCommand("identify", args),
                  .summary = {},
                  .notes = {},
                  .tables = {},
                  .figures = {},
                  .texts = {},
                  .inputs = {{"log", log_path}}};
    page.summary = {{"log", log_path.string()},
                    {"format", log.format + ", " + std::to_string(log.rows) + " rows, " +
                                   std::to_string(log.channels.size()) + " motors"},
                    {"steps", std::to_string(summary.steps.size()) + " found"},
                    {"time constant", Format("%.2f ms", 1e3 * model.time_constant_s)},
                    {"delay", Format("%.2f ms", 1e3 * model.delay_s)}};
    page.notes = log.notes;
    page.texts = {{"the fit (report.txt)", table}, {"motor.yaml", yaml_text}};
    page.figures = std::move(figures);
    html->stream() << PageHtml(page);
    for (OutputFile* f : {yaml.get(), report.get(), csv.get(), html.get()}) {
      f->Commit();
      written.push_back(f->path().string());
    }
    for (const auto& p : plots) {
      p->Commit();
      written.push_back(p->path().string());
    }
    err << "identify: wrote " << (*folder / "motor.yaml").string() << ", report.txt, fit.csv, report.html";
    if (!plots.empty()) err << " and " << plots.size() << " plots step_01.png.." << Format("step_%02zu.png", plots.size());
    err << "\n";
  }
  if (json) Json(out, summary, log, written);
  return kExitOk;
}

}  // namespace quadtune::app
