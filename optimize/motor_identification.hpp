// Motor/ESC identification from logged command steps (Ceres): the time constant T_m (optionally
// separate rise and fall constants), the pure delay τ and the throttle map Ω = k·Γ + p of the
// simulator's motor model (core/airframe.hpp MotorModel, core/plant.hpp), with standard errors and
// 95 % intervals from ceres::Covariance.
//
//   MotorIdentificationOptions options;            // defaults suit thrust-stand and blackbox logs
//   MotorIdentificationSummary s = IdentifyMotor(channels, options);
//   std::cout << s.BriefReport();  MotorModel m = s.Model();
//
// How (motor_identification.cpp explains why):
//   1. steps are found and cut out (motor_steps.hpp); steps with a logging gap over the response, a
//      disarmed or stopped motor, or no visible response are flagged and left out of every fit;
//   2. each usable step: a coarse grid over (T_m, τ), solving the levels (Ω0, k, p) by linear least
//      squares at every node (the response is linear in them), then Ceres from the best node;
//   3. the joint fit: T_rise, T_fall, τ shared by all usable steps, each step its own local throttle
//      map (k_i, p_i) and start speed (a map shared by all steps on request), residuals whitened by
//      each step's noise and robustified per sample (Huber by default);
//   4. the airframe's global map: a line through the local maps over each step's command range.
// Units are SI throughout: seconds, rad/s, throttle Γ in [0, 1].
#pragma once

#include <string>
#include <vector>

#include "core/airframe.hpp"
#include "optimize/motor_residuals.hpp"
#include "optimize/motor_steps.hpp"

namespace quadtune {

struct MotorIdentificationOptions {
  MotorStepOptions steps;
  bool separate_fall = true;         ///< fit T_fall apart from T_rise when both directions are usable
  bool shared_throttle_map = false;  ///< one (k, p) for every step instead of a local map per step
  RobustLoss loss = RobustLoss::kHuber;
  double loss_scale_sigmas = 3.0;    ///< where the loss leaves the quadratic, in noise σ
  double time_constant_min_s = 0.002;  ///< grid and lower bound of T_m [s]
  double time_constant_max_s = 0.5;    ///< grid and upper bound of T_m [s]
  double delay_max_s = 0.1;            ///< grid and upper bound of τ [s] (lower bound 0)
  int grid_time_constants = 16;        ///< log-spaced grid nodes over T_m
  int grid_delays = 26;                ///< evenly spaced grid nodes over τ
  int max_iterations = 100;
  double function_tolerance = 1e-10;
  double parameter_tolerance = 1e-10;
  bool fit_each_step = true;           ///< per-step fits besides the joint one
  /// Widen standard errors by √((1+ρ)/(1−ρ)) for the lag-one correlation ρ > 0 of the residuals
  /// (unmodelled dynamics make real residuals correlated; white-noise intervals would be too narrow).
  bool correct_for_correlation = true;

