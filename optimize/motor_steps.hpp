// Motor logs for identification: one motor's samples in SI units, command steps found in them, the
// stretch of log fitted for each step and a data-quality report per step (samples, sample rate,
// logging gaps, excitation, saturation). No Ceres here; the fit is in motor_identification.hpp.
#pragma once

#include <string>
#include <vector>

#include "optimize/motor_residuals.hpp"

namespace quadtune {

/// The physical limits of one motor sample. A rotor speed beyond ±kMaxRotorSpeedRadS (about 955 000 rpm,
/// ten times the fastest hobby motors) or a throttle outside [kMinThrottle, kMaxThrottle] (PWM 0..3000 µs,
/// DShot up to 4046) is a logging glitch, not a measurement: one such sample ruins a least-squares fit.
inline constexpr double kMaxRotorSpeedRadS = 1e5;
inline constexpr double kMinThrottle = -1.0;
inline constexpr double kMaxThrottle = 2.0;

/// One motor's log. Throttle Γ is the ESC's command scaled to [0, 1] (the front end maps PWM µs, DShot
/// values or normalised commands onto it); speeds are mechanical rotor speeds [rad/s].
struct MotorChannel {
  std::string name;                 ///< for reports, e.g. the speed column's header
  std::vector<double> time_s;       ///< non-decreasing [s]; uneven sampling is expected
  std::vector<double> throttle;     ///< Γ [1]
  std::vector<double> speed_rad_s;  ///< Ω [rad/s]
  /// false where the command does not drive the motor at all (DShot 0 = disarmed); empty = always driven.
  std::vector<bool> driven;

  /// Throws std::invalid_argument (naming the channel) unless the vectors have equal lengths (driven
  /// may be empty), times are finite and non-decreasing, and every value is finite and within the
  /// physical limits above.
  void Validate() const;
};

/// How steps are found and cut out of the log.
struct MotorStepOptions {
  double step_threshold = 0.05;   ///< a change |ΔΓ| ≥ this between two samples is a step [1]
  double merge_window_s = 0.15;   ///< steps closer than this form one fitted stretch [s]
  double pre_window_s = 0.2;      ///< log kept before a stretch's first step (shortened by a neighbour) [s]
  double post_window_s = 0.6;     ///< log kept after its last step (shortened by a neighbour) [s]
  double gap_factor = 3.0;        ///< an interval longer than this × the median sample interval is a gap
  /// A gap within this long after a step lies over the response (delay + rise); the identification
  /// widens it to τ + 3·T_m once those are known [s].
  double response_window_s = 0.15;
  int min_samples = 10;           ///< fewer samples in a stretch: not fitted
  /// Log needed after the last step of a stretch (less: truncated, not fitted) [s].
  double min_after_step_s = 0.1;
  double min_signal_to_noise = 5.0;  ///< speed change below this × the noise: no visible response

