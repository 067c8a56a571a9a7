// Loop margins measured on the simulator: gain margin, phase margin and peak sensitivity of the rate
// loop (per body axis) and of the position loop (per world axis) at hover.
//
// Method (sine-dwell loop-break measurement, as a frequency-response analyser does on a flight
// controller; Skogestad & Postlethwaite, "Multivariable Feedback Control", 2nd ed., §2.4 and §2.6 for
// the margins and Ms; Gelb & Vander Velde, "Multiple-Input Describing Functions", for the nonlinear case):
//   the loop is broken at the plant input u = u_c + w, where u_c is the controller's own output
//   (ControllerTelemetry) and w = A·sin(ωt) the injected test signal (LoopInjection). The closed loop is
//   run from hover; after settling, the first-harmonic Fourier coefficients U_c and U of u_c and u are
//   taken over whole periods, and the open loop is L(jω) = −U_c/U (negative-feedback convention:
//   u_c = −L·u). Margins come from L, never from the closed loop T = L/(1+L).
//   All loops that pass through the break point are broken together (the outer loops stay closed
//   through the inner ones): this is the margin that matters for a gain or delay change at that point.
// For a nonlinear controller (DCLIPID's HSIC rules and tanh laws) L is the describing function at the
// injected amplitude, so its margins are an estimate valid at that amplitude only.
#pragma once

#include <complex>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/airframe.hpp"
#include "core/controller_family.hpp"

namespace quadtune {

/// One frequency sweep: the dwell frequencies and the injected amplitude.
struct SweepOptions {
  double amplitude = 1.0;    ///< A of w = A·sin(ωt) [rad/s² for the rate loop, m/s² for the position loop]
  double min_rad_s = 1.0;    ///< lowest dwell frequency [rad/s]
  double max_rad_s = 100.0;  ///< highest dwell frequency [rad/s]; below the break point's Nyquist frequency
  int points = 30;           ///< log-spaced dwells
  /// A narrower (coarse) sweep may reach out to these frequencies: when the Ms peak is its first
  /// (last) dwell, a crossover lies in its first (last) interval, or |L| says the gain crossover lies
  /// below (above) the range, one dwell at reach_min_rad_s (reach_max_rad_s) is added before the
  /// refinement passes. 0: no reach (the full sweep).
  double reach_min_rad_s = 0.0;
  double reach_max_rad_s = 0.0;
};

struct MarginOptions {
  /// The rate loop is broken at the angular-acceleration command (rate PID / HSIC / angle PID output).
  SweepOptions rate{.amplitude = 2.0, .min_rad_s = 1.0, .max_rad_s = 300.0, .points = 30};
  /// The position loop is broken at the world acceleration command (velocity-loop / position-PID output).
  SweepOptions position{.amplitude = 0.2, .min_rad_s = 0.05, .max_rad_s = 20.0, .points = 30};
  int settle_periods = 2;      ///< periods discarded before measuring (at least min_settle_s)
  /// Several time constants of the slowest closed-loop mode (position integrators, a lightly damped
  /// outer loop); what is left of it shows up as the dwells' residual.
  double min_settle_s = 10.0;
  int measure_periods = 3;     ///< whole periods in the Fourier window
  double physics_rate_hz = 1000.0;
  Eigen::Vector3d hover_position_W_m = Eigen::Vector3d::Zero();
  /// The airframe flown when it is not the one the controller is built for (a dispersed case of
  /// `quadtune validate`); null: the same airframe. The pointee must outlive the measurement.
  const Airframe* plant_airframe = nullptr;
  /// A dwell whose residual (rms of what neither a linear trend nor the first three harmonics explain)
  /// exceeds this fraction of its first harmonic is not periodic at ω; when most dwells are so, the
  /// measurement is not valid (self-oscillation, instability bounded by the clamps, unsettled).
  double max_residual = 0.1;
  /// Harmonics 2 and 3 beyond this fraction of the first give a "nonlinear at this amplitude" warning.
  double max_harmonic_distortion = 0.05;
  /// Passes of extra dwells at the interpolated crossovers, at the Ms peak and inside intervals over
  /// which the phase turns by more than 45°.
  int refine_passes = 2;

