// The whole vehicle's rotational and thrust model from a flight log (rotor speeds Ω_i, gyro ω, accelerometer),
// with 95 % intervals, and its check by replay. Ceres style: options in, summary out.
//
//   VehicleLog log = ...;                                   // SI units, body axes of the gyro
//   VehicleIdentificationOptions options;  options.start_s = 1.1;  options.end_s = 1.95;
//   VehicleIdentificationSummary s = IdentifyVehicle(log, options);
//   std::string text = s.FullReport();   VehicleModel m = s.Model();
//   ReplaySummary r = ReplayFit(m, other_log);               // NRMSE fit % of 50 ms predictions per axis
//
// The model, per body axis of the gyro (x, y, z; the estimates are in whatever axes the log uses; for FLU
// axes, docs/model.md §1.4–§1.5, G1 = (y_i c_T/J_x, −x_i c_T/J_y, −s_i c_Q/J_z), G2 = −s_i J_r/J_z):
//
//   ω̇_x = Σ_i G1_x,i Ω_i²                + k_x ω_y ω_z − (J_r/J_x) Ω_r ω_y [− D_x Σ_i Ω_i ω_x] + d_x
//   ω̇_y = Σ_i G1_y,i Ω_i²                + k_y ω_z ω_x + (J_r/J_y) Ω_r ω_x [− D_y Σ_i Ω_i ω_y] + d_y
//   ω̇_z = Σ_i G1_z,i Ω_i² + Σ_i G2_i Ω̇_i + k_z ω_x ω_y                    [− D_z Σ_i Ω_i ω_z] + d_z
//   f_z  = Σ_i (c_T/m)_i Ω_i² + (ω̇ × r + ω × (ω × r))_z + b        (accelerometer at r from the centre of mass)
//
// with k_x = (J_y − J_z)/J_x, k_y = (J_z − J_x)/J_y, k_z = (J_x − J_y)/J_z (the ω × Jω term in inertia ratios;
// by default the whole −J⁻¹(ω × Jω) of a tensor J/J_x with products of inertia, all six products of rates),
// Ω_r = Σ s_i Ω_i the net rotor speed (s_i = +1 counter-clockwise seen from +z, inferred from the yaw
// effectiveness unless given), d and b constant offsets, and Ω_i read at t + τ (the rotor-speed telemetry
// lags the gyro by τ, fitted). The logged gyro is y = PT1(ω) at gyro_lowpass_cutoff_hz.
//
// How (vehicle_identification.cpp explains why):
//   1. the same filters on both sides of each equation: the regressors go through the gyro's PT1 (so its lag,
//      1/(2π f_c) = 1.6 ms at 100 Hz, stays out of the effectiveness; the accelerometer gets it too), then
//      everything through one second-order Butterworth low-pass (derivative_cutoff_hz, 25 Hz); ω̇ and Ω̇ are
//      central differences of the low-passed signals and the other regressors get the matching 3-point mean;
//   2. what the window does not excite is left out and reported: a rotor whose speed hardly varies, a column
//      that is (nearly) a combination of the others; then linear least squares per axis over a grid of
//      telemetry delays τ;
//   3. Ceres on the filtered equations of all axes together (τ and the inertia ratios shared), each sample's
//      residual whitened by its axis' noise and robustified (Huber by default);
//   4. intervals: ceres::Covariance (the bread) in a sandwich with the filters' noise model, widened to a
//      Newey–West estimate where the residuals are more correlated than filtered noise; derived quantities
//      (k from the inertia ratios) by the delta method. On synthetic throws they cover the truth at ~93 %.
// Only the ratios above are determined: without a mass, a geometry or a known inertia the log cannot give
// J, c_T, c_Q, J_r or the arm lengths themselves (Summary::not_determined_by_any_log).
#pragma once

#include <array>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "optimize/motor_identification.hpp"  // Estimate, RobustLoss, StudentT95