  /// Throws std::invalid_argument naming the option when a value is out of range.
  void Validate() const;
};

/// Reasons a step is not used, and warnings. A step with any kExclude… flag is left out of every fit.
enum StepFlag : unsigned {
  kExcludeLoggingGap = 1u << 0,      ///< a logging gap lies over the response (most of the rise missing)
  kExcludeNotDriven = 1u << 1,       ///< the command disarms the motor (DShot 0) within the stretch
  kExcludeStopped = 1u << 2,         ///< the speed reads 0: start-up or coasting, not the first-order model
  kExcludeTooFewSamples = 1u << 3,   ///< fewer than MotorStepOptions::min_samples samples
  kExcludeNoResponse = 1u << 4,      ///< speed change under min_signal_to_noise × noise
  kExcludeTruncated = 1u << 5,       ///< the log ends (or --end cuts it) before the response is over
  kWarnCommandAtLimit = 1u << 8,     ///< Γ ≤ 0 or Γ ≥ 1 somewhere (the ESC may clip)
  kWarnNotSettled = 1u << 9,         ///< the speed drifts before the first step
  kWarnGap = 1u << 10,               ///< a logging gap elsewhere in the stretch (handled: no bias)
};
constexpr unsigned kExcludeMask = 0xffu;

/// Short text for one flag ("logging gap over the response", ...).
const char* StepFlagText(StepFlag flag);

struct LoggingGap {
  double start_s = 0.0;   ///< absolute log time of the last sample before the gap [s]
  double length_s = 0.0;  ///< time to the next sample [s]
};

struct StepQuality {
  int samples = 0;
  double duration_s = 0.0;
  double median_interval_s = 0.0;
  double sample_rate_hz = 0.0;       ///< 1 / median interval
  double max_interval_s = 0.0;
  std::vector<LoggingGap> gaps;      ///< every gap in the stretch
  LoggingGap gap_over_response;      ///< the longest gap over a response (length 0: none)
  double gap_after_step_s = 0.0;     ///< where that gap starts, measured from its step [s]
  double throttle_range = 0.0;       ///< max − min of Γ in the stretch
  double speed_range_rad_s = 0.0;    ///< 95th − 5th percentile of the measured speed [rad/s]
  double noise_rad_s = 0.0;          ///< speed noise σ (from the median absolute sample-to-sample change)
  double signal_to_noise = 0.0;      ///< speed_range / noise
  double saturated_fraction = 0.0;   ///< share of samples with Γ ≤ 0 or ≥ 1, not driven, or speed 0
  unsigned flags = 0;                ///< StepFlag bits
  [[nodiscard]] bool usable() const { return (flags & kExcludeMask) == 0; }
};

/// One fitted stretch of log around one command step (or a burst of steps closer than merge_window_s).
struct MotorStep {
  int channel = 0;                   ///< index into the channels given
  int begin = 0, end = 0;            ///< sample range [begin, end) in the channel
  std::vector<double> step_times_s;  ///< absolute times of the command steps inside [s]
  double throttle_from = 0.0;        ///< Γ before the first step
  double throttle_to = 0.0;          ///< Γ after the first step
  /// The command rises (falls) by at least step_threshold within the stretch, in one step or a ramp:
  /// the response directions the stretch can show.
  bool rises = false;
  bool falls = false;
  StepQuality quality;
};

/// Finds the steps of every channel, in channel order then time order, with their quality.
std::vector<MotorStep> DetectMotorSteps(const std::vector<MotorChannel>& channels, const MotorStepOptions& options);

/// Re-checks the steps' gaps against a response window of `response_s` after each command step
/// (sets or clears kExcludeLoggingGap, kWarnGap and gap_over_response).
void CheckGapsOverResponse(double response_s, std::vector<MotorStep>& steps);

/// The segment the residuals need, with command changes from `history_s` before the first sample.
MotorSegment MakeMotorSegment(const MotorChannel& channel, const MotorStep& step, double history_s);

/// The model response with one time constant is linear in (Ω0, k, p): column 0, 1, 2 of `basis`
/// (n × 3, row-major) are the responses to (1, 0, 0), (0, 1, 0), (0, 0, 1).
void LinearMotorBasis(const MotorSegment& segment, double time_constant_s, double delay_s, std::vector<double>& basis);

/// The normal equations of that linear least-squares problem, accumulated without storing the basis:
/// AᵀA (3×3, row-major), Aᵀy and yᵀy with y the measured speeds. `decays` must hold
/// e^(−(t_j − t_{j−1})/T) for j = 1..n−1 (SampleDecays), so that one T serves every delay of a grid.
struct LevelNormalEquations {
  double ata[9] = {};
  double aty[3] = {};
  double yty = 0.0;
};
void SampleDecays(const MotorSegment& segment, double time_constant_s, std::vector<double>& decays);
LevelNormalEquations LinearMotorNormalEquations(const MotorSegment& segment, double time_constant_s, double delay_s,
                                                const std::vector<double>& decays);

}  // namespace quadtune
