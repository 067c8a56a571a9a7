#include "optimize/dispersions.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <boost/math/distributions/normal.hpp>

#include "core/format.hpp"
#include "core/random.hpp"

namespace quadtune {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The order is that of the random streams: a quantity keeps its draws when others are added or removed.
constexpr std::array<DispersedQuantityInfo, 12> kQuantities{{
    {DispersedKind::kMassFactor, "mass_factor", "", 0.05, 20.0, false},
    {DispersedKind::kInertiaFactor, "inertia_factor", "", 0.05, 20.0, false},
    {DispersedKind::kThrustCoefficientFactor, "thrust_coefficient_factor", "", 0.05, 20.0, true},
    {DispersedKind::kTorqueCoefficientFactor, "torque_coefficient_factor", "", 0.05, 20.0, true},
    {DispersedKind::kMotorTimeConstant, "motor_time_constant_s", "s", 0.0, 1.0, true},
    {DispersedKind::kMotorDelay, "motor_delay_s", "s", 0.0, 1.0, true},
    {DispersedKind::kCogX, "cog_x_m", "m", -1.0, 1.0, false},
    {DispersedKind::kCogY, "cog_y_m", "m", -1.0, 1.0, false},
    {DispersedKind::kBatterySag, "battery_sag", "", 0.0, 0.9, false},
    {DispersedKind::kGyroNoise, "gyro_noise_rad_s", "rad/s", 0.0, 100.0, false},
    {DispersedKind::kLatency, "latency_s", "s", 0.0, 1.0, false},
    {DispersedKind::kWindFactor, "wind_factor", "", 0.0, 100.0, false},
}};

const DispersedQuantityInfo& InfoOf(DispersedKind kind) { return kQuantities[static_cast<std::size_t>(kind)]; }

std::string KeyOf(DispersedKind kind) { return InfoOf(kind).key; }

// The smallest distance of a rotor hub from the centre of gravity in the xy plane: a CoG offset must
// stay well inside it for the airframe to hover at all.
double SmallestHubRadius_m(const Airframe& a) {
  double r = kInf;
  for (const Rotor& rotor : a.rotors) r = std::min(r, rotor.position_B_m.head<2>().norm());
  return r;
}

// The identified 95 % interval of a quantity, in the quantity's own terms (a factor of the nominal for
// the coefficients); false when the airframe has none.
bool IdentifiedInterval(DispersedKind kind, const Airframe& a, double& lo, double& hi) {
  const std::optional<Interval>* ci = nullptr;
  double scale = 1.0;
  switch (kind) {
    case DispersedKind::kThrustCoefficientFactor:
      ci = &a.thrust_coefficient_ci95_N_per_rad2_s2, scale = 1.0 / a.thrust_coefficient_N_per_rad2_s2;
      break;
    case DispersedKind::kTorqueCoefficientFactor:
      ci = &a.torque_coefficient_ci95_Nm_per_rad2_s2, scale = 1.0 / a.torque_coefficient_Nm_per_rad2_s2;
      break;
    case DispersedKind::kMotorTimeConstant: ci = &a.motor.time_constant_ci95_s; break;
    case DispersedKind::kMotorDelay: ci = &a.motor.delay_ci95_s; break;
    default: return false;
  }
  if (!ci->has_value()) return false;
  lo = (*ci)->lo * scale, hi = (*ci)->hi * scale;
  return std::isfinite(lo) && std::isfinite(hi) && lo <= hi;
}

// Φ⁻¹ of the standard normal, with p kept inside (0, 1) so that extreme copula draws stay finite.
double NormalQuantile(double p) {
  static const boost::math::normal standard;
  return boost::math::quantile(standard, std::clamp(p, 1e-300, 1.0 - 0x1.0p-53));
}
double NormalCdf(double z) {
  static const boost::math::normal standard;
  if (z == -kInf) return 0.0;
  if (z == kInf) return 1.0;
  return boost::math::cdf(standard, z);
}

}  // namespace