  /// Throws std::invalid_argument naming the option when a value is out of range (steps' options too).
  void Validate() const;
};

/// A fitted value with its standard error and 95 % interval (Student t over the residual degrees of
/// freedom). `has_interval` is false when the covariance could not be computed.
struct Estimate {
  double value = 0.0;
  double standard_error = 0.0;
  double lower_95 = 0.0, upper_95 = 0.0;
  bool has_interval = false;
};

/// The throttle map of one step (or of all, when shared) and where it was seen.
struct LocalThrottleMap {
  Estimate initial_speed_rad_s;  ///< Ω at the first sample
  Estimate slope_rad_s;          ///< k [rad/s per unit Γ]
  Estimate offset_rad_s;         ///< p [rad/s]
  double throttle_min = 0.0, throttle_max = 0.0;  ///< command range of the step's samples
};

struct MotorFit {
  bool fitted = false;
  std::string message;           ///< the solver's termination, or why there is no fit
  /// Which response directions the time constants come from: "rising", "falling" or "both".
  std::string directions;
  bool separate_fall = false;    ///< time_constant_fall_s is fitted (else time_constant_s is for both)
  Estimate time_constant_s;      ///< T_rise, or the single T_m [s]
  Estimate time_constant_fall_s; ///< T_fall [s], when separate_fall
  Estimate delay_s;              ///< τ [s]
  bool delay_at_bound = false;   ///< τ ended on 0 or delay_max_s: its interval is not meaningful
  bool time_constant_at_bound = false;  ///< T_rise or T_fall ended on its search bound (not identified)
  /// How far the fitted command target gets above (rise) and below (fall) the speed, in noise σ: a
  /// direction the data hardly excite (< 10 σ) does not identify its time constant.
  double rise_excitation_sigmas = 0.0, fall_excitation_sigmas = 0.0;
  std::vector<LocalThrottleMap> maps;  ///< one per step in the fit (one in all when shared)
  int steps = 0;
  int samples = 0;
  int parameters = 0;
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  double rmse_rad_s = 0.0;       ///< √(mean squared residual), unweighted
  double r_squared = 0.0;        ///< 1 − SSE / Σ (each step's squared deviation from its mean)
  double noise_rad_s = 0.0;      ///< robust σ of the residuals (1.4826 · median |r|)
  int outliers = 0;              ///< samples beyond loss_scale_sigmas (down-weighted by the loss)
  double residual_correlation = 0.0;  ///< lag-one correlation of consecutive residuals
  double interval_inflation = 1.0;    ///< factor applied to the standard errors
  double grid_time_constant_s = 0.0, grid_delay_s = 0.0;  ///< the starting point from the grid
  double solve_time_s = 0.0;
};

/// One step: where it is, its data quality, its own fit, and what the plots need.
struct StepResult {
  MotorStep step;
  std::string channel_name;
  bool used = false;             ///< in the joint fit
  std::string excluded_because;  ///< empty when used
  MotorFit fit;                  ///< the step's own fit (fitted = false when excluded)
  std::vector<double> time_s, throttle, measured_rad_s;  ///< the step's samples (absolute time)
  std::vector<double> fitted_rad_s;  ///< the step's own fit at those samples (empty when none)
  /// The joint model at those samples: for used steps the joint fit itself; for excluded steps T_m and
  /// τ of the joint fit with levels solved by linear least squares (a prediction, not a fit; empty for
  /// disarmed or stopped motors, where the model does not apply).
  std::vector<double> joint_rad_s;
  /// For a step left out for a gap over its response: how much of the speed change is done at the
  /// first sample after the gap, measured and in the joint model's prediction (0 = none, 1 = all).
  bool gap_checked = false;
  double done_after_gap_measured = 0.0, done_after_gap_model = 0.0;
};

/// The global throttle map Ω = k·Γ + p for the airframe.
struct GlobalThrottleMap {
  Estimate slope_rad_s;   ///< k [rad/s per unit Γ]
  Estimate offset_rad_s;  ///< p [rad/s]
  int points = 0;         ///< points in the line fit (two per step), or 0 when taken from a shared map
  double max_deviation_rad_s = 0.0;  ///< how far the steps' local maps depart from the line
};

/// The spread of per-step estimates (see MotorIdentificationSummary::StepSpread).
struct StepSpread {
  double min = 0.0, median = 0.0, max = 0.0;
  int steps = 0;  ///< estimates in it (0: none)
};

struct MotorIdentificationSummary {
  std::vector<StepResult> steps;
  MotorFit joint;
  GlobalThrottleMap map;
  double speed_min_rad_s = 0.0, speed_max_rad_s = 0.0;  ///< 0.5th and 99.5th percentile of all speeds
  std::vector<std::string> notes;  ///< what was decided and why (excluded steps, directions)
  double total_time_s = 0.0;

  [[nodiscard]] bool usable() const { return joint.fitted; }
  /// Spread of the used steps' own estimates of T_rise (or the single T_m) or T_fall (`fall`): only
  /// estimates that the step identifies (an interval, standard error under a quarter of the value)
  /// and, with separate constants, only steps showing that direction. DelaySpread: every used step's
  /// delay with an interval, off the search bounds.
  [[nodiscard]] StepSpread TimeConstantSpread(bool fall) const;
  [[nodiscard]] StepSpread DelaySpread() const;
  /// One paragraph: the joint figures with intervals and the step counts.
  [[nodiscard]] std::string BriefReport() const;
  /// The per-step table (quality, fit, intervals) and the notes, then the brief report.
  [[nodiscard]] std::string FullReport() const;
  /// The motor section for an airframe (T_m, T_fall when separate, τ, speed range, k, p, and the 95 %
  /// intervals of T_m and τ).
  [[nodiscard]] MotorModel Model() const;
};

/// Identifies the motor from `channels` (one per motor; all motors share one model). Throws
/// std::invalid_argument for invalid options or channels and when fewer than two steps are found.
/// A log whose steps are all excluded gives a summary with joint.fitted = false and the reasons.
MotorIdentificationSummary IdentifyMotor(const std::vector<MotorChannel>& channels,
                                         const MotorIdentificationOptions& options = {});

/// The two-sided 95 % quantile of Student's t with `dof` degrees of freedom (1.96 for large dof).
double StudentT95(int dof);

}  // namespace quadtune