namespace quadtune {

/// How uniform a VehicleLog's sampling must be: every interval within this share of the median interval.
inline constexpr double kVehicleLogIntervalTolerance = 0.1;

/// A flight log in SI units. All vectors have one entry per sample (specific_force_B_m_s2 may be empty:
/// no thrust axis). Uniform sampling is required (jitter up to kVehicleLogIntervalTolerance, 10 %, of the
/// median interval).
struct VehicleLog {
  std::vector<double> time_s;
  std::vector<Eigen::Vector3d> gyro_B_rad_s;           ///< body rates as logged (after the on-board PT1)
  std::vector<Eigen::Vector3d> specific_force_B_m_s2;  ///< accelerometer (reads +g on z standing level, z up)
  std::vector<Eigen::Vector4d> rotor_speed_rad_s;      ///< Ω_i, rotor order of the log
  double gyro_lowpass_cutoff_hz = 0.0;                 ///< the PT1 the logged gyro went through; 0 = none
};

/// The four equations: three body axes of the gyro and the thrust axis (accelerometer z).
enum class VehicleAxis { kRoll = 0, kPitch = 1, kYaw = 2, kThrust = 3 };
const char* VehicleAxisName(VehicleAxis axis);

struct VehicleIdentificationOptions {
  double start_s = -std::numeric_limits<double>::infinity();  ///< window of log time used (inclusive)
  double end_s = std::numeric_limits<double>::infinity();
  std::array<bool, 4> axes = {true, true, true, true};  ///< roll, pitch, yaw, thrust (indexed by VehicleAxis)
  bool fit_gyroscopic = true;          ///< k_a ω_b ω_c (ω × Jω in inertia ratios)
  /// k from the two ratios J_y/J_x, J_z/J_x (what a rigid body's k are: k_x + k_y + k_z + k_x k_y k_z = 0);
  /// false: three free k. A window that tumbles about one axis only determines the ratios poorly either way.
  bool rigid_body_gyroscopic = true;
  /// With rigid_body_gyroscopic: the inertia tensor's off-diagonal elements (over J_x) too, for gyro axes that
  /// are not the principal axes (a tilted board, a battery off the axis): ω × Jω then has all six products.
  bool fit_inertia_products = true;
  bool fit_rotor_gyroscopic = true;    ///< ∓(J_r/J_x,y) Ω_r ω (needs the spin directions)
  bool fit_rotor_acceleration = true;  ///< G2_i Ω̇_i on yaw
  /// −D_a (Σ_i Ω_i) ω_a per body axis: the rotors' damping of a body rate (a rotor moving through the air at
  /// ω × r_i changes its thrust and drag in proportion to Ω_i).
  bool fit_rotor_damping = false;
  bool fit_offsets = true;             ///< constant d_a per body axis and b on thrust
  bool fit_imu_position = true;        ///< thrust axis: the accelerometer's offset r from the centre of mass
  bool shared_thrust = false;          ///< one c_T/m for all rotors instead of one per rotor
  bool fit_rotor_delay = true;         ///< τ: rotor telemetry behind the gyro (else τ = 0)
  double rotor_delay_max_s = 0.010;    ///< search range and bounds of τ: [−max, +max]
  /// Spin of each rotor (+1 counter-clockwise seen from +z of the gyro axes, −1 clockwise) for Ω_r; 0 = infer
  /// from the signs of the yaw effectiveness (a rotor's drag pushes the body against its spin).
  std::array<int, 4> spin_directions = {0, 0, 0, 0};
  double derivative_cutoff_hz = 25.0;  ///< second-order Butterworth low-pass before the central differences
  RobustLoss loss = RobustLoss::kHuber;
  double loss_scale_sigmas = 3.0;      ///< where the loss leaves the quadratic, in noise σ
  /// A regressor whose part independent of the others is below this share of its size (after the filters)
  /// is not excited by the window: its parameter is left out and reported as not determined.
  double min_independent_excitation = 0.01;
  /// A rotor whose (filtered) speed varies over the window by less than this share of its mean speed is not
  /// excited: none of its parameters (G1, G2, c_T/m) is determined (its Ω̇ would be telemetry noise).
  double min_rotor_speed_variation = 0.05;
  /// Intervals from the sandwich for correlated residuals (noise model, Newey–West); false: white residuals.
  bool correct_for_correlation = true;
  double correlated_pair_threshold = 0.9;  ///< |ρ| above which a pair of estimates is reported as correlated
  int max_iterations = 50;