double NominalValue(DispersedKind kind, const Airframe& nominal) {
  switch (kind) {
    case DispersedKind::kMotorTimeConstant: return nominal.motor.time_constant_s;
    case DispersedKind::kMotorDelay: return nominal.motor.delay_s;
    case DispersedKind::kMassFactor:
    case DispersedKind::kInertiaFactor:
    case DispersedKind::kThrustCoefficientFactor:
    case DispersedKind::kTorqueCoefficientFactor:
    case DispersedKind::kWindFactor: return 1.0;
    default: return 0.0;
  }
}

std::span<const DispersedQuantityInfo> DispersibleQuantities() { return kQuantities; }

std::string DispersibleQuantityKeys() {
  std::string keys;
  for (const DispersedQuantityInfo& q : kQuantities) keys += (keys.empty() ? "" : ", ") + std::string(q.key);
  return keys;
}

const DispersedQuantityInfo* FindDispersedQuantity(const std::string& key) {
  for (const DispersedQuantityInfo& q : kQuantities) {
    if (key == q.key) return &q;
  }
  return nullptr;
}

void Dispersions::Validate(const Airframe& nominal) const {
  for (std::size_t i = 0; i < quantities.size(); ++i) {
    const DispersedQuantity& q = quantities[i];
    const DispersedQuantityInfo& info = InfoOf(q.kind);
    const std::string name = std::string("validation.") + info.key;
    for (std::size_t j = 0; j < i; ++j) {
      if (quantities[j].kind == q.kind) throw std::invalid_argument(name + ": expected each quantity once, found it twice");
    }
    double lowest = info.lowest, highest = info.highest;
    if (q.kind == DispersedKind::kCogX || q.kind == DispersedKind::kCogY) {
      highest = 0.5 * SmallestHubRadius_m(nominal), lowest = -highest;
    }
    const std::string physical = Format("[%g, %g]", lowest, highest) + (*info.unit ? std::string(" ") + info.unit : "");
    if (q.from_identified) {
      double lo = 0.0, hi = 0.0;
      if (!info.has_interval) {
        throw std::invalid_argument(name + ".from_identified: expected a quantity the airframe has an interval of "
                                    "(thrust_coefficient_factor, torque_coefficient_factor, motor_time_constant_s, "
                                    "motor_delay_s)");
      }
      if (!IdentifiedInterval(q.kind, nominal, lo, hi)) {
        throw std::invalid_argument(name + ".from_identified: the airframe has no identified interval of it (run "
                                    "quadtune identify)");
      }
      continue;
    }
    if (q.distribution == DispersedQuantity::Distribution::kUniform) {
      if (!(std::isfinite(q.lower) && std::isfinite(q.upper) && q.lower <= q.upper)) {
        throw std::invalid_argument(name + ": expected a uniform range with min <= max");
      }
    } else {
      if (!(q.sigma > 0.0 && std::isfinite(q.sigma))) throw std::invalid_argument(name + ".sigma: expected a value > 0");
      if (std::isinf(q.mean)) throw std::invalid_argument(name + ".mean: expected a finite value");
      if (!(q.lower < q.upper)) throw std::invalid_argument(name + ": expected min < max");
    }
    const double lo = std::isfinite(q.lower) ? q.lower : lowest, hi = std::isfinite(q.upper) ? q.upper : highest;
    if (lo < lowest || hi > highest) {
      throw std::invalid_argument(name + ": expected a range inside " + physical + ", found " + Format("[%g, %g]", lo, hi));
    }
    // Far wider than its range, a truncated normal is a uniform, and its inverse CDF loses every digit
    // (Φ(lo/σ) and Φ(hi/σ) round to the same 0.5): every draw would be the mean.
    if (q.distribution == DispersedQuantity::Distribution::kNormal && q.sigma > hi - lo) {
      throw std::invalid_argument(name + ".sigma: expected a value up to the width of its range " +
                                  Format("[%g, %g]", lo, hi) + " (wider is nearly uniform: use distribution: uniform), found " +
                                  Format("%g", q.sigma));
    }
    if (q.distribution == DispersedQuantity::Distribution::kNormal && !std::isnan(q.mean) && !(q.mean >= lo && q.mean <= hi)) {
      throw std::invalid_argument(name + ".mean: expected a value inside " + Format("[%g, %g]", lo, hi) + ", found " +
                                  Format("%g", q.mean));
    }
  }
  auto dispersed = [&](DispersedKind kind) {
    return std::any_of(quantities.begin(), quantities.end(), [&](const DispersedQuantity& q) { return q.kind == kind; });
  };
  for (std::size_t i = 0; i < correlations.size(); ++i) {
    const DispersionCorrelation& c = correlations[i];
    const std::string name = "validation.correlations." + KeyOf(c.a) + "." + KeyOf(c.b);
    for (const DispersedKind kind : {c.a, c.b}) {
      if (!dispersed(kind)) throw std::invalid_argument(name + ": expected dispersed quantities, found " + KeyOf(kind) + " not dispersed");
    }
    if (c.a == c.b) throw std::invalid_argument(name + ": expected two different quantities, found " + KeyOf(c.a) + " twice");
    if (!(std::abs(c.rho) < 1.0)) throw std::invalid_argument(name + ": expected a correlation in (-1, 1), found " + Format("%g", c.rho));
    for (std::size_t j = 0; j < i; ++j) {
      const DispersionCorrelation& o = correlations[j];
      if ((o.a == c.a && o.b == c.b) || (o.a == c.b && o.b == c.a)) {
        throw std::invalid_argument(name + ": expected each pair once, found " + KeyOf(c.a) + " and " + KeyOf(c.b) + " again");
      }
    }
  }
  if (!correlations.empty()) {
    const int n = static_cast<int>(quantities.size());
    Eigen::MatrixXd r = Eigen::MatrixXd::Identity(n, n);
    auto index = [&](DispersedKind kind) {
      return static_cast<int>(std::find_if(quantities.begin(), quantities.end(),
                                           [&](const DispersedQuantity& q) { return q.kind == kind; }) - quantities.begin());
    };
    for (const DispersionCorrelation& c : correlations) r(index(c.a), index(c.b)) = r(index(c.b), index(c.a)) = c.rho;
    const Eigen::LLT<Eigen::MatrixXd> llt(r);
    if (llt.info() != Eigen::Success) {
      throw std::invalid_argument("validation.correlations: expected correlations that can hold together (a positive "
                                  "definite matrix), found a set that cannot (e.g. a~b 0.9, b~c 0.9, a~c -0.9)");
    }
  }
}

