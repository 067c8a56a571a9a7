// Response metrics with one written definition each (docs/experiments.md §4.2; MATLAB stepinfo conventions),
// computed in one pass over the samples (meters take one sample at a time, keep O(1) state), so that
// measuring costs little next to simulating. Times in s, distances in m. A metric that is not reached
// (e.g. the response never gets to 90 %) is NaN, printed as null in JSON.
#pragma once

#include <vector>

namespace quadtune {

struct StepMetrics {
  double rise_time_s;            ///< 10 % → 90 % of the commanded change (linear interpolation)
  double first_crossing_time_s;  ///< first time the response reaches 100 % (from the step)
  double overshoot_percent;      ///< (max y − y_target)/(y_target − y0)·100, ≥ 0
  double settling_time_s;        ///< from which on |y − y_target| ≤ 2 % of the change; NaN if never
  int oscillation_count;         ///< local maxima above y_target + 2 % (the paper's "oscillations")
  int extrema_outside_band;      ///< local extrema (maxima and minima) outside the ±2 % band
  double final_error_m;          ///< |y(end) − y_target|
  double iae_m_s;                ///< ∫|y_target − y| dt
  double ise_m2_s;               ///< ∫(y_target − y)² dt
  double itae_m_s2;              ///< ∫ (t − t0)·|y_target − y| dt
};

/// Step response of one axis; the step happens at the first sample's time.
class StepMeter {
 public:
  StepMeter(double initial, double target);
  void Add(double time_s, double response);
  [[nodiscard]] StepMetrics Result() const;
  /// Times of the first 10 % and 90 % crossings (interpolated; NaN until reached).
  [[nodiscard]] double rise_start_s() const { return t10_; }
  [[nodiscard]] double rise_end_s() const { return t90_; }

 private:
  double initial_, target_, change_;
  long count_ = 0;
  double t0_ = 0, t_prev_ = 0, z_prev_ = 0, z_prev2_ = 0, e_prev_ = 0;
  double t10_, t90_, t100_, z_max_;
  double settled_since_ = 0.0;
  bool outside_ = false;
  StepMetrics m_{};
};

/// Batch form of StepMeter (time ascending).
StepMetrics ComputeStepMetrics(const std::vector<double>& time_s, const std::vector<double>& response,
                               double initial, double target);

struct SineMetrics {
  double delay_s;      ///< lag L ∈ [0, max_lag] maximising Σ (y(t) − c)·(r(t − L) − c) over the window
  double max_error_m;  ///< max |r − y| over the window
};

/// Tracking of the reference r(t) = c + A·sin(ω t) over the window [window_start, window_end]. The
/// correlation of y with the shifted reference is A·(S cos ωL − C sin ωL) with S = Σ (y − c) sin ωt,
/// C = Σ (y − c) cos ωt, so two running sums give the exact maximising lag. Choose the window as whole
/// periods (the paper test: from one period after the start).
class SineMeter {
 public:
  SineMeter(double centre, double amplitude, double angular_frequency_rad_s, double window_start_s,
            double window_end_s, double max_lag_s);
  void Add(double time_s, double response);
  /// Add with the reference's sin ωt and cos ωt already known (axes of one frequency share them); only
  /// for a time inside the window.
  void AddInWindow(double response, double sin_omega_t, double cos_omega_t);
  [[nodiscard]] bool InWindow(double time_s) const { return time_s >= start_ && time_s <= end_; }
  [[nodiscard]] double angular_frequency_rad_s() const { return omega_; }
  [[nodiscard]] SineMetrics Result() const;

 private:
  double centre_, amplitude_, omega_, start_, end_, max_lag_;
  double sum_sin_ = 0.0, sum_cos_ = 0.0, max_error_ = 0.0;
  long count_ = 0;
};

/// Window [start, end] of whole reference periods starting one period after t = 0 and ending by `duration_s`.
struct Window {
  double start_s, end_s;
};
Window WholePeriodWindow(double angular_frequency_rad_s, double duration_s);

/// Hover: max |ξ − ξ_target| per axis from `start_s` to the next level's start (paper Eq. 21, Table 4).
struct HoverLevelMetrics {
  double start_s, end_s;
  double max_error_m[3];
  double rms_error_m[3];
};

/// Waypoint: arrival = the first time the distance to the target falls below `radius_m` and stays
/// there to the end; the band is the distance after arrival (paper Fig. 11).
struct ArrivalMetrics {
  double arrival_time_s;          ///< NaN if never arrived for good
  double max_error_after_m;       ///< NaN if never arrived
  double mean_error_after_m;
};

class ArrivalMeter {
 public:
  explicit ArrivalMeter(double radius_m) : radius_m_(radius_m) {}
  void Add(double time_s, double distance_m);
  [[nodiscard]] ArrivalMetrics Result() const;

 private:
  double radius_m_;
  bool inside_ = false;
  double since_s_ = 0.0, max_ = 0.0, sum_ = 0.0;
  long count_ = 0;
};

}  // namespace quadtune