  /// Throws std::invalid_argument naming the option when a value is out of range.
  void Validate() const;
};

/// One identified parameter. `determined` is false when the window does not determine it; it then has no
/// interval (estimate.has_interval = false, value 0) and `why_not` says why.
struct VehicleParameter {
  std::string name;  ///< e.g. "G1 roll, rotor 0"
  std::string unit;
  Estimate estimate;
  bool determined = false;
  std::string why_not;
};

/// What one equation's data are worth.
struct VehicleAxisFit {
  bool fitted = false;
  std::string message;           ///< why not fitted, or the solver's termination
  int samples = 0;
  int parameters = 0;            ///< determined parameters of this axis (τ not counted)
  /// Condition number of the regressor (columns scaled to unit norm) of the determined parameters, and of all
  /// the parameters the options asked for (infinite when some column is a combination of the others).
  double condition_number = 0.0, condition_number_all = 0.0;
  double signal_rms = 0.0;       ///< RMS of the left side about its mean (rad/s², or m/s² for thrust)
  double rmse = 0.0;             ///< RMS residual of the filtered equation, same unit
  double r_squared = 0.0;
  double noise = 0.0;            ///< robust σ of the residuals (1.4826 · median |r|)
  int outliers = 0;              ///< samples beyond loss_scale_sigmas
  double residual_correlation = 0.0;  ///< lag-one correlation of the residuals
  double interval_inflation = 1.0;    ///< median over the axis' parameters of sandwich SE / white-noise SE
  /// RMS of the gyroscopic term k_a ω_b ω_c (and of the rotor term) over the window, same unit as signal_rms:
  /// with rmse it says whether the term matters on this log.
  double gyroscopic_rms = 0.0, rotor_gyroscopic_rms = 0.0;
};

struct CorrelatedPair {
  std::string first, second;
  double correlation = 0.0;
};

/// The identified model in plain numbers (undetermined parameters are 0), for replay and simulation.
struct VehicleModel {
  /// G1: angular acceleration per Ω_i², rows roll/pitch/yaw [rad/s² per (rad/s)²].
  Eigen::Matrix<double, 3, 4> effectiveness_rad_s2_per_rad2_s2 = Eigen::Matrix<double, 3, 4>::Zero();
  /// G2: yaw angular acceleration per dΩ_i/dt [rad/s² per rad/s²] (= −s_i J_r/J_z).
  Eigen::Vector4d yaw_rotor_acceleration = Eigen::Vector4d::Zero();
  Eigen::Vector4d specific_thrust_m_s2_per_rad2_s2 = Eigen::Vector4d::Zero();  ///< (c_T/m)_i
  /// −J⁻¹(ω × Jω) = gyroscopic · (p², q², r², q r, r p, p q); diagonal inertia: only k_x, k_y, k_z at (0, 3),
  /// (1, 4), (2, 5).
  Eigen::Matrix<double, 3, 6> gyroscopic = Eigen::Matrix<double, 3, 6>::Zero();
  double rotor_inertia_ratio_x = 0.0, rotor_inertia_ratio_y = 0.0;     ///< J_r/J_x, J_r/J_y
  Eigen::Vector3d rotor_damping = Eigen::Vector3d::Zero();             ///< D: ω̇_a −= D_a (Σ Ω_i) ω_a
  std::array<int, 4> spin_directions = {0, 0, 0, 0};                   ///< s_i for Ω_r (0: term unused)
  Eigen::Vector3d offset_rad_s2 = Eigen::Vector3d::Zero();             ///< d
  double specific_force_offset_m_s2 = 0.0;                             ///< b
  Eigen::Vector3d imu_position_B_m = Eigen::Vector3d::Zero();          ///< r
  double rotor_delay_s = 0.0;                                          ///< τ