Dispersions Dispersions::Resolved(const Airframe& nominal, double widen) const {
  Dispersions d = *this;
  for (DispersedQuantity& q : d.quantities) {
    const DispersedQuantityInfo& info = InfoOf(q.kind);
    double lowest = info.lowest, highest = info.highest;
    if (q.kind == DispersedKind::kCogX || q.kind == DispersedKind::kCogY) {
      highest = 0.5 * SmallestHubRadius_m(nominal), lowest = -highest;
    }
    if (q.from_identified) {
      double lo = 0.0, hi = 0.0;
      IdentifiedInterval(q.kind, nominal, lo, hi);
      if (q.distribution == DispersedQuantity::Distribution::kUniform) {
        q.lower = lo, q.upper = hi;
      } else {
        q.mean = 0.5 * (lo + hi), q.sigma = 0.5 * (hi - lo) / 1.96;
        q.lower = -kInf, q.upper = kInf;
      }
    }
    if (std::isnan(q.mean)) q.mean = NominalValue(q.kind, nominal);
    if (widen != 1.0 && q.distribution == DispersedQuantity::Distribution::kUniform) {
      const double middle = 0.5 * (q.lower + q.upper), half = 0.5 * (q.upper - q.lower) * widen;
      q.lower = middle - half, q.upper = middle + half;
    } else if (widen != 1.0) {
      q.sigma *= widen;
    }
    q.lower = std::clamp(std::isfinite(q.lower) ? q.lower : lowest, lowest, highest);
    q.upper = std::clamp(std::isfinite(q.upper) ? q.upper : highest, lowest, highest);
  }
  return d;
}

