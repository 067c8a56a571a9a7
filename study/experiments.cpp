#include "study/experiments.hpp"

#include <algorithm>
#include <functional>
#include <stdexcept>

#include "core/parallel.hpp"

namespace quadtune {
namespace {

// Keeps every `stride`-th sample for the plots (100 Hz is plenty for responses of a few Hz).
class SeriesRecorder {
 public:
  SeriesRecorder(PositionSeries& series, double physics_rate_hz)
      : series_(series), stride_(std::max(1L, std::lround(physics_rate_hz / 100.0))) {}
  void operator()(const Sample& s) {
    if (count_++ % stride_ != 0) return;
    series_.time_s.push_back(s.time_s);
    for (int i = 0; i < 3; ++i) {
      series_.position_W_m[i].push_back(s.state.position_W_m[i]);
      series_.setpoint_W_m[i].push_back(s.setpoint.position_W_m[i]);
    }
  }

 private:
  PositionSeries& series_;
  long stride_;
  long count_ = 0;
};

// The distance to the target from the first time the vehicle comes within the arrival radius to the
// end of the flight: overshoots and excursions after reaching the target count (the paper's PID
// "had a significant overshoot after reaching the target point" and fluctuates 0.6-1 m).
class BandMeter {
 public:
  explicit BandMeter(double radius_m) : radius_m_(radius_m) {}
  void Add(const Sample& s) {
    const Eigen::Vector3d e = s.state.position_W_m - s.setpoint.position_W_m;
    const double d = e.norm();
    if (count_ == 0) {
      if (!(d < radius_m_)) return;
      band_.first_arrival_s = s.time_s;
      band_.min_m = band_.max_m = d;
      for (double& m : band_.max_axis_error_m) m = 0.0;
    }
    band_.min_m = std::min(band_.min_m, d);
    band_.max_m = std::max(band_.max_m, d);
    for (int i = 0; i < 3; ++i) band_.max_axis_error_m[i] = std::max(band_.max_axis_error_m[i], std::abs(e[i]));
    sum_ += d;
    ++count_;
  }
  [[nodiscard]] ArrivalBand Result() const {
    ArrivalBand b = band_;
    if (count_ > 0) b.mean_m = sum_ / static_cast<double>(count_);
    return b;
  }