  /// Throws std::invalid_argument naming the field, what was expected and what was found.
  void Validate() const;
};

/// L(jω) at one dwell.
struct FrequencyPoint {
  double frequency_rad_s = 0.0;      ///< exactly a whole number of periods in the Fourier window
  std::complex<double> open_loop;    ///< L(jω) = −U_c/U
  double magnitude_db = 0.0;         ///< 20·log10|L|
  double phase_deg = 0.0;            ///< ∠L, unwrapped along the sweep, in (−360°, 0] at the lowest frequency
  double sensitivity = 0.0;          ///< |S| = 1/|1 + L|
  double harmonic_distortion = 0.0;  ///< rms of harmonics 2–3 / rms of the first (worse of u_c and u)
  double residual = 0.0;             ///< rms of the rest (after trend and harmonics 1–3) / first-harmonic rms
};

inline constexpr double kNoMargin = std::numeric_limits<double>::infinity();

/// Margins of one loop. A margin is +∞ ("none") when no crossover lies in the swept range; the
/// warnings say when a crossover sits at the edge of the range or may lie outside it.
struct LoopMargins {
  std::string loop;                  ///< e.g. "rate roll", "position x"
  double amplitude = 0.0;            ///< injected amplitude (the describing function's argument)
  bool describing_function = false;  ///< nonlinear controller: an estimate at `amplitude` only
  bool valid = false;                ///< false: the closed loop diverged or did not respond periodically
  std::string note;                  ///< why not valid; the margins below are then not meaningful

  /// Upper gain margin: how much the loop gain may grow, −20·log10|L| at the phase crossover
  /// (∠L = −180° mod 360°) with |L| < 1 nearest to 0 dB [dB].
  double gain_margin_db = kNoMargin;
  std::optional<double> phase_crossover_rad_s;
  /// Lower gain margin of a conditionally stable loop: how much the gain may shrink, −20·log10|L| at
  /// the phase crossover with |L| > 1 nearest to 0 dB [dB, negative]; −∞ when there is none.
  double lower_gain_margin_db = -kNoMargin;
  std::optional<double> lower_phase_crossover_rad_s;
  /// Phase margin 180° + ∠L at the gain crossover (|L| = 1), the smallest of several [deg].
  double phase_margin_deg = kNoMargin;
  std::optional<double> gain_crossover_rad_s;
  /// Smallest phase margin / crossover frequency over the gain crossovers: the extra delay that
  /// destabilises the loop [s].
  double delay_margin_s = kNoMargin;
  /// Peak sensitivity Ms = max |1/(1 + L)| over the measured dwells (a lower bound between them).
  double peak_sensitivity = 0.0;
  double peak_sensitivity_db = 0.0;
  double peak_sensitivity_rad_s = 0.0;

  std::vector<FrequencyPoint> response;  ///< sorted by frequency
  std::vector<std::string> warnings;

