// The parts of motor identification that need no Ceres: option checks, the t quantile, the reports
// and the airframe motor section.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/format.hpp"
#include "optimize/motor_identification.hpp"

namespace quadtune {
namespace {

// "39.2 ms [38.1, 40.3]" for a time; "-" when not fitted.
std::string Millis(const Estimate& e) {
  if (e.has_interval) return Format("%.1f [%.1f, %.1f]", 1e3 * e.value, 1e3 * e.lower_95, 1e3 * e.upper_95);
  return Format("%.1f [no interval]", 1e3 * e.value);
}

std::string FlagsText(unsigned flags) {
  std::string text;
  for (unsigned bit = 1; bit != 0 && bit <= (1u << 15); bit <<= 1) {
    if (!(flags & bit) || (bit & kExcludeMask)) continue;
    if (!text.empty()) text += ", ";
    text += StepFlagText(static_cast<StepFlag>(bit));
  }
  return text;
}

constexpr double kMinExcitationSigmas = 10.0;

bool Identified(const Estimate& e) { return e.has_interval && e.standard_error < 0.25 * std::fabs(e.value); }

StepSpread Spread(std::vector<double> v) {
  StepSpread s;
  s.steps = static_cast<int>(v.size());
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.max = v.back();
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  return s;
}

std::string SpreadText(const StepSpread& s) {
  if (s.steps == 0) return "";
  return Format("   (steps alone: %.1f .. %.1f ms, median %.1f, %d steps)", 1e3 * s.min, 1e3 * s.max, 1e3 * s.median,
                s.steps);
}

}  // namespace

void MotorIdentificationOptions::Validate() const {
  auto fail = [](const char* what) { throw std::invalid_argument(what); };
  steps.Validate();
  if (!(loss_scale_sigmas > 0.0)) fail("loss_scale_sigmas: expected a value > 0");
  if (!(time_constant_min_s > 0.0 && time_constant_max_s > time_constant_min_s)) {
    fail("time_constant_min_s/max_s: expected 0 < min < max");
  }
  if (!(delay_max_s > 0.0 && delay_max_s <= 1.0)) fail("delay_max_s: expected a value in (0, 1] s");
  if (grid_time_constants < 2 || grid_delays < 2) fail("grid sizes: expected at least 2 nodes");
  if (max_iterations < 1) fail("max_iterations: expected at least 1");
  if (!(function_tolerance > 0.0) || !(parameter_tolerance > 0.0)) fail("tolerances: expected values > 0");
}

double StudentT95(int dof) {
  static constexpr double kTable[] = {0.0,   12.706, 4.303, 3.182, 2.776, 2.571,
                                      2.447, 2.365,  2.306, 2.262, 2.228};
  if (dof < 1) return INFINITY;
  if (dof <= 10) return kTable[dof];
  // Cornish–Fisher expansion of the t quantile around the normal one (error < 1e-4 for dof > 10).
  const double z = 1.959963984540054, v = dof;
  const double z3 = z * z * z, z5 = z3 * z * z, z7 = z5 * z * z;
  return z + (z3 + z) / (4 * v) + (5 * z5 + 16 * z3 + 3 * z) / (96 * v * v) +
         (3 * z7 + 19 * z5 + 17 * z3 - 15 * z) / (384 * v * v * v);
}

StepSpread MotorIdentificationSummary::TimeConstantSpread(bool fall) const {
  std::vector<double> values;
  for (const StepResult& r : steps) {
    if (!r.used || !r.fit.fitted) continue;
    const Estimate* e = nullptr;
    if (r.fit.separate_fall) {
      e = fall ? &r.fit.time_constant_fall_s : &r.fit.time_constant_s;
    } else if (!joint.separate_fall || (fall ? r.fit.directions == "falling" : r.fit.directions == "rising")) {
      e = &r.fit.time_constant_s;
    }
    const bool rising = e == &r.fit.time_constant_s && (r.fit.separate_fall || r.fit.directions != "falling");
    const double excitation = rising ? r.fit.rise_excitation_sigmas : r.fit.fall_excitation_sigmas;
    if (e && Identified(*e) && !r.fit.time_constant_at_bound && excitation >= kMinExcitationSigmas) {
      values.push_back(e->value);
    }
  }
  return Spread(values);
}

StepSpread MotorIdentificationSummary::DelaySpread() const {
  std::vector<double> values;
  for (const StepResult& r : steps) {
    // A delay of one sample or less is as meaningful as a long one: no relative-precision test here.
    if (r.used && r.fit.fitted && r.fit.delay_s.has_interval && !r.fit.delay_at_bound) values.push_back(r.fit.delay_s.value);
  }
  return Spread(values);
}

MotorModel MotorIdentificationSummary::Model() const {
  MotorModel m;
  m.time_constant_s = joint.time_constant_s.value;
  m.time_constant_fall_s = joint.separate_fall ? joint.time_constant_fall_s.value : 0.0;
  m.delay_s = joint.delay_s.value;
  m.speed_min_rad_s = std::max(speed_min_rad_s, 0.0);
  m.speed_max_rad_s = speed_max_rad_s;
  m.throttle_slope_rad_s = map.slope_rad_s.value;
  m.throttle_offset_rad_s = map.offset_rad_s.value;
  if (joint.time_constant_s.has_interval) {
    m.time_constant_ci95_s = Interval{.lo = joint.time_constant_s.lower_95, .hi = joint.time_constant_s.upper_95};
  }
  if (joint.delay_s.has_interval) m.delay_ci95_s = Interval{.lo = joint.delay_s.lower_95, .hi = joint.delay_s.upper_95};
  return m;
}

std::string MotorIdentificationSummary::BriefReport() const {
  int used = 0;
  for (const StepResult& r : steps) used += r.used;
  std::string s = Format("motor identification: %d of %zu steps used", used, steps.size());
  if (!joint.fitted) return s + "; no joint fit: " + joint.message + "\n";
  s += " (" + joint.directions + " responses), " + std::to_string(joint.samples) + " samples, " +
       Format("%d iterations, %.1f ms\n", joint.iterations, 1e3 * total_time_s);
  const char* rise_name = joint.separate_fall ? "T_rise" : "T_m";
  s += Format("  %-8s %s ms", rise_name, Millis(joint.time_constant_s).c_str()) + SpreadText(TimeConstantSpread(false)) + "\n";
  if (joint.separate_fall) {
    s += Format("  %-8s %s ms", "T_fall", Millis(joint.time_constant_fall_s).c_str()) + SpreadText(TimeConstantSpread(true)) +
         "\n";
  }
  s += Format("  %-8s %s ms", "delay", Millis(joint.delay_s).c_str()) + SpreadText(DelaySpread()) +
       (joint.delay_at_bound ? "   (at its bound: interval not meaningful)" : "") + "\n";
  s += Format("  %-8s k = %.1f rad/s per unit throttle", "map", map.slope_rad_s.value);
  if (map.slope_rad_s.has_interval) s += Format(" [%.1f, %.1f]", map.slope_rad_s.lower_95, map.slope_rad_s.upper_95);
  s += Format(", p = %.1f rad/s", map.offset_rad_s.value);
  if (map.offset_rad_s.has_interval) s += Format(" [%.1f, %.1f]", map.offset_rad_s.lower_95, map.offset_rad_s.upper_95);
  if (map.points > 0) s += Format("; local maps depart up to %.0f rad/s from it", map.max_deviation_rad_s);
  s += "\n";
  s += Format("  fit      RMSE %.2f rad/s, R^2 %.5f, noise sigma %.2f rad/s, %d outliers; residual correlation %.2f "
              "(intervals x%.2f)\n",
              joint.rmse_rad_s, joint.r_squared, joint.noise_rad_s, joint.outliers, joint.residual_correlation,
              joint.interval_inflation);
  s += Format("  speeds   %.0f .. %.0f rad/s observed (0.5 .. 99.5 percentile)\n", speed_min_rad_s, speed_max_rad_s);
  return s;
}

std::string MotorIdentificationSummary::FullReport() const {
  std::string s =
      "  #  motor                 step t [s]  command    dir   n  rate[Hz] max dt[ms] SNR   T_m [ms] (95%)       "
      "T_fall [ms] (95%)    delay [ms] (95%)     k [rad/s]  RMSE   R^2      status\n";
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const StepResult& r = steps[i];
    const StepQuality& q = r.step.quality;
    std::string name = r.channel_name.substr(0, 21);
    name.resize(21, ' ');
    s += Format("%3zu  %s %10.3f  %.3f>%.3f %-5s %4d %7.1f %8.1f %6.0f ", i + 1, name.c_str(), r.step.step_times_s.front(),
                r.step.throttle_from, r.step.throttle_to,
                r.step.rises && r.step.falls ? "both" : r.step.rises ? "up" : "down", q.samples, q.sample_rate_hz,
                1e3 * q.max_interval_s, q.signal_to_noise);
    if (r.fit.fitted) {
      std::string fall = r.fit.separate_fall ? Millis(r.fit.time_constant_fall_s) : "-";
      s += Format("%-20s %-20s %-20s %8.1f %6.2f %.5f ", Millis(r.fit.time_constant_s).c_str(), fall.c_str(),
                  Millis(r.fit.delay_s).c_str(), r.fit.maps[0].slope_rad_s.value, r.fit.rmse_rad_s, r.fit.r_squared);
    } else {
      s += Format("%-20s %-20s %-20s %8s %6s %7s ", "-", "-", "-", "-", "-", "-");
    }
    s += r.used ? "used" : "EXCLUDED: " + (r.excluded_because.empty() ? r.fit.message : r.excluded_because);
    if (r.fit.fitted && r.fit.separate_fall) {
      if (r.fit.rise_excitation_sigmas < kMinExcitationSigmas) s += " (rise hardly excited: T_m not identified)";
      if (r.fit.fall_excitation_sigmas < kMinExcitationSigmas) s += " (fall hardly excited: T_fall not identified)";
    }
    if (r.fit.fitted && r.fit.time_constant_at_bound) s += " (a time constant at its search bound)";
    const std::string warnings = FlagsText(q.flags);
    if (!warnings.empty()) s += " (" + warnings + ")";
    s += "\n";
  }
  for (const std::string& note : notes) s += "note: " + note + "\n";
  return s + BriefReport();
}

}  // namespace quadtune
