// Dispersions of a Monte-Carlo validation (a problem's `validation:` section, docs/validation.md §1.2):
// each dispersed quantity has its own distribution (uniform on a range, or normal, optionally truncated to
// a range, or the airframe's identified 95 % interval), and pairs of quantities may be correlated through
// a Gaussian copula. Case k draws from its own stream (seed, k), so it is the same case for any number of
// cases, batch, thread or process count.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "core/airframe.hpp"
#include "cost/problem.hpp"

namespace quadtune {

/// What can be dispersed, and how a drawn value acts on the case.
enum class DispersedKind {
  kMassFactor,                ///< m × value
  kInertiaFactor,             ///< J (all three axes) × value
  kThrustCoefficientFactor,   ///< c_T × value
  kTorqueCoefficientFactor,   ///< c_Q × value
  kMotorTimeConstant,         ///< T_m = value [s] (rise; the fall time constant keeps its ratio to it)
  kMotorDelay,                ///< τ = value [s]
  kCogX,                      ///< centre of gravity this far forward of the nominal one [m]
  kCogY,                      ///< … to the left [m]
  kBatterySag,                ///< Ω_max × (1 − value): the rotor speed a sagging battery still reaches
  kGyroNoise,                 ///< extra white gyro noise σ [rad/s], in quadrature with the scenario's
  kLatency,                   ///< extra sensor latency [s], added to the scenario's
  kWindFactor,                ///< the scenario's mean wind and gusts × value
};

struct DispersedQuantityInfo {
  DispersedKind kind;
  const char* key;     ///< as the validation: section spells it
  const char* unit;    ///< "" for factors and fractions
  double lowest, highest;  ///< the physically meaningful range of the value (every draw stays inside)
  bool has_interval;   ///< the airframe may carry an identified 95 % interval of it
};

/// Every quantity a validation: section may name, in a fixed order (the order of their random streams).
std::span<const DispersedQuantityInfo> DispersibleQuantities();
/// "mass_factor, inertia_factor, …" for messages.
std::string DispersibleQuantityKeys();
/// The value of a quantity on the nominal case: 1 for factors, the airframe's T_m and τ, 0 for the rest.
double NominalValue(DispersedKind kind, const Airframe& nominal);
/// The quantity a key names; nullptr when it names none.
const DispersedQuantityInfo* FindDispersedQuantity(const std::string& key);

struct DispersedQuantity {
  enum class Distribution { kUniform, kNormal };
  DispersedKind kind = DispersedKind::kMassFactor;
  Distribution distribution = Distribution::kUniform;
  /// Uniform: the range drawn from. Normal: the truncation (±∞: only the quantity's physical range).
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  double mean = std::numeric_limits<double>::quiet_NaN();  ///< normal; NaN: the nominal value (NominalValue)
  double sigma = 0.0;  ///< normal
  /// Take the range (uniform) or mean and σ = half-width/1.96 (normal) from the airframe's identified 95 %
  /// interval of the quantity (Resolved() fills lower/upper or mean/sigma).
  bool from_identified = false;
};

/// A correlation ρ between the normals behind two quantities (Gaussian copula: for normal quantities ρ is
/// their correlation; for uniform ones the rank correlation is (6/π)·asin(ρ/2), slightly less).
struct DispersionCorrelation {
  DispersedKind a = DispersedKind::kMassFactor, b = DispersedKind::kInertiaFactor;
  double rho = 0.0;
};

struct Dispersions {
  std::vector<DispersedQuantity> quantities{};  ///< each kind at most once (a file gives them in DispersibleQuantities order)
  std::vector<DispersionCorrelation> correlations{};

  /// Throws std::invalid_argument naming the quantity: a kind twice, a range outside the physical one or
  /// empty, σ ≤ 0, from_identified without an interval on `nominal`, a correlation of a quantity not
  /// dispersed or with itself, |ρ| ≥ 1, or correlations that together are not positive definite.
  void Validate(const Airframe& nominal) const;
  /// The same dispersions with identified intervals read from `nominal` and every width × `widen` (a
  /// uniform range about its middle, a σ), clipped to the physical ranges. Call after Validate.
  [[nodiscard]] Dispersions Resolved(const Airframe& nominal, double widen) const;
};

/// The drawn value of each quantity of case `sample` (in the order of `d.quantities`); `d` resolved.
std::vector<double> DrawCase(const Dispersions& d, std::uint64_t seed, std::int64_t sample);

/// The case those values make: the nominal airframe changed as each quantity says, its world, and the
/// seed of its turbulence and sensor noise (its own for every case).
GivenCase MakeCase(const Dispersions& d, const std::vector<double>& values, const Airframe& nominal,
                   std::uint64_t seed, std::int64_t sample);

}  // namespace quadtune