  /// One line, e.g. "rate roll: GM 21.2 dB @ 101.6 rad/s, PM 64.6° @ 18.7 rad/s, Ms 1.32 (2.4 dB) @ 30 rad/s".
  [[nodiscard]] std::string BriefReport() const;
};

/// All six loops of one controller (≈ 210 dwells, ≈ 3.5 s of CPU on the paper airframe at 1 kHz,
/// nearly all of it in the position loops' dwells below 0.2 rad/s).
struct AxisMargins {
  LoopMargins rate[3];      ///< body roll, pitch, yaw
  LoopMargins position[3];  ///< world x, y, z
};

/// Which loop a measurement breaks: the rate loop of a body axis or the position loop of a world axis.
struct LoopId {
  enum class Kind { kRate, kPosition };
  Kind kind = Kind::kRate;
  int axis = 0;  ///< 0 roll / x, 1 pitch / y, 2 yaw / z
  bool operator==(const LoopId&) const = default;
};
/// "rate roll", "position z" (LoopMargins::loop).
[[nodiscard]] std::string LoopName(const LoopId& loop);
/// "rate_roll", "position_z" (problem files, JSON, CSV).
[[nodiscard]] std::string LoopKey(const LoopId& loop);

/// The full sweep of MarginOptions{} at `physics_rate_hz`, its highest dwell kept below the loops'
/// Nyquist frequencies for `params` (0.8·π·rate).
[[nodiscard]] MarginOptions FullMarginOptions(const ControllerParams& params, double physics_rate_hz);

/// The coarse estimate an objective can afford on every evaluation. Rate loops: 6 dwells over
/// 5–300 rad/s reaching to 1 rad/s; position loops: 5 dwells over 0.5–20 rad/s reaching to 0.2 rad/s;
/// 0.5 s settling (at least 2 periods), 2 periods measured, 2 refinement passes (≈ 13–19 dwells).
/// Against the full sweep on the paper airframe with the 20 ms / 4 ms motor (bundled cascade, DCLIPID
/// and PID gains; cascade rate, attitude and position gains scaled ×0.4 … ×3; tuned cascade gains;
/// tests/analysis/margins_test.cpp CoarseMargins.AgreeWithTheFullSweepOnUsuallyDampedLoops): on loops with PM 28–66°
/// within 0.1 dB (GM), 0.15° (PM) and 0.06 dB (Ms); on lightly damped loops far beyond usual limits
/// it is optimistic — rate roll at PM 12° by +0.5° and −0.8 dB Ms, DCLIPID's position x at PM 11.5°
/// by +2.1° and −1.5 dB Ms (the short settling). ≈ 5–35 ms per rate loop, ≈ 70–200 ms per position
/// loop, against ≈ 0.2 s and ≈ 1.5 s for the full sweep.
[[nodiscard]] MarginOptions CoarseMarginOptions(const ControllerParams& params, double physics_rate_hz);

/// The loop `loop` (MeasureRateLoopMargins or MeasurePositionLoopMargins).
[[nodiscard]] LoopMargins MeasureLoopMargins(const Airframe& airframe, const ControllerParams& params,
                                             const LoopId& loop, const MarginOptions& options = {});

/// Rate loop of body axis `axis` (0 roll, 1 pitch, 2 yaw), broken at the angular-acceleration
/// command. For the conventional PID (no rate loop) this is the angle PID's output.
/// Throws std::invalid_argument for bad options or parameters; a diverging loop is `valid = false`.
[[nodiscard]] LoopMargins MeasureRateLoopMargins(const Airframe& airframe, const ControllerParams& params, int axis,
                                                 const MarginOptions& options = {});

/// Position loop of world axis `axis` (0 x, 1 y, 2 z), broken at the world acceleration command.
[[nodiscard]] LoopMargins MeasurePositionLoopMargins(const Airframe& airframe, const ControllerParams& params, int axis,
                                                     const MarginOptions& options = {});

[[nodiscard]] AxisMargins MeasureAllMargins(const Airframe& airframe, const ControllerParams& params,
                                            const MarginOptions& options = {});

/// Margins of a measured (or modelled) response: fills magnitude, unwrapped phase and sensitivity of
/// `response` (sorted by frequency here), interpolates the crossovers linearly in log-frequency and
/// adds the range-edge warnings. `valid` is set when the response has at least two points.
[[nodiscard]] LoopMargins MarginsFromResponse(std::vector<FrequencyPoint> response);

/// Hard limits on the margins; a limit of ±∞ is off.
struct MarginLimits {
  double min_gain_margin_db = 6.0;
  double min_phase_margin_deg = 45.0;
  double max_peak_sensitivity_db = 6.0;
  double max_lower_gain_margin_db = kNoMargin;  ///< e.g. −6: the gain may halve (off by default)

  /// Every limit off (±∞).
  [[nodiscard]] static MarginLimits None() {
    return {.min_gain_margin_db = -kNoMargin, .min_phase_margin_deg = -kNoMargin, .max_peak_sensitivity_db = kNoMargin};
  }
  /// Whether any limit is on.
  [[nodiscard]] bool Any() const;
  /// The limits made stricter by `guard` (GM and PM raised, Ms and the lower GM lowered by it); a
  /// limit that is off stays off.
  [[nodiscard]] MarginLimits Tightened(const MarginLimits& guard) const;
};

struct MarginViolation {
  /// "gain_margin_db", "phase_margin_deg", "peak_sensitivity_db", "lower_gain_margin_db" or "valid"
  std::string quantity;
  double measured = 0.0;
  double limit = 0.0;
  std::string message;  ///< e.g. "rate roll: phase margin 38.2 deg below 45.0 deg"
};

/// Margin violation of an invalid measurement (unstable or not periodic), above any measured one.
inline constexpr double kInvalidMarginViolation = 10.0;

/// How far `margins` is from `limits`, as one number (≤ 0: all met): the largest relative shortfall,
/// (GM_min − GM)/max(GM_min, 1 dB), (PM_min − PM)/max(PM_min, 1°), (Ms − Ms_max)/max(Ms_max, 1 dB) and
/// (GM_lower − GM_lower,max)/max(|GM_lower,max|, 1 dB); kInvalidMarginViolation for an invalid measurement.
[[nodiscard]] double MarginViolationOf(const LoopMargins& margins, const MarginLimits& limits);

/// The limits `margins` breaks (empty: all met). An invalid measurement breaks them all in one
/// "valid" violation.
[[nodiscard]] std::vector<MarginViolation> CheckMarginLimits(const LoopMargins& margins,
                                                             const MarginLimits& limits = {});

}  // namespace quadtune