  /// ω̇ [rad/s²] at body rates ω, rotor speeds Ω and rotor accelerations Ω̇ (already at t + τ).
  [[nodiscard]] Eigen::Vector3d AngularAcceleration(const Eigen::Vector3d& rate_rad_s, const Eigen::Vector4d& speed_rad_s,
                                                    const Eigen::Vector4d& speed_rate_rad_s2) const;
};

struct VehicleIdentificationSummary {
  /// [axis roll/pitch/yaw][rotor]: G1 [rad/s² per (rad/s)²].
  std::array<std::array<VehicleParameter, 4>, 3> effectiveness;
  std::array<VehicleParameter, 4> yaw_rotor_acceleration;  ///< G2 [rad/s² per rad/s²]
  /// (c_T/m)_i [m/s² per (rad/s)²]; with shared_thrust all four are the one shared estimate.
  std::array<VehicleParameter, 4> specific_thrust;
  std::array<VehicleParameter, 3> gyroscopic_inertia_ratio;  ///< k_x, k_y, k_z (derived when rigid)
  std::array<VehicleParameter, 2> rotor_inertia_ratio;       ///< J_r/J_x, J_r/J_y
  std::array<VehicleParameter, 3> rotor_damping;             ///< D_x, D_y, D_z [rad/s^2 per (rad/s)^2]
  std::array<VehicleParameter, 3> offset_rad_s2;             ///< d_x, d_y, d_z
  VehicleParameter specific_force_offset_m_s2;               ///< b
  std::array<VehicleParameter, 3> imu_position_B_m;          ///< r
  VehicleParameter rotor_delay_s;                            ///< τ
  std::array<int, 4> spin_directions = {0, 0, 0, 0};         ///< used for Ω_r (given or inferred; 0 = unknown)
  /// Each rotor's excitation: the range of its filtered speed over the window [rad/s], and its mean.
  std::array<double, 4> rotor_speed_range_rad_s = {0, 0, 0, 0}, rotor_speed_mean_rad_s = {0, 0, 0, 0};
  /// J_y/J_x, J_z/J_x (fitted with rigid_body_gyroscopic, else derived from k_x, k_y) and the tensor's
  /// off-diagonal elements J_xy/J_x, J_xz/J_x, J_yz/J_x (fit_inertia_products).
  std::array<VehicleParameter, 5> inertia_ratio;
  Eigen::Matrix<double, 3, 6> gyroscopic_coefficients = Eigen::Matrix<double, 3, 6>::Zero();  ///< for Model()
  /// k_x + k_y + k_z + k_x k_y k_z of the three k (0 for any rigid body; 0 by construction when rigid).
  double gyroscopic_closure = 0.0;

  std::array<VehicleAxisFit, 4> axes;  ///< indexed by VehicleAxis
  std::vector<CorrelatedPair> correlated;
  std::vector<std::string> not_determined_by_any_log;  ///< what no log of these signals can give, and why
  std::vector<std::string> notes;  ///< what was decided and why
  double gyro_lowpass_delay_s = 0.0;  ///< 1/(2π f_c) of the gyro PT1 (applied to the regressors)
  double sample_interval_s = 0.0;
  double window_start_s = 0.0, window_end_s = 0.0;  ///< the samples used (after the filters' settling)
  int iterations = 0;
  double total_time_s = 0.0;

  [[nodiscard]] bool usable() const;
  /// Every parameter, in a fixed order (effectiveness, G2, thrust, k, inertia ratios, J_r ratios, offsets, r, τ).
  [[nodiscard]] std::vector<const VehicleParameter*> Parameters() const;
  [[nodiscard]] std::string BriefReport() const;
  [[nodiscard]] std::string FullReport() const;
  [[nodiscard]] VehicleModel Model() const;
};

/// Identifies the vehicle from `log`. Throws std::invalid_argument for invalid options or logs (sizes,
/// non-finite values, non-uniform sampling, too few samples in the window).
VehicleIdentificationSummary IdentifyVehicle(const VehicleLog& log, const VehicleIdentificationOptions& options = {});

struct ReplayOptions {
  double start_s = -std::numeric_limits<double>::infinity();  ///< window of log time replayed
  double end_s = std::numeric_limits<double>::infinity();
  double horizon_s = 0.05;  ///< each prediction starts from the logged gyro and runs this long open loop
};

/// Replay of a model against a log: the model driven by the logged rotor speeds predicts the body rates over
/// consecutive horizons, each re-started from the logged gyro (the true rate taken as y + ẏ/(2π f_c), the PT1
/// state as y), the prediction passed through the log's PT1 and compared with the logged gyro.
struct ReplaySummary {
  int horizons = 0, samples = 0;
  /// NRMSE fit per axis, 100·(1 − ‖y − ŷ‖/‖y − mean y‖) over all predicted samples [%].
  std::array<double, 3> fit_percent = {0.0, 0.0, 0.0};
  /// The same for "the rate holds" (ŷ = y at the horizon's start): what the model has to beat.
  std::array<double, 3> hold_fit_percent = {0.0, 0.0, 0.0};
  std::array<double, 3> rmse_rad_s = {0.0, 0.0, 0.0};
  std::vector<double> time_s;                   ///< predicted samples
  std::vector<Eigen::Vector3d> predicted_rad_s, logged_rad_s;
  [[nodiscard]] std::string BriefReport() const;
};

/// Throws std::invalid_argument when the log is invalid or the window holds no full horizon.
ReplaySummary ReplayFit(const VehicleModel& model, const VehicleLog& log, const ReplayOptions& options = {});

}  // namespace quadtune
