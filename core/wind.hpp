// Wind: a piecewise-constant mean profile, Dryden turbulence (MIL-F-8785C, low altitude) and discrete
// 1 − cos gusts, all in world (ENU) axes. See docs/environment.md §5.1 for the model and its discrete scaling.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/random.hpp"

namespace quadtune {

/// From `start_s` on (until the next segment) the mean wind is `velocity_W_m_s`.
struct WindSegment {
  double start_s = 0.0;
  Eigen::Vector3d velocity_W_m_s = Eigen::Vector3d::Zero();
};

/// A discrete gust v(t) = ½·A·(1 − cos(2π (t − t0)/T)) for t0 ≤ t ≤ t0 + T (MIL-F-8785C "1 − cosine"
/// shape, rising to the amplitude A at mid-gust and back to zero).
struct Gust {
  double start_s = 0.0;
  double duration_s = 1.0;
  Eigen::Vector3d amplitude_W_m_s = Eigen::Vector3d::Zero();
};

struct TurbulenceParams {
  bool enabled = false;
  /// σ_w = 0.1·W20·scale with W20 the mean wind speed of the current segment (MIL-F-8785C low altitude);
  /// σ_u = σ_v = σ_w/(0.177 + 0.000823 h)^0.4.
  double intensity_scale = 1.0;
  double altitude_m = 2.0;          ///< h for the scale lengths (fixed: the test hovers at one height)
  double min_airspeed_m_s = 1.0;    ///< frozen-field advection speed floor for a hovering vehicle
};

struct WindParams {
  std::vector<WindSegment> mean;  ///< sorted by start_s; empty = no mean wind
  std::vector<Gust> gusts;
  TurbulenceParams turbulence;
  [[nodiscard]] bool IsCalm() const;
  /// Throws std::invalid_argument naming the field when a value is out of range.
  void Validate() const;
};

/// Samples the wind once per physics step (advancing the turbulence filters). Deterministic for a seed.
class WindField {
 public:
  WindField(const WindParams& params, double step_s, std::uint64_t seed);

  /// Wind velocity [m/s, world] at `time_s`; call once per step with increasing times.
  Eigen::Vector3d Sample(double time_s);
  /// The mean (segment) wind at `time_s`, without turbulence or gusts.
  [[nodiscard]] Eigen::Vector3d Mean(double time_s) const;

 private:
  struct Channel {  // Tustin-discretised Dryden shaping filter, direct form II transposed (order ≤ 2)
    double b0 = 0, b1 = 0, b2 = 0, a1 = 0, a2 = 0, z1 = 0, z2 = 0;
    double Filter(double input);
  };
  void Design(double sigma_w_m_s, double airspeed_m_s);

  WindParams params_;
  double step_s_;
  Random random_;
  std::size_t segment_ = 0;
  Channel u_, v_, w_;  // longitudinal (along the mean wind), lateral, vertical
  Eigen::Vector3d along_W_ = Eigen::Vector3d::UnitX();
  Eigen::Vector3d across_W_ = Eigen::Vector3d::UnitY();
  double noise_scale_ = 0.0;  // sqrt(π/Δt): unit one-sided PSD white noise (docs/environment.md §5.1)
  bool designed_ = false;
};

}  // namespace quadtune