 private:
  double radius_m_;
  ArrivalBand band_;
  double sum_ = 0.0;
  long count_ = 0;
};

ExperimentRun Fly(const Airframe& airframe, const ControllerParams& params, const Scenario& scenario,
                  const SimulationOptions& options, BandMeter* band = nullptr) {
  ExperimentRun run;
  run.scenario = scenario;
  SeriesRecorder record(run.series, options.physics_rate_hz);
  run.figures = RunScenario(airframe, params, scenario, options, [&](const Sample& s) {
    record(s);
    if (band) band->Add(s);
  });
  return run;
}

}  // namespace

MarginOptions CompareMarginOptions(const CompareSettings& settings) {
  MarginOptions o;
  o.physics_rate_hz = settings.simulation.physics_rate_hz;
  if (settings.quick) {
    o.rate.points = 8;
    o.position.points = 8;
    o.position.min_rad_s = 0.2;
    o.refine_passes = 1;
    o.min_settle_s = 5.0;
  }
  return o;
}

AeroModel WindCalibration::CalibratedAero() const {
  AeroModel a = base_aero;
  if (scales_linear) {
    a.linear_drag_xy_1_s *= drag_scale;
    a.linear_drag_z_1_s *= drag_scale;
  } else {
    a.quadratic_drag_N_per_m2_s2 *= drag_scale;
  }
  return a;
}

AeroModel DefaultWindDrag() {
  AeroModel a = *PaperWindHoverScenario().drag_if_none;
  a.linear_drag_xy_1_s = 0.1;
  a.linear_drag_z_1_s = 0.05;
  return a;
}

Airframe WindAirframe(const Airframe& airframe, double motor_time_constant_s, const AeroModel& aero) {
  Airframe a = airframe;
  if (a.motor.time_constant_s == 0.0) a.motor.time_constant_s = motor_time_constant_s;
  a.aero = aero;
  return a;
}

Scenario CompareHoverScenario(const CompareSettings& settings, double duration_s) {
  Scenario s = PaperWindHoverScenario();
  s.duration_s = duration_s;
  s.environment.sensors.position_noise_m = settings.position_noise_m;
  return s;
}

Scenario CompareWaypointScenario(const CompareSettings& settings) {
  Scenario s = PaperWaypointScenario();
  s.environment.sensors.position_noise_m = settings.position_noise_m;
  return s;
}

WindCalibration CalibrateWind(const Airframe& airframe, const ControllerParams& cascade,
                              const CompareSettings& settings) {
  WindCalibration c;
  c.target_m = settings.calibration_target_m;
  c.position_noise_m = settings.position_noise_m;
  const Scenario level1 = CompareHoverScenario(settings, 40.0);  // level 1 is 0-40 s
  c.base_from_airframe = airframe.aero.HasDrag();
  c.base_aero = c.base_from_airframe ? airframe.aero : DefaultWindDrag();
  c.scales_linear = c.base_aero.linear_drag_xy_1_s != 0.0 || c.base_aero.linear_drag_z_1_s != 0.0;
  c.motor_time_constant_s = WindAirframe(airframe, settings.wind_motor_time_constant_s, c.base_aero).motor.time_constant_s;
  auto evaluate = [&](double scale) {
    c.drag_scale = scale;
    const Airframe flown = WindAirframe(airframe, settings.wind_motor_time_constant_s, c.CalibratedAero());
    const ScenarioFigures f = RunScenario(flown, cascade, level1, settings.simulation);
    CalibrationPoint p{.drag_scale = scale, .diverged = f.result.diverged()};
    for (int i = 0; i < 3; ++i) p.max_error_m[i] = f.hover->front().max_error_m[i];
    c.trace.push_back(p);
    return p;
  };
  // x error ≈ proportional to s (force ∝ s), so the search runs in log s against log error, keeping a
  // bracket [lo, hi] with error(lo) < target < error(hi) (a diverged run counts as above).
  const double target = c.target_m, min_scale = 1e-3, max_scale = 1e4;
  int lo = -1, hi = -1;  // indices into the trace
  double scale = 1.0;
  for (int k = 0; k < 40; ++k) {
    const CalibrationPoint p = evaluate(scale);
    const double e = p.max_error_m[0];
    if (!p.diverged && std::abs(e - target) <= 0.005 * target) {
      c.converged = true;
      break;
    }
    const bool above = p.diverged || !(e <= target);
    (above ? hi : lo) = static_cast<int>(c.trace.size()) - 1;
    if (lo >= 0 && hi >= 0) {
      const CalibrationPoint& l = c.trace[lo];
      const CalibrationPoint& h = c.trace[hi];
      const double log_lo = std::log(l.drag_scale), log_hi = std::log(h.drag_scale);
      double next = 0.5 * (log_lo + log_hi);
      if (!h.diverged && l.max_error_m[0] > 0.0 && h.max_error_m[0] > l.max_error_m[0]) {
        const double f_lo = std::log(l.max_error_m[0]), f_hi = std::log(h.max_error_m[0]);
        next = log_lo + (std::log(target) - f_lo) * (log_hi - log_lo) / (f_hi - f_lo);
        next = std::clamp(next, log_lo + 0.1 * (log_hi - log_lo), log_lo + 0.9 * (log_hi - log_lo));
      }
      scale = std::exp(next);
    } else if (lo >= 0) {
      scale = c.trace[lo].drag_scale * std::clamp(e > 0.0 ? target / e : 100.0, 1.5, 100.0);
    } else {
      const CalibrationPoint& h = c.trace[hi];
      scale = h.diverged ? h.drag_scale / 4.0 : h.drag_scale * std::clamp(target / e, 0.01, 1.0 / 1.5);
    }
    if (scale < min_scale || scale > max_scale) break;
  }
  // The point closest to the target (the converged one when the search converged).
  const CalibrationPoint* best = nullptr;
  for (const CalibrationPoint& p : c.trace) {
    if (p.diverged) continue;
    if (!best || std::abs(p.max_error_m[0] - target) < std::abs(best->max_error_m[0] - target)) best = &p;
  }
  if (!best) throw std::invalid_argument("wind calibration: the cascade PID diverged at every drag scale tried");
  c.drag_scale = best->drag_scale;
  for (int i = 0; i < 3; ++i) c.achieved_m[i] = best->max_error_m[i];
  return c;
}

std::vector<ControllerResults> RunComparison(const Airframe& airframe, const std::vector<ControllerEntry>& controllers,
                                             const WindCalibration& calibration, const CompareSettings& settings) {
  std::vector<ControllerResults> results(controllers.size());
  const Airframe windy = WindAirframe(airframe, settings.wind_motor_time_constant_s, calibration.CalibratedAero());
  const MarginOptions margin_options = CompareMarginOptions(settings);
  std::vector<std::function<void()>> tasks;
  // The margins take most of the time: they go first, so that the threads share the work evenly.
  for (std::size_t i = 0; i < controllers.size(); ++i) {
    tasks.emplace_back([&, i] { results[i].margins = MeasureAllMargins(airframe, controllers[i].params, margin_options); });
  }
  for (std::size_t i = 0; i < controllers.size(); ++i) {
    tasks.emplace_back([&, i] {
      ControllerResults& r = results[i];
      const ControllerParams& p = controllers[i].params;
      r.step = Fly(airframe, p, PaperStepScenario(), settings.simulation);
      r.sine = Fly(airframe, p, PaperSineScenario(), settings.simulation);
      r.hover = Fly(windy, p, CompareHoverScenario(settings), settings.simulation);
      const Scenario waypoint = CompareWaypointScenario(settings);
      BandMeter band(waypoint.arrival_radius_m);
      r.waypoint = Fly(windy, p, waypoint, settings.simulation, &band);
      r.band = band.Result();
      r.steps = InnerLoopSteps(airframe, p, settings.simulation.physics_rate_hz);
    });
  }
  RunTasks(tasks, settings.threads);
  for (std::size_t i = 0; i < controllers.size(); ++i) results[i].controller = controllers[i];
  return results;
}

}  // namespace quadtune