std::vector<double> DrawCase(const Dispersions& d, std::uint64_t seed, std::int64_t sample) {
  const std::size_t n = d.quantities.size();
  const std::uint64_t case_seed = Random::Derive(seed, static_cast<std::uint64_t>(sample));
  // One standard normal per quantity, each from the stream of its kind.
  Eigen::VectorXd z(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    Random random(Random::Derive(case_seed, static_cast<std::uint64_t>(d.quantities[i].kind)));
    z[static_cast<Eigen::Index>(i)] = random.Normal();
  }
  if (!d.correlations.empty()) {  // correlated normals L·z, L the Cholesky factor of the correlation matrix
    Eigen::MatrixXd r = Eigen::MatrixXd::Identity(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
    auto index = [&](DispersedKind kind) {
      return static_cast<Eigen::Index>(std::find_if(d.quantities.begin(), d.quantities.end(),
                                                    [&](const DispersedQuantity& q) { return q.kind == kind; }) -
                                       d.quantities.begin());
    };
    for (const DispersionCorrelation& c : d.correlations) r(index(c.a), index(c.b)) = r(index(c.b), index(c.a)) = c.rho;
    const Eigen::MatrixXd l = Eigen::LLT<Eigen::MatrixXd>(r).matrixL();
    z = (l * z).eval();
  }
  std::vector<double> values(n);
  for (std::size_t i = 0; i < n; ++i) {
    const DispersedQuantity& q = d.quantities[i];
    const double u = NormalCdf(z[static_cast<Eigen::Index>(i)]);  // uniform on (0, 1), correlated as z
    if (q.distribution == DispersedQuantity::Distribution::kUniform) {
      values[i] = q.lower + u * (q.upper - q.lower);
    } else {  // the normal truncated to [lower, upper], by its inverse CDF
      const double a = NormalCdf((q.lower - q.mean) / q.sigma), b = NormalCdf((q.upper - q.mean) / q.sigma);
      values[i] = std::clamp(q.mean + q.sigma * NormalQuantile(a + u * (b - a)), q.lower, q.upper);
    }
  }
  return values;
}

GivenCase MakeCase(const Dispersions& d, const std::vector<double>& values, const Airframe& nominal,
                   std::uint64_t seed, std::int64_t sample) {
  GivenCase c{.airframe = nominal, .world = {}};
  Airframe& a = c.airframe;
  CaseWorld& w = c.world;
  for (std::size_t i = 0; i < d.quantities.size(); ++i) {
    const double v = values[i];
    switch (d.quantities[i].kind) {
      case DispersedKind::kMassFactor: a.mass_kg *= v; break;
      case DispersedKind::kInertiaFactor: a.inertia_kg_m2 *= v; break;
      case DispersedKind::kThrustCoefficientFactor: a.thrust_coefficient_N_per_rad2_s2 *= v; break;
      case DispersedKind::kTorqueCoefficientFactor: a.torque_coefficient_Nm_per_rad2_s2 *= v; break;
      case DispersedKind::kMotorTimeConstant:
        if (a.motor.time_constant_fall_s > 0.0 && a.motor.time_constant_s > 0.0) {
          a.motor.time_constant_fall_s *= v / a.motor.time_constant_s;
        }
        a.motor.time_constant_s = v;
        break;
      case DispersedKind::kMotorDelay: a.motor.delay_s = v; break;
      // The body origin is the centre of gravity: moving it forward moves every hub back.
      case DispersedKind::kCogX:
        for (Rotor& r : a.rotors) r.position_B_m.x() -= v;
        break;
      case DispersedKind::kCogY:
        for (Rotor& r : a.rotors) r.position_B_m.y() -= v;
        break;
      case DispersedKind::kBatterySag: a.motor.speed_max_rad_s *= 1.0 - v; break;
      case DispersedKind::kGyroNoise: w.extra_gyro_noise_rad_s = v; break;
      case DispersedKind::kLatency: w.extra_latency_s = v; break;
      case DispersedKind::kWindFactor: w.wind_factor = v; break;
    }
  }
  // Its own turbulence and noise: a stream no quantity uses.
  w.environment_seed = Random::Derive(Random::Derive(seed, static_cast<std::uint64_t>(sample)), 1000);
  return c;
}

}  // namespace quadtune
