// Vehicle identification from a flight log (the only translation unit of it that includes Ceres). Design notes:
// - Filtered equations, as on-board INDI estimators do: the logged gyro is y = PT1(ω), so d/dt y = PT1(ω̇).
//   Passing every regressor through the same PT1 (and then every signal, both sides, through one Butterworth
//   low-pass H) keeps each equation exact for its linear terms, so neither the gyro filter's lag (1.6 ms at
//   100 Hz) nor H's ends up in the effectiveness. Products of rates are formed from y itself: PT1(ω_b ω_c)
//   and PT1(ω_b)·PT1(ω_c) differ by terms in (1/(2π f_c))²·ω̇_b ω̇_c, well under the noise.
// - The accelerometer goes through the gyro's PT1 too, so the thrust equation's ω̇ × r term can use the same
//   filtered ω̇ as the gyro equations.
// - The central difference (x₊ − x₋)/(2h) of a signal linear between samples is exactly the mean of its
//   derivative over [t − h, t + h]; the non-differentiated regressors get that same mean, (x₋ + 2x + x₊)/4.
// - The filters are causal and start at rest on the first sample; the equations hold only where the log's
//   physics is the model's (not in the hand before a throw), so the first samples of the window, until H's
//   impulse response has died down (99.9 % of its mass), are left out.
// - The parameters are the coefficients of regressor columns scaled to unit RMS (Ceres sees O(1) numbers);
//   τ is in ms inside. The model is linear in everything but τ and the inertia ratios, so a grid over τ with
//   linear least squares at every node (free k) gives the start, the ratios nearest to those k start the
//   rigid-body term, and Ceres then frees all parameters with a robust loss per sample (inside the residual,
//   so that one residual block can hold 64 samples).
// - ω × Jω of a rigid body in the gyro's axes, which need not be its principal axes: −J̃⁻¹(ω × J̃ω) with
//   J̃ = J/J_x of five ratios, all six products of rates. On the logs J_xz/J_x ≈ 0.1 halves the pitch
//   residual and makes the two throws' offsets agree.
// - What a window cannot determine is found before fitting: a rotor whose speed hardly varies (its Ω̇ would
//   be telemetry noise, its Ω² a constant), then, one at a time, a column whose part independent of the others
//   is under 1 % of it. Those parameters are left out, with the reason, and get no interval.
// - Intervals: the filters make the residuals correlated over ~fs/f_H samples, so (JᵀJ)⁻¹ from
//   ceres::Covariance alone would be far too narrow. It is the bread C of a sandwich C·M·C, M from a noise
//   model: white measurement noise through each equation's known filter chain F (D·H for the gyro, A·H·PT1
//   for the accelerometer), M = Σ_e σ_e² JᵀF FᵀJ, σ_e² from the residuals net of what the fit absorbs. A
//   Newey–West estimate (Bartlett weights over a few filter time constants, from the per-sample gradients of
//   all equations) replaces it wherever it is larger: real residuals hold unmodelled dynamics as well. The
//   noise model matters: Newey–West alone, on the ~40 effective samples of a throw, gives intervals ~1.5x too
//   narrow (a 20-throw coverage of 84 %; with the noise model 93 %).
#include "optimize/vehicle_identification.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>
#include <stdexcept>

#include <Eigen/Dense>
#include <ceres/ceres.h>

#include "core/format.hpp"

namespace quadtune {
namespace {

using Clock = std::chrono::steady_clock;
using Series = std::vector<double>;
constexpr double kPi = 3.14159265358979323846;

double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

double MedianAbs(std::vector<double> v) {
  if (v.empty()) return 0.0;
  for (double& x : v) x = std::fabs(x);
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  return v[mid];
}

// ---------------------------------------------------------------------------------------------------------------
// Filters (uniform sampling at dt).

double Pt1TimeConstant(double cutoff_hz) { return cutoff_hz > 0.0 ? 1.0 / (2.0 * kPi * cutoff_hz) : 0.0; }

// PT1 ẏ = (u − y)/T solved exactly for u linear between samples (Betaflight runs it at 8 kHz on the gyro: at a
// 504 Hz log that is the continuous filter); starts at rest on u[0].
Series Pt1(const Series& u, double cutoff_hz, double dt) {
  if (cutoff_hz <= 0.0 || u.empty()) return u;
  const double t = Pt1TimeConstant(cutoff_hz);
  const double e = std::exp(-dt / t), c = t * (1.0 - e) / dt;
  Series y(u.size());
  y[0] = u[0];
  for (std::size_t k = 1; k < u.size(); ++k) y[k] = e * y[k - 1] + (1.0 - c) * u[k] + (c - e) * u[k - 1];
  return y;
}

// Second-order Butterworth low-pass (bilinear transform, pre-warped), at rest on u[0].
struct Biquad {
  double b0, b1, b2, a1, a2;
};

Biquad Butterworth(double cutoff_hz, double dt) {
  const double k = std::tan(kPi * cutoff_hz * dt), q = std::sqrt(0.5);
  const double norm = 1.0 / (1.0 + k / q + k * k);
  Biquad f;
  f.b0 = k * k * norm;
  f.b1 = 2.0 * f.b0;
  f.b2 = f.b0;
  f.a1 = 2.0 * (k * k - 1.0) * norm;
  f.a2 = (1.0 - k / q + k * k) * norm;
  return f;
}

Series Lowpass(const Series& u, const Biquad& f) {
  Series y(u.size());
  if (u.empty()) return y;
  double x1 = u[0], x2 = u[0], y1 = u[0], y2 = u[0];
  for (std::size_t k = 0; k < u.size(); ++k) {
    const double out = f.b0 * u[k] + f.b1 * x1 + f.b2 * x2 - f.a1 * y1 - f.a2 * y2;
    x2 = x1;
    x1 = u[k];
    y2 = y1;
    y1 = out;
    y[k] = out;
  }
  return y;
}

// Samples until 99.9 % of the absolute impulse response of the filter has passed.
int SettlingSamples(const Biquad& f) {
  Series impulse(20000, 0.0);
  impulse[0] = 1.0;
  // Lowpass starts at rest on u[0]; start it at rest on 0 instead.
  double x1 = 0, x2 = 0, y1 = 0, y2 = 0, total = 0;
  Series h(impulse.size());
  for (std::size_t k = 0; k < impulse.size(); ++k) {
    const double out = f.b0 * impulse[k] + f.b1 * x1 + f.b2 * x2 - f.a1 * y1 - f.a2 * y2;
    x2 = x1;
    x1 = impulse[k];
    y2 = y1;
    y1 = out;
    h[k] = std::fabs(out);
    total += h[k];
  }
  double sum = 0;
  for (std::size_t k = 0; k < h.size(); ++k) {
    sum += h[k];
    if (sum >= 0.999 * total) return static_cast<int>(k) + 1;
  }
  return static_cast<int>(h.size());
}

// The mean over [t − h, t + h] of a signal linear between samples: (x₋ + 2x + x₊)/4.
Series Average3(const Series& x) {
  Series y = x;
  for (std::size_t k = 1; k + 1 < x.size(); ++k) y[k] = 0.25 * (x[k - 1] + 2.0 * x[k] + x[k + 1]);
  return y;
}

Series CentralDifference(const Series& x, double dt) {
  Series y(x.size(), 0.0);
  for (std::size_t k = 1; k + 1 < x.size(); ++k) y[k] = (x[k + 1] - x[k - 1]) / (2.0 * dt);
  if (x.size() >= 2) {
    y[0] = (x[1] - x[0]) / dt;
    y.back() = (x.back() - x[x.size() - 2]) / dt;
  }
  return y;
}

// ---------------------------------------------------------------------------------------------------------------
// The log checked and its time step.

void CheckLog(const VehicleLog& log, bool need_specific_force, double& dt) {
  const std::size_t n = log.time_s.size();
  if (n < 16) throw std::invalid_argument(Format("vehicle log: %zu samples, need at least 16", n));
  if (log.gyro_B_rad_s.size() != n || log.rotor_speed_rad_s.size() != n) {
    throw std::invalid_argument(Format("vehicle log: %zu times but %zu gyro and %zu rotor-speed samples", n,
                                       log.gyro_B_rad_s.size(), log.rotor_speed_rad_s.size()));
  }
  if (need_specific_force && log.specific_force_B_m_s2.size() != n && !log.specific_force_B_m_s2.empty()) {
    throw std::invalid_argument(Format("vehicle log: %zu times but %zu accelerometer samples", n,
                                       log.specific_force_B_m_s2.size()));
  }
  if (!(log.gyro_lowpass_cutoff_hz >= 0.0) || !std::isfinite(log.gyro_lowpass_cutoff_hz)) {
    throw std::invalid_argument("vehicle log: gyro_lowpass_cutoff_hz must be finite and >= 0");
  }
  std::vector<double> steps(n - 1);
  for (std::size_t k = 0; k < n; ++k) {
    bool finite = std::isfinite(log.time_s[k]) && log.gyro_B_rad_s[k].allFinite() && log.rotor_speed_rad_s[k].allFinite();
    if (need_specific_force && !log.specific_force_B_m_s2.empty()) finite = finite && log.specific_force_B_m_s2[k].allFinite();
    if (!finite) throw std::invalid_argument(Format("vehicle log: sample %zu (t = %g s) is not finite", k, log.time_s[k]));
    if (k > 0) steps[k - 1] = log.time_s[k] - log.time_s[k - 1];
  }
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  dt = sorted[sorted.size() / 2];
  if (!(dt > 0.0)) throw std::invalid_argument("vehicle log: the median sample interval is not positive");
  for (std::size_t k = 0; k < steps.size(); ++k) {
    if (std::fabs(steps[k] - dt) > kVehicleLogIntervalTolerance * dt) {
      throw std::invalid_argument(Format("vehicle log: not uniformly sampled: interval %.6g s at t = %.6g s, median %.6g s",
                                         steps[k], log.time_s[k], dt));
    }
  }
  if (log.gyro_lowpass_cutoff_hz > 0.0 && log.gyro_lowpass_cutoff_hz >= 0.5 / dt) {
    throw std::invalid_argument("vehicle log: gyro_lowpass_cutoff_hz must be below the Nyquist frequency");
  }
}

// ---------------------------------------------------------------------------------------------------------------
// The regressor columns of each equation.

struct Column {
  Series values;                      // over the whole log, filtered
  bool rotor = false;                 // read at t + τ
  VehicleParameter* target = nullptr; // where the estimate goes
  bool droppable = true;              // the offset is never dropped
  int gyro_axis = -1;                 // 0..2 for the column ω_b ω_c of axis a (its coefficient is k_a)
  int rotor_index = -1;               // the rotor of a per-rotor column
  double scale = 1.0;                 // RMS over the window rows: the coefficient inside is β·scale
};

struct Equation {
  VehicleAxis axis = VehicleAxis::kRoll;
  Series lhs;
  std::vector<Column> columns;  // as asked by the options
  std::vector<int> kept;        // determined columns
  std::vector<int> free;        // kept columns with a coefficient of their own in Ceres
  int rigid = -1;               // kept gyroscopic column replaced by −J̃⁻¹(ω × J̃ω) of the shared ratios, or −1
  const std::array<Series, 6>* products = nullptr;  // (p², q², r², q r, r p, p q), filtered
  int ratios = 0;               // size of the ratio block (2, or 5 with products of inertia)
  double sigma = 1.0;           // noise of the residual (whitening)
  std::vector<double> theta;    // coefficients of `free` (scaled)
  bool active = false;
  VehicleAxisFit* fit = nullptr;
};

inline void ShiftIndex(int k, double shift_samples, int n, int& i0, double& f) {
  const double x = k + shift_samples;
  const double fl = std::clamp(std::floor(x), 0.0, static_cast<double>(n - 2));
  i0 = static_cast<int>(fl);
  f = std::clamp(x - fl, 0.0, 1.0);
}

// The column's scaled value at row k (rotor columns at the fractional sample i0 + f) and its derivative with
// respect to the shift in samples.
inline void ColumnAt(const Column& c, int k, int i0, double f, double& value, double& slope) {
  if (!c.rotor) {
    value = c.values[static_cast<std::size_t>(k)] / c.scale;
    slope = 0.0;
    return;
  }
  const double a = c.values[static_cast<std::size_t>(i0)], b = c.values[static_cast<std::size_t>(i0) + 1];
  value = (a + f * (b - a)) / c.scale;
  slope = (b - a) / c.scale;
}

// Design matrix of the given columns at the rows, rotor columns shifted by `shift` samples (scaled columns).
Eigen::MatrixXd Design(const Equation& e, const std::vector<int>& columns, const std::vector<int>& rows, double shift,
                       int n) {
  Eigen::MatrixXd a(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(columns.size()));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    int i0;
    double f, v, s;
    ShiftIndex(rows[r], shift, n, i0, f);
    for (std::size_t j = 0; j < columns.size(); ++j) {
      ColumnAt(e.columns[static_cast<std::size_t>(columns[j])], rows[r], i0, f, v, s);
      a(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(j)) = v;
    }
  }
  return a;
}

Eigen::VectorXd Lhs(const Equation& e, const std::vector<int>& rows) {
  Eigen::VectorXd b(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t r = 0; r < rows.size(); ++r) b[static_cast<Eigen::Index>(r)] = e.lhs[static_cast<std::size_t>(rows[r])];
  return b;
}

// Least squares through the normal equations of unit-RMS columns (a tiny ridge for safety); returns the SSE.
double SolveLeastSquares(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  if (a.cols() == 0) {
    x.resize(0);
    return b.squaredNorm();
  }
  Eigen::MatrixXd normal = a.transpose() * a;
  normal.diagonal().array() += 1e-12 * (normal.trace() + 1.0);
  x = normal.ldlt().solve(a.transpose() * b);
  return (b - a * x).squaredNorm();
}

// Condition number of the columns scaled to unit norm (infinite for a zero column or a rank deficit).
double ConditionNumber(const Eigen::MatrixXd& a) {
  if (a.cols() == 0) return 0.0;
  Eigen::MatrixXd u = a;
  for (Eigen::Index j = 0; j < u.cols(); ++j) {
    const double norm = u.col(j).norm();
    if (!(norm > 0.0)) return INFINITY;
    u.col(j) /= norm;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(u.transpose() * u, Eigen::EigenvaluesOnly);
  const double lo = eigen.eigenvalues().minCoeff(), hi = eigen.eigenvalues().maxCoeff();
  return lo > 1e-300 ? std::sqrt(hi / lo) : INFINITY;
}

// Drops, one at a time, the column whose part independent of the others is smallest while that part is under
// `min_share` of its norm, and says why on its parameter.
void SelectDetermined(Equation& e, const std::vector<int>& rows, int n, double min_share) {
  std::vector<int> kept(e.columns.size());
  std::iota(kept.begin(), kept.end(), 0);
  for (;;) {
    const Eigen::MatrixXd a = Design(e, kept, rows, 0.0, n);
    Eigen::VectorXd norms(a.cols());
    for (Eigen::Index j = 0; j < a.cols(); ++j) norms[j] = a.col(j).norm();
    Eigen::Index worst = -1;
    double worst_share = INFINITY;
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      if (!e.columns[static_cast<std::size_t>(kept[static_cast<std::size_t>(j)])].droppable) continue;
      double share = norms[j] > 0.0 ? 1.0 : 0.0;
      if (norms[j] > 0.0 && a.cols() > 1) {
        Eigen::MatrixXd others(a.rows(), a.cols() - 1);
        for (Eigen::Index i = 0, o = 0; i < a.cols(); ++i) {
          if (i != j) others.col(o++) = a.col(i);
        }
        Eigen::VectorXd x;
        share = std::sqrt(SolveLeastSquares(others, a.col(j), x)) / norms[j];
      }
      if (share < worst_share) {
        worst_share = share;
        worst = j;
      }
    }
    if (worst < 0 || worst_share >= min_share) break;
    Eigen::Index alike = -1;
    double alike_cos = 0.0;
    for (Eigen::Index i = 0; i < a.cols(); ++i) {
      if (i == worst || !(norms[i] > 0.0) || !(norms[worst] > 0.0)) continue;
      const double c = std::fabs(a.col(i).dot(a.col(worst))) / (norms[i] * norms[worst]);
      if (c > alike_cos) {
        alike_cos = c;
        alike = i;
      }
    }
    VehicleParameter* p = e.columns[static_cast<std::size_t>(kept[static_cast<std::size_t>(worst)])].target;
    p->determined = false;
    p->estimate = Estimate{};
    if (!(norms[worst] > 0.0)) {
      p->why_not = "not excited: its regressor is zero over the window";
    } else if (alike >= 0) {
      p->why_not = Format(
          "not excited: only %.2g %% of its regressor varies independently of the others over the window (most alike: "
          "%s, |cos| = %.6f)",
          100.0 * worst_share, e.columns[static_cast<std::size_t>(kept[static_cast<std::size_t>(alike)])].target->name.c_str(),
          alike_cos);
    } else {
      p->why_not = Format("not excited: only %.2g %% of its regressor varies over the window", 100.0 * worst_share);
    }
    kept.erase(kept.begin() + worst);
  }
  e.kept = kept;
}

// −J̃⁻¹(ω × J̃ω) of axis `axis` as Σ_m K_m P_m over P = (p², q², r², q r, r p, p q), for J̃ = J/J_x from
// r = (J_y/J_x, J_z/J_x) and, when `products`, the tensor's off-diagonal elements (J_xy, J_xz, J_yz)/J_x.
template <typename T>
void GyroscopicRow(int axis, const T* r, bool products, T* k) {
  const T zero(0.0), one(1.0);
  const T j11 = one, j22 = r[0], j33 = r[1];
  const T j12 = products ? r[2] : zero, j13 = products ? r[3] : zero, j23 = products ? r[4] : zero;
  // ω × J̃ω in the products (rows x, y, z).
  const T b[3][6] = {{zero, j23, -j23, j33 - j22, -j12, j13},
                     {-j13, zero, j13, j12, j11 - j33, -j23},
                     {j12, -j12, zero, -j13, j23, j22 - j11}};
  // Row `axis` of J̃⁻¹ (cofactors of the symmetric matrix over its determinant).
  const T c11 = j22 * j33 - j23 * j23, c12 = j13 * j23 - j12 * j33, c13 = j12 * j23 - j13 * j22;
  const T c22 = j11 * j33 - j13 * j13, c23 = j12 * j13 - j11 * j23, c33 = j11 * j22 - j12 * j12;
  const T det = j11 * c11 + j12 * c12 + j13 * c13;
  const T row[3][3] = {{c11, c12, c13}, {c12, c22, c23}, {c13, c23, c33}};
  for (int m = 0; m < 6; ++m) {
    k[m] = -(row[axis][0] * b[0][m] + row[axis][1] * b[1][m] + row[axis][2] * b[2][m]) / det;
  }
}

// The diagonal part k_a (coefficient of ω_b ω_c) and its gradient in the first two ratios.
double RigidK(int axis, const double* r, double* gradient) {
  using Jet = ceres::Jet<double, 2>;
  const Jet rj[2] = {Jet(r[0], 0), Jet(r[1], 1)};
  Jet k[6];
  GyroscopicRow(axis, rj, false, k);
  if (gradient) gradient[0] = k[3 + axis].v[0], gradient[1] = k[3 + axis].v[1];
  return k[3 + axis].a;
}

// The inertia ratios closest to the free k's (weighted by their standard errors): a log grid, then Gauss–Newton.
std::array<double, 2> RatiosFromK(const std::vector<int>& axes, const std::vector<double>& k, const std::vector<double>& se) {
  auto cost = [&](const double* r) {
    double c = 0.0;
    for (std::size_t i = 0; i < axes.size(); ++i) {
      const double d = (RigidK(axes[i], r, nullptr) - k[i]) / se[i];
      c += d * d;
    }
    return c;
  };
  std::array<double, 2> best = {1.0, 1.5};
  double best_cost = INFINITY;
  for (int i = 0; i <= 60; ++i) {
    for (int j = 0; j <= 60; ++j) {
      const double r[2] = {0.25 * std::pow(16.0, i / 60.0), 0.25 * std::pow(16.0, j / 60.0)};
      const double c = cost(r);
      if (c < best_cost) best_cost = c, best = {r[0], r[1]};
    }
  }
  for (int iteration = 0; iteration < 20; ++iteration) {
    Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
    Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
    for (std::size_t i = 0; i < axes.size(); ++i) {
      double g[2];
      const double d = (RigidK(axes[i], best.data(), g) - k[i]) / se[i];
      const Eigen::Vector2d j(g[0] / se[i], g[1] / se[i]);
      normal += j * j.transpose();
      rhs -= j * d;
    }
    normal.diagonal().array() += 1e-9 * (normal.trace() + 1e-12);
    const Eigen::Vector2d step = normal.ldlt().solve(rhs);
    std::array<double, 2> next = {std::clamp(best[0] + step[0], 0.05, 20.0), std::clamp(best[1] + step[1], 0.05, 20.0)};
    if (!(cost(next.data()) < cost(best.data()))) break;
    best = next;
  }
  return best;
}

// ---------------------------------------------------------------------------------------------------------------
// Ceres: one residual per sample and equation, (lhs − Σ θ_j c_j(t_k [+ τ]) − k_a(r)·c_gyro(t_k))/σ.
// Parameter blocks: θ (when the equation has free columns), τ [ms], r = (J_y/J_x, J_z/J_x) (when rigid).

// The robust loss applied inside the residual ("square-root trick"): r̃ = sign(r)·√ρ(r²), dr̃/dr = ρ'(r²)·r/r̃, so
// Σ r̃² = Σ ρ(r²) is minimised per sample while a residual block holds many samples (one block per sample
// costs Ceres ~2 µs of overhead each, a second on an 8 s log).
inline void Robustify(RobustLoss loss, double c, double r, double& value, double& slope) {
  const double s = r * r;
  if (loss == RobustLoss::kHuber && s > c * c) {
    value = std::copysign(std::sqrt(2.0 * c * std::fabs(r) - c * c), r);
    slope = c / std::fabs(value);
  } else if (loss == RobustLoss::kCauchy && s > 0.0) {
    value = std::copysign(c * std::sqrt(std::log1p(s / (c * c))), r);
    slope = r / (1.0 + s / (c * c)) / value;
  } else {
    value = r;
    slope = 1.0;
  }
}

// A chunk of consecutive window rows of one equation.
class EquationResidual final : public ceres::CostFunction {
 public:
  EquationResidual(const Equation& e, const int* rows, int count, int n, double samples_per_ms, RobustLoss loss,
                   double loss_scale)
      : e_(e), rows_(rows), count_(count), n_(n), samples_per_ms_(samples_per_ms), loss_(loss), loss_scale_(loss_scale) {
    set_num_residuals(count);
    if (!e.free.empty()) mutable_parameter_block_sizes()->push_back(static_cast<int>(e.free.size()));
    mutable_parameter_block_sizes()->push_back(1);
    if (e.rigid >= 0) mutable_parameter_block_sizes()->push_back(e.ratios);
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const int theta_block = e_.free.empty() ? -1 : 0, tau_block = theta_block + 1, ratio_block = tau_block + 1;
    const int p = static_cast<int>(e_.free.size());
    const double shift = parameters[tau_block][0] * samples_per_ms_;
    const double w = 1.0 / e_.sigma;
    using Jet = ceres::Jet<double, 5>;
    Jet k[6];
    if (e_.rigid >= 0) {
      Jet r[5];
      for (int i = 0; i < e_.ratios; ++i) r[i] = Jet(parameters[ratio_block][i], i);
      GyroscopicRow(e_.columns[static_cast<std::size_t>(e_.rigid)].gyro_axis, r, e_.ratios == 5, k);
    }
    double* jt = jacobians && theta_block >= 0 ? jacobians[theta_block] : nullptr;
    double* jd = jacobians ? jacobians[tau_block] : nullptr;
    double* jr = jacobians && e_.rigid >= 0 ? jacobians[ratio_block] : nullptr;
    for (int c = 0; c < count_; ++c) {
      const int row = rows_[c];
      int i0;
      double f;
      ShiftIndex(row, shift, n_, i0, f);
      double model = 0.0, dmodel = 0.0;
      for (int j = 0; j < p; ++j) {
        double v, sl;
        ColumnAt(e_.columns[static_cast<std::size_t>(e_.free[static_cast<std::size_t>(j)])], row, i0, f, v, sl);
        model += parameters[theta_block][j] * v;
        dmodel += parameters[theta_block][j] * sl;
        if (jt) jt[c * p + j] = -v * w;
      }
      Jet gyro(0.0);
      if (e_.rigid >= 0) {
        for (int m = 0; m < 6; ++m) gyro += k[m] * (*e_.products)[static_cast<std::size_t>(m)][static_cast<std::size_t>(row)];
        model += gyro.a;
      }
      double value, slope;
      Robustify(loss_, loss_scale_, (e_.lhs[static_cast<std::size_t>(row)] - model) * w, value, slope);
      residuals[c] = value;
      if (jt) {
        for (int j = 0; j < p; ++j) jt[c * p + j] *= slope;
      }
      if (jd) jd[c] = -dmodel * samples_per_ms_ * w * slope;
      if (jr) {
        for (int i = 0; i < e_.ratios; ++i) jr[c * e_.ratios + i] = -gyro.v[i] * w * slope;
      }
    }
    return true;
  }

 private:
  const Equation& e_;
  const int* rows_;
  int count_, n_;
  double samples_per_ms_;
  RobustLoss loss_;
  double loss_scale_;
};

// ρ(w²) of Ceres' losses (for the reduced χ²).
double RobustValue(double w, RobustLoss loss, double scale) {
  const double s = w * w;
  switch (loss) {
    case RobustLoss::kHuber: return s <= scale * scale ? s : 2.0 * scale * std::fabs(w) - scale * scale;
    case RobustLoss::kCauchy: return scale * scale * std::log1p(s / (scale * scale));
    case RobustLoss::kNone: break;
  }
  return s;
}

VehicleParameter MakeParameter(std::string name, std::string unit) {
  VehicleParameter p;
  p.name = std::move(name);
  p.unit = std::move(unit);
  p.determined = true;  // until shown otherwise
  return p;
}

void NotAsked(VehicleParameter& p, const std::string& why) {
  p.determined = false;
  p.estimate = Estimate{};
  if (p.why_not.empty()) p.why_not = why;
}

void SetEstimate(VehicleParameter& p, double value, double variance, double t95, bool have_variance) {
  p.estimate = Estimate{};
  p.estimate.value = value;
  if (have_variance && std::isfinite(variance) && variance >= 0.0) {
    p.determined = true;
    p.why_not.clear();
    p.estimate.standard_error = std::sqrt(variance);
    p.estimate.lower_95 = value - t95 * p.estimate.standard_error;
    p.estimate.upper_95 = value + t95 * p.estimate.standard_error;
    p.estimate.has_interval = true;
  } else {
    p.determined = false;
    p.estimate = Estimate{};
    if (p.why_not.empty()) p.why_not = "no covariance: the determined parameters are not jointly identifiable";
  }
}

// The Newey–West long-run covariance of the per-sample gradients g_k (rows), Bartlett weights over `lags`:
// Σ over zero-padded windows of lags + 1 samples of (Σ g)(Σ g)ᵀ/(lags + 1), which weighs lag l by 1 − l/(lags + 1).
Eigen::MatrixXd LongRunCovariance(const Eigen::MatrixXd& g, int lags) {
  const Eigen::Index m = g.rows(), p = g.cols();
  const Eigen::Index width = lags + 1;
  Eigen::MatrixXd meat = Eigen::MatrixXd::Zero(p, p);
  Eigen::VectorXd window = Eigen::VectorXd::Zero(p);
  for (Eigen::Index k = 0; k < m + width - 1; ++k) {
    if (k < m) window += g.row(k).transpose();
    if (k - width >= 0) window -= g.row(k - width).transpose();
    meat.selfadjointView<Eigen::Lower>().rankUpdate(window);
  }
  Eigen::MatrixXd full = meat.selfadjointView<Eigen::Lower>();
  return full / static_cast<double>(width);
}

// The transposes of the filter chains that carry white measurement noise into the residual of an equation
// (causal LTI filters from rest: their transpose is the same filter run backwards in time).
Series Reversed(Series x) {
  std::reverse(x.begin(), x.end());
  return x;
}

// Gyro equations: the noise n of the logged gyro reaches the residual as D·H·n (D the central difference).
Series GyroNoiseTranspose(const Series& v, const Biquad& h, double dt) {
  Series u(v.size(), 0.0);  // Dᵀ v: (v_{k−1} − v_{k+1})/(2 dt)
  for (std::size_t k = 1; k + 1 < v.size(); ++k) u[k] = (v[k - 1] - v[k + 1]) / (2.0 * dt);
  return Reversed(Lowpass(Reversed(u), h));
}

// Thrust equation: the accelerometer's noise reaches it as A·H·PT1·n (A the 3-point mean).
Series ForceNoiseTranspose(const Series& v, const Biquad& h, double cutoff_hz, double dt) {
  return Reversed(Pt1(Lowpass(Reversed(Average3(v)), h), cutoff_hz, dt));
}

// Lag where the mean autocorrelation of the residual series first drops below 0.1 (at most max_lag).
int DecorrelationLag(const std::vector<Series>& series, int max_lag) {
  for (int l = 1; l <= max_lag; ++l) {
    double num = 0.0, den = 0.0;
    for (const Series& x : series) {
      for (std::size_t k = 0; k < x.size(); ++k) {
        den += x[k] * x[k];
        if (k + static_cast<std::size_t>(l) < x.size()) num += x[k] * x[k + static_cast<std::size_t>(l)];
      }
    }
    if (!(den > 0.0) || num / den < 0.1) return l;
  }
  return max_lag;
}

}  // namespace

const char* VehicleAxisName(VehicleAxis axis) {
  switch (axis) {
    case VehicleAxis::kRoll: return "roll";
    case VehicleAxis::kPitch: return "pitch";
    case VehicleAxis::kYaw: return "yaw";
    case VehicleAxis::kThrust: return "thrust";
  }
  return "?";
}

void VehicleIdentificationOptions::Validate() const {
  auto fail = [](const char* what) { throw std::invalid_argument(what); };
  if (std::isnan(start_s) || std::isnan(end_s) || !(end_s > start_s)) fail("end_s must be after start_s");
  if (!(derivative_cutoff_hz > 0.0) || !std::isfinite(derivative_cutoff_hz)) fail("derivative_cutoff_hz must be > 0");
  if (!(rotor_delay_max_s >= 0.0) || rotor_delay_max_s > 0.1) fail("rotor_delay_max_s must be in [0, 0.1] s");
  if (!(loss_scale_sigmas > 0.0)) fail("loss_scale_sigmas must be > 0");
  if (!(min_independent_excitation >= 0.0 && min_independent_excitation < 1.0)) {
    fail("min_independent_excitation must be in [0, 1)");
  }
  if (!(correlated_pair_threshold > 0.0 && correlated_pair_threshold <= 1.0)) {
    fail("correlated_pair_threshold must be in (0, 1]");
  }
  if (max_iterations < 1) fail("max_iterations must be >= 1");
  for (int s : spin_directions) {
    if (s != -1 && s != 0 && s != 1) fail("spin_directions must be -1, 0 or +1");
  }
  if (std::count(axes.begin(), axes.end(), true) == 0) fail("no axis selected");
}

Eigen::Vector3d VehicleModel::AngularAcceleration(const Eigen::Vector3d& w, const Eigen::Vector4d& speed,
                                                  const Eigen::Vector4d& speed_rate) const {
  const Eigen::Vector4d squared = speed.cwiseProduct(speed);
  double net = 0.0;
  for (int i = 0; i < 4; ++i) net += spin_directions[static_cast<std::size_t>(i)] * speed[i];
  Eigen::Vector3d a = effectiveness_rad_s2_per_rad2_s2 * squared + offset_rad_s2 - speed.sum() * rotor_damping.cwiseProduct(w);
  Eigen::Matrix<double, 6, 1> products;
  products << w[0] * w[0], w[1] * w[1], w[2] * w[2], w[1] * w[2], w[2] * w[0], w[0] * w[1];
  a += gyroscopic * products;
  a[0] -= rotor_inertia_ratio_x * net * w[1];
  a[1] += rotor_inertia_ratio_y * net * w[0];
  a[2] += yaw_rotor_acceleration.dot(speed_rate);
  return a;
}

namespace {

// The name and unit of every parameter, what no log can determine, and the filters' note.
void NameVehicleParameters(VehicleIdentificationSummary& s, const VehicleIdentificationOptions& o,
                           const VehicleLog& log) {
  const char* axis_names[3] = {"roll", "pitch", "yaw"};
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i < 4; ++i) {
      s.effectiveness[a][i] = MakeParameter(Format("G1 %s, rotor %d", axis_names[a], i), "rad/s^2 per (rad/s)^2");
    }
    s.offset_rad_s2[a] = MakeParameter(Format("offset %s", axis_names[a]), "rad/s^2");
  }
  for (int i = 0; i < 4; ++i) {
    s.yaw_rotor_acceleration[i] = MakeParameter(Format("G2 yaw, rotor %d", i), "rad/s^2 per rad/s^2");
    s.specific_thrust[i] =
        MakeParameter(o.shared_thrust ? std::string("c_T/m, all rotors") : Format("c_T/m, rotor %d", i), "m/s^2 per (rad/s)^2");
  }
  s.gyroscopic_inertia_ratio = {MakeParameter("k_x = (J_y - J_z)/J_x", "1"), MakeParameter("k_y = (J_z - J_x)/J_y", "1"),
                                MakeParameter("k_z = (J_x - J_y)/J_z", "1")};
  s.inertia_ratio = {MakeParameter("J_y/J_x", "1"), MakeParameter("J_z/J_x", "1"),
                     MakeParameter("J_xy/J_x (tensor element)", "1"), MakeParameter("J_xz/J_x (tensor element)", "1"),
                     MakeParameter("J_yz/J_x (tensor element)", "1")};
  s.rotor_inertia_ratio = {MakeParameter("J_r/J_x", "1"), MakeParameter("J_r/J_y", "1")};
  for (int a = 0; a < 3; ++a) s.rotor_damping[a] = MakeParameter(Format("rotor damping %s", axis_names[a]), "rad/s^2 per (rad/s)^2");
  s.specific_force_offset_m_s2 = MakeParameter("offset thrust (accelerometer z)", "m/s^2");
  s.imu_position_B_m = {MakeParameter("accelerometer position x", "m"), MakeParameter("accelerometer position y", "m"),
                        MakeParameter("accelerometer position z", "m")};
  s.rotor_delay_s = MakeParameter("rotor-speed delay behind the gyro", "s");
  s.not_determined_by_any_log = {
      "the inertia J_x, J_y, J_z: the log gives accelerations per Omega^2 (c_T/J times an arm), never a torque; with "
      "a known mass m, c_T = m (c_T/m), and with the arm lengths J_x = y_i c_T / G1_roll,i",
      "the mass m and c_T alone: only their ratio c_T/m (a specific force per Omega^2)",
      "c_Q alone: only c_Q/J_z (the yaw effectiveness)",
      "J_r alone: only J_r/J_z (G2) and J_r/J_x, J_r/J_y (the rotors' gyroscopic term)",
      "the rotor positions: only y_i c_T/J_x and x_i c_T/J_y (their ratios across rotors follow)",
      "the motor lag and delay from command to speed: not used here (rotor speeds are measured; see IdentifyMotor)"};
  s.notes.push_back(Format("filters: the regressors pass the gyro's PT1 at %g Hz (its delay 1/(2 pi f_c) = %.2f ms stays "
                           "out of the estimates), then every signal a 2nd-order Butterworth at %g Hz, then central "
                           "differences for the derivatives and (x- + 2x + x+)/4 for the rest",
                           log.gyro_lowpass_cutoff_hz, 1e3 * s.gyro_lowpass_delay_s, o.derivative_cutoff_hz));
}

// The rows of the log the equations use: inside [start_s, end_s], after the filters settle, and far enough
// from both ends for the rotor-delay search.
std::vector<int> WindowRows(const VehicleLog& log, const VehicleIdentificationOptions& o, double dt, const Biquad& h,
                            VehicleIdentificationSummary& s) {
  const int n = static_cast<int>(log.time_s.size());
  const int settle = SettlingSamples(h) + static_cast<int>(std::ceil(5.0 * s.gyro_lowpass_delay_s / dt));
  const int delay_margin = o.fit_rotor_delay ? static_cast<int>(std::ceil(o.rotor_delay_max_s / dt)) + 1 : 0;
  int first = n, last = -1;
  for (int k = 0; k < n; ++k) {
    const double t = log.time_s[static_cast<std::size_t>(k)];
    if (t >= o.start_s && t <= o.end_s) {
      first = std::min(first, k);
      last = std::max(last, k);
    }
  }
  if (last < 0) throw std::invalid_argument("vehicle identification: no sample in the window");
  const int begin = std::max({first + settle, 1, delay_margin});
  const int end = std::min({last, n - 2 - delay_margin});
  std::vector<int> rows;
  for (int k = begin; k <= end; ++k) rows.push_back(k);
  if (rows.size() < 60) {
    throw std::invalid_argument(Format("vehicle identification: %zu samples in the window after the filters settle "
                                       "(%d samples), need at least 60",
                                       rows.size(), settle));
  }
  s.window_start_s = log.time_s[static_cast<std::size_t>(rows.front())];
  s.window_end_s = log.time_s[static_cast<std::size_t>(rows.back())];
  s.notes.push_back(Format("window %.4f .. %.4f s (%zu samples); the first %d samples of the asked window are the "
                           "filters' settling",
                           s.window_start_s, s.window_end_s, rows.size(), settle));
  return rows;
}

// a·b·sign, sample by sample.
Series Product(const Series& a, const Series& b, double sign) {
  Series p(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) p[k] = sign * a[k] * b[k];
  return p;
}

// The log's signals through the regressors' filters: the gyro's PT1 on the rotor speeds and the specific force
// (so that the gyro's delay stays out of the estimates), then every signal a 2nd-order Butterworth, then central
// differences for the derivatives and (x- + 2x + x+)/4 for the rest.
struct FilteredSignals {
  Biquad h;
  double dt = 0.0;
  double gyro_cutoff_hz = 0.0;
  int n = 0;
  std::array<Series, 3> gyro;  // the measured body rates p, q, r (unfiltered)
  std::array<Series, 4> speed_pt1, squared_smooth, rate_smooth;  // Ω_i through the PT1; Ω_i², Ω̇_i filtered
  Series ones, speed_sum;                                        // 1; Σ Ω_i through the PT1
  // The six products of rates (p², q², r², q r, r p, p q), filtered like every regressor; the diagonal model's
  // ω_b ω_c are the last three.
  std::array<Series, 6> products;
  std::array<Series, 3> rate_pairs;

  [[nodiscard]] Series Smooth(const Series& x) const { return Average3(Lowpass(x, h)); }
  [[nodiscard]] Series Derive(const Series& x) const { return CentralDifference(Lowpass(x, h), dt); }
};

FilteredSignals FilterSignals(const VehicleLog& log, const Biquad& h, double dt) {
  FilteredSignals f;
  f.h = h;
  f.dt = dt;
  f.gyro_cutoff_hz = log.gyro_lowpass_cutoff_hz;
  const int n = f.n = static_cast<int>(log.time_s.size());
  const double fc = f.gyro_cutoff_hz;
  for (int a = 0; a < 3; ++a) {
    f.gyro[a].resize(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) f.gyro[a][static_cast<std::size_t>(k)] = log.gyro_B_rad_s[static_cast<std::size_t>(k)][a];
  }
  for (int i = 0; i < 4; ++i) {
    Series speed(static_cast<std::size_t>(n)), squared(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      const double w = log.rotor_speed_rad_s[static_cast<std::size_t>(k)][i];
      speed[static_cast<std::size_t>(k)] = w;
      squared[static_cast<std::size_t>(k)] = w * w;
    }
    f.speed_pt1[i] = Pt1(speed, fc, dt);
    f.squared_smooth[i] = f.Smooth(Pt1(squared, fc, dt));
    f.rate_smooth[i] = f.Derive(f.speed_pt1[i]);
  }
  f.ones.assign(static_cast<std::size_t>(n), 1.0);
  f.speed_sum.assign(static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < n; ++k) f.speed_sum[static_cast<std::size_t>(k)] += f.speed_pt1[i][static_cast<std::size_t>(k)];
  }
  const std::array<Series, 3>& y = f.gyro;
  f.products = {f.Smooth(Product(y[0], y[0], 1.0)), f.Smooth(Product(y[1], y[1], 1.0)), f.Smooth(Product(y[2], y[2], 1.0)),
                f.Smooth(Product(y[1], y[2], 1.0)), f.Smooth(Product(y[2], y[0], 1.0)), f.Smooth(Product(y[0], y[1], 1.0))};
  f.rate_pairs = {f.products[3], f.products[4], f.products[5]};
  return f;
}

// Which rotors move in the window: one that does not determines nothing (its Ω² is a constant, its Ω̇
// telemetry noise), and its parameters say why.
struct RotorExcitation {
  std::array<bool, 4> excited = {true, true, true, true};
  std::array<std::string, 4> why;
};

RotorExcitation ExcitationOfRotors(const FilteredSignals& f, const std::vector<int>& rows,
                                   const VehicleIdentificationOptions& o, VehicleIdentificationSummary& s) {
  RotorExcitation x;
  for (int i = 0; i < 4; ++i) {
    const Series filtered = f.Smooth(f.speed_pt1[i]);
    double lo = INFINITY, hi = -INFINITY, mean = 0.0;
    for (int k : rows) {
      lo = std::min(lo, filtered[static_cast<std::size_t>(k)]);
      hi = std::max(hi, filtered[static_cast<std::size_t>(k)]);
      mean += filtered[static_cast<std::size_t>(k)] / static_cast<double>(rows.size());
    }
    s.rotor_speed_range_rad_s[i] = hi - lo;
    s.rotor_speed_mean_rad_s[i] = mean;
    if (hi - lo < o.min_rotor_speed_variation * std::fabs(mean)) {
      x.excited[i] = false;
      x.why[i] = Format("not excited: rotor %d's speed varies by only %.0f rad/s (%.1f %% of its mean %.0f rad/s) over the "
                            "window, under min_rotor_speed_variation = %.0f %%",
                            i, hi - lo, 100.0 * (hi - lo) / std::max(std::fabs(mean), 1e-9), mean, 100.0 * o.min_rotor_speed_variation);
      s.notes.push_back(x.why[i]);
    }
  }
  return x;
}

// The rotors' spin directions: as given, else from the signs of the yaw effectiveness (a rotor's drag torque
// pushes the body against its spin), else unknown (all 0).
std::array<int, 4> RotorSpinDirections(const Equation& yaw, const std::vector<int>& rows, int n,
                                       const VehicleIdentificationOptions& o, VehicleIdentificationSummary& s) {
  std::array<int, 4> spins = o.spin_directions;
  const bool spins_given = std::all_of(spins.begin(), spins.end(), [](int v) { return v != 0; });
  if (!spins_given) spins = {0, 0, 0, 0};
  if (!spins_given && o.fit_rotor_gyroscopic && o.axes[2]) {
    // Least squares at τ = 0: a rotor's drag torque pushes the body against its spin, G1_yaw,i = −s_i c_Q/J_z.
    const Equation& e = yaw;
    const Eigen::MatrixXd a = Design(e, e.kept, rows, 0.0, n);
    Eigen::VectorXd x;
    const double sse = SolveLeastSquares(a, Lhs(e, rows), x);
    const double variance = sse / std::max(1.0, static_cast<double>(rows.size()) - static_cast<double>(e.kept.size()));
    const Eigen::MatrixXd normal = a.transpose() * a;
    const Eigen::MatrixXd inverse = normal.ldlt().solve(Eigen::MatrixXd::Identity(normal.rows(), normal.cols()));
    std::array<int, 4> inferred = {0, 0, 0, 0};
    for (std::size_t j = 0; j < e.kept.size(); ++j) {
      const auto jj = static_cast<Eigen::Index>(j);
      for (int i = 0; i < 4; ++i) {
        if (e.columns[static_cast<std::size_t>(e.kept[j])].target != &s.effectiveness[2][i]) continue;
        // Ten white-noise standard errors: the filtered residuals are correlated, so be generous.
        const double se = std::sqrt(std::max(0.0, variance * inverse(jj, jj)));
        if (std::fabs(x[jj]) > 10.0 * se) inferred[i] = x[jj] > 0.0 ? -1 : 1;
      }
    }
    // A quadrotor balances its spins, two each way: three signed rotors tell the fourth.
    const int unknown = static_cast<int>(std::count(inferred.begin(), inferred.end(), 0));
    const int sum = std::accumulate(inferred.begin(), inferred.end(), 0);
    if (unknown == 1 && std::abs(sum) == 1) {
      for (int& v : inferred) {
        if (v == 0) v = -sum;
      }
      s.notes.push_back("one rotor's spin from the other three (two spin each way)");
    }
    if (std::all_of(inferred.begin(), inferred.end(), [](int v) { return v != 0; }) &&
        std::accumulate(inferred.begin(), inferred.end(), 0) == 0) {
      spins = inferred;
      s.notes.push_back(Format("spins inferred from the yaw effectiveness (s_i = -sign G1_yaw,i): %+d %+d %+d %+d", spins[0],
                               spins[1], spins[2], spins[3]));
    } else {
      s.notes.push_back("spins not inferable (a rotor's yaw effectiveness is not clearly signed): no rotor gyroscopic term");
    }
  }
  return spins;
}

// One regressor of an equation: its values over the log, whether it is read at t + τ (a rotor's), where its
// estimate goes, whether it may be dropped as undetermined, its gyroscopic axis and its rotor.
void AddColumn(Equation& e, Series values, bool rotor, VehicleParameter* target, bool droppable = true, int gyro = -1,
               int rotor_index = -1) {
  Column c;
  c.rotor_index = rotor_index;
  c.values = std::move(values);
  c.rotor = rotor;
  c.target = target;
  c.droppable = droppable;
  c.gyro_axis = gyro;
  e.columns.push_back(std::move(c));
}

// An equation made ready to fit: the columns of unexcited rotors removed (their parameters say why), every
// column's RMS scale over the window, the determined columns kept.
void PrepareEquation(Equation& e, const std::vector<int>& rows, int n, const RotorExcitation& excitation,
                     double min_independent_excitation) {
  for (std::size_t j = 0; j < e.columns.size();) {
    const Column& c = e.columns[j];
    if (c.rotor_index >= 0 && !excitation.excited[static_cast<std::size_t>(c.rotor_index)]) {
      c.target->determined = false;
      c.target->estimate = Estimate{};
      c.target->why_not = excitation.why[static_cast<std::size_t>(c.rotor_index)];
      e.columns.erase(e.columns.begin() + static_cast<std::ptrdiff_t>(j));
    } else {
      ++j;
    }
  }
  for (Column& c : e.columns) {
    double sum = 0.0;
    for (int k : rows) sum += c.values[static_cast<std::size_t>(k)] * c.values[static_cast<std::size_t>(k)];
    c.scale = sum > 0.0 ? std::sqrt(sum / static_cast<double>(rows.size())) : 1.0;
  }
  SelectDetermined(e, rows, n, min_independent_excitation);
  e.active = true;
}

// The four equations (roll, pitch, yaw: body angular accelerations; thrust: the accelerometer's z) with the
// regressors the options ask for, each prepared to fit. Yaw first: its effectiveness tells the spins.
struct VehicleEquations {
  std::array<Equation, 4> eq;
  bool use_rotor_gyro = false;  // the rotors' gyroscopic term is fitted (their spins are known)
  bool have_force = false;      // the log has the accelerometer
};

VehicleEquations BuildEquations(const VehicleLog& log, const VehicleIdentificationOptions& o, const FilteredSignals& f,
                                const std::vector<int>& rows, VehicleIdentificationSummary& s) {
  const int n = f.n;
  VehicleEquations built;
  for (int a = 0; a < 4; ++a) {
    built.eq[a].axis = static_cast<VehicleAxis>(a);
    built.eq[a].fit = &s.axes[a];
  }
  const RotorExcitation excitation = ExcitationOfRotors(f, rows, o, s);

  // --- yaw first: its effectiveness tells the spins
  if (o.axes[2]) {
    Equation& e = built.eq[2];
    e.lhs = f.Derive(f.gyro[2]);
    for (int i = 0; i < 4; ++i) AddColumn(e, f.squared_smooth[i], true, &s.effectiveness[2][i], true, -1, i);
    if (o.fit_rotor_acceleration) {
      for (int i = 0; i < 4; ++i) AddColumn(e, f.rate_smooth[i], true, &s.yaw_rotor_acceleration[i], true, -1, i);
    }
    if (o.fit_gyroscopic) AddColumn(e, f.rate_pairs[2], false, &s.gyroscopic_inertia_ratio[2], true, 2);
    if (o.fit_rotor_damping) AddColumn(e, f.Smooth(Product(f.speed_sum, f.gyro[2], -1.0)), false, &s.rotor_damping[2]);
    if (o.fit_offsets) AddColumn(e, f.ones, false, &s.offset_rad_s2[2], false);
    PrepareEquation(e, rows, n, excitation, o.min_independent_excitation);
  }
  const std::array<int, 4> spins = RotorSpinDirections(built.eq[2], rows, n, o, s);
  s.spin_directions = spins;
  built.use_rotor_gyro = o.fit_rotor_gyroscopic && std::all_of(spins.begin(), spins.end(), [](int v) { return v != 0; });
  Series net_pt1(static_cast<std::size_t>(n), 0.0);
  if (built.use_rotor_gyro) {
    for (int i = 0; i < 4; ++i) {
      for (int k = 0; k < n; ++k) net_pt1[static_cast<std::size_t>(k)] += spins[i] * f.speed_pt1[i][static_cast<std::size_t>(k)];
    }
  }
  // --- roll and pitch
  for (int a = 0; a < 2; ++a) {
    if (!o.axes[a]) continue;
    Equation& e = built.eq[a];
    e.lhs = f.Derive(f.gyro[a]);
    for (int i = 0; i < 4; ++i) AddColumn(e, f.squared_smooth[i], true, &s.effectiveness[a][i], true, -1, i);
    if (o.fit_gyroscopic) AddColumn(e, f.rate_pairs[a], false, &s.gyroscopic_inertia_ratio[a], true, a);
    // roll: −(J_r/J_x) Ω_r q; pitch: +(J_r/J_y) Ω_r p
    if (built.use_rotor_gyro) AddColumn(e, f.Smooth(Product(net_pt1, f.gyro[a == 0 ? 1 : 0], a == 0 ? -1.0 : 1.0)), false, &s.rotor_inertia_ratio[a]);
    if (o.fit_rotor_damping) AddColumn(e, f.Smooth(Product(f.speed_sum, f.gyro[a], -1.0)), false, &s.rotor_damping[a]);
    if (o.fit_offsets) AddColumn(e, f.ones, false, &s.offset_rad_s2[a], false);
    PrepareEquation(e, rows, n, excitation, o.min_independent_excitation);
  }
  // --- thrust: f_z = Σ (c_T/m)_i Ω_i² + (ω̇ × r + ω × (ω × r))_z + b
  built.have_force = log.specific_force_B_m_s2.size() == static_cast<std::size_t>(n);
  if (o.axes[3] && built.have_force) {
    Equation& e = built.eq[3];
    Series force(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) force[static_cast<std::size_t>(k)] = log.specific_force_B_m_s2[static_cast<std::size_t>(k)][2];
    e.lhs = f.Smooth(Pt1(force, f.gyro_cutoff_hz, f.dt));
    if (o.shared_thrust) {
      Series sum(static_cast<std::size_t>(n), 0.0);
      for (int i = 0; i < 4; ++i) {
        for (int k = 0; k < n; ++k) sum[static_cast<std::size_t>(k)] += f.squared_smooth[i][static_cast<std::size_t>(k)];
      }
      AddColumn(e, sum, true, &s.specific_thrust[0]);
    } else {
      for (int i = 0; i < 4; ++i) AddColumn(e, f.squared_smooth[i], true, &s.specific_thrust[i], true, -1, i);
    }
    if (o.fit_imu_position) {
      // r_x: ω_z ω_x − ω̇_y;  r_y: ω_z ω_y + ω̇_x;  r_z: −(ω_x² + ω_y²)
      const Series dx = f.Derive(f.gyro[0]), dy = f.Derive(f.gyro[1]);
      Series rx = f.rate_pairs[1], ry = f.Smooth(Product(f.gyro[2], f.gyro[1], 1.0)), sq(static_cast<std::size_t>(n));
      for (std::size_t k = 0; k < rx.size(); ++k) {
        rx[k] -= dy[k];
        ry[k] += dx[k];
        sq[k] = -(f.gyro[0][k] * f.gyro[0][k] + f.gyro[1][k] * f.gyro[1][k]);
      }
      AddColumn(e, rx, false, &s.imu_position_B_m[0]);
      AddColumn(e, ry, false, &s.imu_position_B_m[1]);
      AddColumn(e, f.Smooth(sq), false, &s.imu_position_B_m[2]);
    }
    if (o.fit_offsets) AddColumn(e, f.ones, false, &s.specific_force_offset_m_s2, false);
    PrepareEquation(e, rows, n, excitation, o.min_independent_excitation);
  } else if (o.axes[3]) {
    s.axes[3].message = "no accelerometer in the log";
  }
  return built;
}

// Every parameter the options leave out says so (and why), rather than showing an empty estimate.
void MarkNotAsked(VehicleIdentificationSummary& s, const VehicleIdentificationOptions& o, const VehicleEquations& equations) {
  const char* axis_names[3] = {"roll", "pitch", "yaw"};
  for (int a = 0; a < 3; ++a) {
    const std::string off = Format("the %s equation is not fitted (options)", axis_names[a]);
    if (!equations.eq[a].active) {
      for (auto& p : s.effectiveness[a]) NotAsked(p, off);
      NotAsked(s.offset_rad_s2[a], off);
      NotAsked(s.gyroscopic_inertia_ratio[a], off);
    }
    if (!o.fit_offsets) NotAsked(s.offset_rad_s2[a], "not fitted (fit_offsets = false)");
    if (!equations.eq[a].active) NotAsked(s.rotor_damping[a], off);
    if (!o.fit_rotor_damping) NotAsked(s.rotor_damping[a], "not fitted (fit_rotor_damping = false)");
    if (!o.fit_gyroscopic) NotAsked(s.gyroscopic_inertia_ratio[a], "not fitted (fit_gyroscopic = false)");
  }
  for (int a = 0; a < 2; ++a) {
    if (!equations.eq[a].active) NotAsked(s.rotor_inertia_ratio[a], Format("the %s equation is not fitted (options)", axis_names[a]));
    if (!o.fit_rotor_gyroscopic) NotAsked(s.rotor_inertia_ratio[a], "not fitted (fit_rotor_gyroscopic = false)");
    if (!equations.use_rotor_gyro) NotAsked(s.rotor_inertia_ratio[a], "not fitted: the rotors' spin directions are unknown");
  }
  for (auto& p : s.yaw_rotor_acceleration) {
    if (!equations.eq[2].active) NotAsked(p, "the yaw equation is not fitted (options)");
    if (!o.fit_rotor_acceleration) NotAsked(p, "not fitted (fit_rotor_acceleration = false)");
  }
  if (!equations.eq[3].active) {
    const std::string off = equations.have_force ? "the thrust equation is not fitted (options)" : "no accelerometer in the log";
    for (auto& p : s.specific_thrust) NotAsked(p, off);
    NotAsked(s.specific_force_offset_m_s2, off);
    for (auto& p : s.imu_position_B_m) NotAsked(p, off);
  }
  if (!o.fit_imu_position) {
    for (auto& p : s.imu_position_B_m) NotAsked(p, "not fitted (fit_imu_position = false)");
  }
  if (!o.fit_offsets) NotAsked(s.specific_force_offset_m_s2, "not fitted (fit_offsets = false)");
  if (o.shared_thrust) {
    for (int i = 1; i < 4; ++i) NotAsked(s.specific_thrust[i], "shared_thrust: see rotor 0");
  }
}

// Where the fit starts: each active equation's left-hand side over the window, the rotor delay of the best of
// a grid one sample apart (least squares with free gyroscopic k at each), and with two or more gyroscopic
// regressors excited the rigid-body inertia ratios from the free k. Sets each equation's noise (whitening σ),
// its free columns and their start coefficients.
struct StartPoint {
  std::vector<Eigen::VectorXd> lhs;
  double best_shift = 0.0;  // [samples]
  bool rigid = false;       // the gyroscopic terms as −J̃⁻¹(ω × J̃ω) of shared inertia ratios
  int ratio_count = 0;      // 2 (J_y/J_x, J_z/J_x) or 5 (with the products of inertia)
  std::array<double, 5> ratios = {0.0, 0.0, 0.0, 0.0, 0.0};
};

StartPoint StartFromLeastSquares(const std::vector<Equation*>& active, const std::vector<int>& rows, int n, double dt,
                                 bool fit_delay, const std::array<Series, 6>& products,
                                 const VehicleIdentificationOptions& o, VehicleIdentificationSummary& s) {
  StartPoint start;
  std::vector<Eigen::VectorXd>& lhs = start.lhs;
  lhs.resize(active.size());
  for (std::size_t e = 0; e < active.size(); ++e) lhs[e] = Lhs(*active[e], rows);
  auto solve_all = [&](double shift, std::vector<Eigen::VectorXd>& x, std::vector<double>& sse) {
    for (std::size_t e = 0; e < active.size(); ++e) {
      sse[e] = SolveLeastSquares(Design(*active[e], active[e]->kept, rows, shift, n), lhs[e], x[e]);
    }
  };
  std::vector<Eigen::VectorXd> x(active.size());
  std::vector<double> sse0(active.size()), sse(active.size());
  solve_all(0.0, x, sse0);
  double& best_shift = start.best_shift;
  if (fit_delay) {
    // The axes' costs are made comparable by each one's SSE at τ = 0.
    const int steps = static_cast<int>(std::floor(o.rotor_delay_max_s / dt));
    double best = INFINITY;
    for (int m = -steps; m <= steps; ++m) {
      solve_all(m, x, sse);
      double total = 0.0;
      for (std::size_t e = 0; e < active.size(); ++e) total += sse[e] / std::max(sse0[e], 1e-300);
      if (total < best) best = total, best_shift = m;
    }
  }
  solve_all(best_shift, x, sse);
  // Rigid-body k: the ratios need at least two excited gyroscopic columns.
  std::vector<int> gyro_axes;
  std::vector<double> gyro_k, gyro_se;
  for (std::size_t e = 0; e < active.size(); ++e) {
    Equation& q = *active[e];
    const Eigen::MatrixXd a = Design(q, q.kept, rows, best_shift, n);
    const Eigen::VectorXd r = lhs[e] - a * x[e];
    q.sigma = 1.4826 * MedianAbs(std::vector<double>(r.data(), r.data() + r.size()));
    if (!(q.sigma > 0.0)) q.sigma = std::max(1e-12, std::sqrt(r.squaredNorm() / static_cast<double>(r.size())));
    const Eigen::MatrixXd inverse = (a.transpose() * a).ldlt().solve(Eigen::MatrixXd::Identity(a.cols(), a.cols()));
    for (std::size_t j = 0; j < q.kept.size(); ++j) {
      const Column& c = q.columns[static_cast<std::size_t>(q.kept[j])];
      if (c.gyro_axis < 0) continue;
      const auto jj = static_cast<Eigen::Index>(j);
      gyro_axes.push_back(c.gyro_axis);
      gyro_k.push_back(x[e][jj] / c.scale);
      gyro_se.push_back(std::max(1e-9, q.sigma * std::sqrt(std::max(0.0, inverse(jj, jj))) / c.scale));
    }
  }
  const bool rigid = start.rigid = o.fit_gyroscopic && o.rigid_body_gyroscopic && gyro_axes.size() >= 2;
  const int ratio_count = start.ratio_count = rigid ? (o.fit_inertia_products && gyro_axes.size() == 3 ? 5 : 2) : 0;
  std::array<double, 5>& ratios = start.ratios;
  if (rigid) {
    const std::array<double, 2> diagonal = RatiosFromK(gyro_axes, gyro_k, gyro_se);
    ratios[0] = diagonal[0];
    ratios[1] = diagonal[1];
    if (o.fit_inertia_products && ratio_count == 2) {
      s.notes.push_back("products of inertia: not all three gyroscopic regressors are excited, so J is taken diagonal");
    }
  } else if (o.fit_gyroscopic && o.rigid_body_gyroscopic) {
    s.notes.push_back("rigid-body k: fewer than two gyroscopic regressors are excited, so the k are free");
  }
  for (std::size_t e = 0; e < active.size(); ++e) {
    Equation& q = *active[e];
    q.free.clear();
    q.theta.clear();
    for (std::size_t j = 0; j < q.kept.size(); ++j) {
      const int column = q.kept[j];
      if (rigid && q.columns[static_cast<std::size_t>(column)].gyro_axis >= 0) {
        q.rigid = column;
        q.products = &products;
        q.ratios = ratio_count;
        continue;
      }
      q.free.push_back(column);
      q.theta.push_back(x[e][static_cast<Eigen::Index>(j)]);
    }
  }
  return start;
}

// Each equation's residuals at the fit and what they say (RMSE, R², noise, outliers, lag-1 correlation, the size
// of the gyroscopic terms), into its VehicleAxisFit; returned: their count, the robust loss of the whitened
// residuals and the whitened residuals themselves (for the decorrelation lag).
struct ResidualSummary {
  int total = 0;
  double robust_sum = 0.0;
  std::vector<Series> whitened;
};

ResidualSummary SummariseResiduals(const std::vector<Equation*>& active, const std::vector<Eigen::VectorXd>& lhs,
                                   const std::vector<int>& rows, int n, double shift,
                                   const std::array<double, 5>& ratios, int ratio_count,
                                   const std::array<Series, 6>& products, const VehicleIdentificationOptions& o,
                                   VehicleIdentificationSummary& s) {
  ResidualSummary out;
  for (std::size_t e = 0; e < active.size(); ++e) {
    Equation& q = *active[e];
    VehicleAxisFit& fit = *q.fit;
    fit.parameters = static_cast<int>(q.kept.size());
    const Eigen::MatrixXd a = Design(q, q.free, rows, shift, n);
    Eigen::VectorXd model = Eigen::VectorXd::Zero(lhs[e].size());
    if (!q.free.empty()) model += a * Eigen::Map<const Eigen::VectorXd>(q.theta.data(), static_cast<Eigen::Index>(q.theta.size()));
    Eigen::VectorXd gyroscopic = Eigen::VectorXd::Zero(lhs[e].size());
    if (q.rigid >= 0) {
      double k[6];
      GyroscopicRow(q.columns[static_cast<std::size_t>(q.rigid)].gyro_axis, ratios.data(), ratio_count == 5, k);
      for (std::size_t r = 0; r < rows.size(); ++r) {
        for (int m = 0; m < 6; ++m) {
          gyroscopic[static_cast<Eigen::Index>(r)] += k[m] * products[static_cast<std::size_t>(m)][static_cast<std::size_t>(rows[r])];
        }
      }
      model += gyroscopic;
    }
    const Eigen::VectorXd r = lhs[e] - model;
    const double mean = lhs[e].mean();
    double sst = 0.0, lag = 0.0;
    Series whitened(static_cast<std::size_t>(r.size()));
    for (Eigen::Index k = 0; k < r.size(); ++k) {
      sst += (lhs[e][k] - mean) * (lhs[e][k] - mean);
      if (k > 0) lag += r[k] * r[k - 1];
      const double w = r[k] / q.sigma;
      whitened[static_cast<std::size_t>(k)] = w;
      out.robust_sum += RobustValue(w, o.loss, o.loss_scale_sigmas);
      if (std::fabs(w) > o.loss_scale_sigmas) ++fit.outliers;
    }
    out.whitened.push_back(std::move(whitened));
    out.total += static_cast<int>(r.size());
    const double sse_e = r.squaredNorm(), count = static_cast<double>(r.size());
    fit.signal_rms = std::sqrt(sst / count);
    fit.rmse = std::sqrt(sse_e / count);
    fit.r_squared = sst > 0.0 ? 1.0 - sse_e / sst : 0.0;
    fit.noise = 1.4826 * MedianAbs(std::vector<double>(r.data(), r.data() + r.size()));
    fit.residual_correlation = sse_e > 0.0 ? lag / sse_e : 0.0;
    // The size of the gyroscopic terms over the window (does ω × Jω matter on this log?).
    for (std::size_t j = 0; j < q.free.size(); ++j) {
      const Column& c = q.columns[static_cast<std::size_t>(q.free[j])];
      const double rms = std::fabs(q.theta[j]) * a.col(static_cast<Eigen::Index>(j)).norm() / std::sqrt(count);
      if (c.gyro_axis >= 0) fit.gyroscopic_rms = rms;
      if (static_cast<int>(q.axis) < 2 && c.target == &s.rotor_inertia_ratio[static_cast<int>(q.axis)]) fit.rotor_gyroscopic_rms = rms;
    }
    if (q.rigid >= 0) fit.gyroscopic_rms = gyroscopic.norm() / std::sqrt(count);
  }
  return out;
}

// The covariance's meat under the filter model: white measurement noise through each equation's known filter
// chain F, so the residuals' covariance is σ² F Fᵀ and the meat is Σ_e σ_e² JᵀF FᵀJ exactly, with σ_e² from the
// residuals net of what the fit absorbs (tr(F Fᵀ) − tr(P F Fᵀ)).
Eigen::MatrixXd FilterModelMeat(const std::vector<Equation*>& active,
                                const std::vector<Eigen::MatrixXd>& equation_jacobian,
                                const std::vector<Eigen::VectorXd>& equation_residual, const std::vector<int>& rows,
                                int n, int p, const Biquad& h, double fc, double dt) {
  Eigen::MatrixXd meat = Eigen::MatrixXd::Zero(p, p);
  for (std::size_t e = 0; e < active.size(); ++e) {
    const bool force = active[e]->axis == VehicleAxis::kThrust;
    auto transpose = [&](const Series& v) {
      return force ? ForceNoiseTranspose(v, h, fc, dt) : GyroNoiseTranspose(v, h, dt);
    };
    // Energy of F's impulse response: tr(F Fᵀ) per row.
    Series impulse(static_cast<std::size_t>(std::min(n, 4000)), 0.0);
    impulse[impulse.size() / 2] = 1.0;
    const Series column_of_f = transpose(impulse);  // a row of F, reversed: same energy
    double energy = 0.0;
    for (double v : column_of_f) energy += v * v;
    const Eigen::MatrixXd& je = equation_jacobian[e];
    std::vector<int> used;
    for (int i = 0; i < p; ++i) {
      if (je.col(i).squaredNorm() > 0.0) used.push_back(i);
    }
    if (used.empty()) continue;
    Eigen::MatrixXd g(n, static_cast<Eigen::Index>(used.size()));
    for (std::size_t j = 0; j < used.size(); ++j) {
      Series v(static_cast<std::size_t>(n), 0.0);
      for (std::size_t r = 0; r < rows.size(); ++r) v[static_cast<std::size_t>(rows[r])] = je(static_cast<Eigen::Index>(r), used[j]);
      const Series t = transpose(v);
      g.col(static_cast<Eigen::Index>(j)) = Eigen::Map<const Eigen::VectorXd>(t.data(), n);
    }
    Eigen::MatrixXd jj(je.rows(), static_cast<Eigen::Index>(used.size()));
    for (std::size_t j = 0; j < used.size(); ++j) jj.col(static_cast<Eigen::Index>(j)) = je.col(used[j]);
    const Eigen::MatrixXd gg = g.transpose() * g;
    const Eigen::MatrixXd normal_e = jj.transpose() * jj;
    const double absorbed = normal_e.completeOrthogonalDecomposition().solve(gg).trace();
    const double free_energy = static_cast<double>(rows.size()) * energy - absorbed;
    const double variance = free_energy > 0.0 ? equation_residual[e].squaredNorm() / free_energy : INFINITY;
    for (std::size_t a = 0; a < used.size(); ++a) {
      for (std::size_t b = 0; b < used.size(); ++b) {
        meat(used[a], used[b]) += variance * gg(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
      }
    }
  }
  return meat;
}

// ceres::Covariance of the fitted parameter blocks, assembled into one matrix in the blocks' order (the
// sandwich's bread); false when Ceres cannot compute it.
bool CeresBread(ceres::Problem& problem, const std::vector<double*>& blocks, Eigen::MatrixXd& bread) {
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::SPARSE_QR;
  co.num_threads = 1;
  co.apply_loss_function = true;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    for (std::size_t j = i; j < blocks.size(); ++j) pairs.emplace_back(blocks[i], blocks[j]);
  }
  bool ok = cov.Compute(pairs, &problem);
  std::vector<int> start(blocks.size()), size(blocks.size());
  for (std::size_t i = 0, at = 0; i < blocks.size(); ++i) {
    start[i] = static_cast<int>(at);
    size[i] = problem.ParameterBlockSize(blocks[i]);
    at += static_cast<std::size_t>(size[i]);
  }
  for (std::size_t i = 0; i < blocks.size() && ok; ++i) {
    for (std::size_t j = i; j < blocks.size() && ok; ++j) {
      std::vector<double> c(static_cast<std::size_t>(size[i] * size[j]));
      ok = cov.GetCovarianceBlock(blocks[i], blocks[j], c.data());
      for (int u = 0; u < size[i] && ok; ++u) {
        for (int v = 0; v < size[j]; ++v) {
          bread(start[i] + u, start[j] + v) = bread(start[j] + v, start[i] + u) =
              c[static_cast<std::size_t>(u * size[j] + v)];
        }
      }
    }
  }
  return ok;
}

// One fitted coordinate of the covariance: where its estimate goes, and its scale (physical = inside / scale).
struct FitCoordinate {
  VehicleParameter* target;
  double scale;
};

// The inertia ratios and the gyroscopic k with their intervals: fitted ratios give the k by the delta method
// (Jets through GyroscopicRow), or free k_x, k_y give the ratios. `physical` is the covariance in physical units.
void SetInertiaEstimates(bool rigid, int ratio_count, const std::array<double, 5>& ratios, int ratio_coordinate,
                         const std::vector<FitCoordinate>& coordinates, const Eigen::MatrixXd& physical, double t95,
                         bool have_covariance, const VehicleIdentificationOptions& o, VehicleIdentificationSummary& s) {
  const int p = static_cast<int>(coordinates.size());
  auto delta = [&](const std::vector<std::pair<int, double>>& gradient) {
    double v = 0.0;
    for (const auto& [i, gi] : gradient) {
      for (const auto& [j, gj] : gradient) v += gi * physical(i, j) * gj;
    }
    return v;
  };
  if (rigid) {
    for (int i = 0; i < ratio_count; ++i) {
      SetEstimate(s.inertia_ratio[i], ratios[static_cast<std::size_t>(i)], physical(ratio_coordinate + i, ratio_coordinate + i),
                  t95, have_covariance);
    }
    for (int i = ratio_count; i < 5; ++i) {
      NotAsked(s.inertia_ratio[i], o.fit_inertia_products ? "not determined: needs all three gyroscopic regressors"
                                                          : "not fitted (fit_inertia_products = false): J taken diagonal");
    }
    using Jet = ceres::Jet<double, 5>;
    Jet r[5];
    for (int i = 0; i < 5; ++i) r[i] = Jet(ratios[static_cast<std::size_t>(i)], i);
    for (int a = 0; a < 3; ++a) {
      Jet k[6];
      GyroscopicRow(a, r, ratio_count == 5, k);
      for (int m = 0; m < 6; ++m) s.gyroscopic_coefficients(a, m) = k[m].a;
      VehicleParameter& ka = s.gyroscopic_inertia_ratio[a];
      if (!ka.determined && !ka.why_not.empty()) continue;  // not asked, or its regressor not excited
      std::vector<std::pair<int, double>> gradient;
      for (int i = 0; i < ratio_count; ++i) gradient.emplace_back(ratio_coordinate + i, k[3 + a].v[i]);
      ka.why_not.clear();
      SetEstimate(ka, k[3 + a].a, delta(gradient), t95, have_covariance);
    }
  } else {
    // From free k_x, k_y: J_y/J_x = (1 + k_x)/(1 − k_y), J_z/J_x = 1 + (J_y/J_x) k_y.
    int cx = -1, cy = -1;
    for (int i = 0; i < p; ++i) {
      if (coordinates[static_cast<std::size_t>(i)].target == &s.gyroscopic_inertia_ratio[0]) cx = i;
      if (coordinates[static_cast<std::size_t>(i)].target == &s.gyroscopic_inertia_ratio[1]) cy = i;
    }
    const VehicleParameter &kx = s.gyroscopic_inertia_ratio[0], &ky = s.gyroscopic_inertia_ratio[1];
    if (cx >= 0 && cy >= 0 && kx.determined && ky.determined && std::fabs(1.0 - ky.estimate.value) > 1e-9) {
      const double x0 = kx.estimate.value, y0 = ky.estimate.value;
      const double ryx = (1.0 + x0) / (1.0 - y0), rzx = 1.0 + ryx * y0;
      const double dryx_dx = 1.0 / (1.0 - y0), dryx_dy = (1.0 + x0) / ((1.0 - y0) * (1.0 - y0));
      SetEstimate(s.inertia_ratio[0], ryx, delta({{cx, dryx_dx}, {cy, dryx_dy}}), t95, have_covariance);
      SetEstimate(s.inertia_ratio[1], rzx, delta({{cx, y0 * dryx_dx}, {cy, y0 * dryx_dy + ryx}}), t95, have_covariance);
    } else {
      for (auto& r : s.inertia_ratio) NotAsked(r, "not determined: needs k_x and k_y");
    }
    for (int i = 2; i < 5; ++i) NotAsked(s.inertia_ratio[i], "not fitted: needs rigid_body_gyroscopic");
    for (int a = 0; a < 3; ++a) {
      const VehicleParameter& ka = s.gyroscopic_inertia_ratio[a];
      s.gyroscopic_coefficients(a, 3 + a) = ka.determined ? ka.estimate.value : 0.0;
    }
  }
}

// The pairs of determined estimates whose correlation reaches correlated_pair_threshold, strongest first.
void AddCorrelatedPairs(const std::vector<FitCoordinate>& coordinates, const Eigen::MatrixXd& physical,
                        const VehicleIdentificationOptions& o, VehicleIdentificationSummary& s) {
  const int p = static_cast<int>(coordinates.size());
  for (int i = 0; i < p; ++i) {
    for (int j = i + 1; j < p; ++j) {
      const VehicleParameter *a = coordinates[static_cast<std::size_t>(i)].target, *b = coordinates[static_cast<std::size_t>(j)].target;
      if (!a->determined || !b->determined) continue;
      const double rho = physical(i, j) / std::sqrt(physical(i, i) * physical(j, j));
      if (std::fabs(rho) >= o.correlated_pair_threshold) s.correlated.push_back({a->name, b->name, rho});
    }
  }
  std::sort(s.correlated.begin(), s.correlated.end(), [](const CorrelatedPair& p1, const CorrelatedPair& p2) {
    return std::fabs(p1.correlation) > std::fabs(p2.correlation);
  });
}

// The parameters' covariance from the bread: for white residuals the bread scaled by the reduced χ² (the
// whitening σ is only an estimate); with correct_for_correlation the filter model's sandwich, widened where a
// Newey–West estimate is larger and never narrower than white. Each equation's interval inflation (the median
// ratio of its intervals to white ones) goes into its fit.
Eigen::MatrixXd CorrelationCorrectedCovariance(const Eigen::MatrixXd& bread, const Eigen::MatrixXd& gradients,
                                               const std::vector<Eigen::MatrixXd>& equation_jacobian,
                                               const std::vector<Eigen::VectorXd>& equation_residual,
                                               double robust_sum, int dof, const std::vector<Series>& residual_series,
                                               const std::vector<Equation*>& active, const std::vector<int>& rows,
                                               int n, const Biquad& h, double fc, double dt,
                                               const VehicleIdentificationOptions& o, VehicleIdentificationSummary& s) {
  const int p = static_cast<int>(bread.rows());
  // White residuals: the bread scaled by the reduced χ² (the whitening σ is only an estimate).
  const Eigen::MatrixXd white = (robust_sum / dof) * bread;
  Eigen::MatrixXd covariance = white;
  if (o.correct_for_correlation) {
    // Lags: three time constants of the low-pass at least, or twice the lag where the residuals'
    // autocorrelation first drops below 0.1 when that is longer.
    const int max_lags = static_cast<int>(rows.size() / 4);
    const int min_lags = static_cast<int>(std::ceil(3.0 / (o.derivative_cutoff_hz * dt)));
    const int lags = std::clamp(std::max(min_lags, 2 * DecorrelationLag(residual_series, max_lags)), 1, std::max(1, max_lags));
    const Eigen::MatrixXd hac = bread * LongRunCovariance(gradients, lags) * bread;
    // The filter model: white measurement noise through each equation's known filter chain F, so the
    // residuals' covariance is σ² F Fᵀ and Cov = C (Σ_e σ_e² JᵀF FᵀJ) C exactly, with σ_e² from the
    // residuals net of what the fit absorbs (tr(F Fᵀ) − tr(P F Fᵀ)). Where the residuals are not white
    // noise through F (unmodelled dynamics) the Newey–West estimate is the larger one and is kept.
    const Eigen::MatrixXd meat =
        FilterModelMeat(active, equation_jacobian, equation_residual, rows, n, p, h, fc, dt);
    covariance = bread * meat * bread;
    int widened = 0;
    for (int i = 0; i < p; ++i) {  // the larger of the two, and never narrower than white residuals
      const double wanted = std::max({covariance(i, i), hac(i, i), white(i, i)});
      if (!std::isfinite(covariance(i, i)) || !(covariance(i, i) > 0.0)) {
        covariance = hac;
        break;
      }
      if (wanted > covariance(i, i)) {
        const double f = std::sqrt(wanted / covariance(i, i));
        covariance.row(i) *= f;
        covariance.col(i) *= f;
        if (hac(i, i) >= wanted) ++widened;
      }
    }
    s.notes.push_back(Format("intervals: ceres::Covariance in a sandwich with the filters' noise model; %d of %d "
                             "widened to a Newey-West estimate over %d lags (%.0f ms), the residuals being more "
                             "than filtered noise",
                             widened, p, lags, 1e3 * lags * dt));
  }
  int at = 0;
  for (Equation* q : active) {
    if (q->kept.empty() || q->free.empty()) continue;
    std::vector<double> ratio;
    for (std::size_t j = 0; j < q->free.size(); ++j, ++at) ratio.push_back(std::sqrt(covariance(at, at) / white(at, at)));
    std::nth_element(ratio.begin(), ratio.begin() + static_cast<std::ptrdiff_t>(ratio.size() / 2), ratio.end());
    q->fit->interval_inflation = ratio[ratio.size() / 2];
  }
  return covariance;
}

// The Jacobian of the fitted residuals (the loss applied) over `blocks`, summed up as Jᵀ J, as each sample's
// gradient (for Newey–West), and per equation with its residuals (for the filter model).
struct FitJacobian {
  bool usable = false;
  Eigen::MatrixXd normal, gradients;
  std::vector<Eigen::MatrixXd> equation_jacobian;
  std::vector<Eigen::VectorXd> equation_residual;
};

FitJacobian EvaluateFitJacobian(ceres::Problem& problem, const std::vector<double*>& blocks, int p,
                                std::size_t equations, std::size_t rows, const std::vector<int>& residual_row,
                                const std::vector<int>& residual_equation) {
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.num_threads = 1;
  eo.apply_loss_function = true;
  std::vector<double> residuals;
  ceres::CRSMatrix jacobian;
  double cost = 0.0;
  const bool evaluated = problem.Evaluate(eo, &cost, &residuals, nullptr, &jacobian);
  FitJacobian out;
  out.normal = Eigen::MatrixXd::Zero(p, p);
  out.gradients = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows), p);
  out.equation_jacobian.assign(equations, Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows), p));
  out.equation_residual.assign(equations, Eigen::VectorXd::Zero(static_cast<Eigen::Index>(rows)));
  out.usable = evaluated && jacobian.num_cols == p;
  if (!out.usable) return out;
  for (int row = 0; row < jacobian.num_rows; ++row) {
    const auto sample = static_cast<Eigen::Index>(residual_row[static_cast<std::size_t>(row)]);
    const auto equation = static_cast<std::size_t>(residual_equation[static_cast<std::size_t>(row)]);
    out.equation_residual[equation][sample] = residuals[static_cast<std::size_t>(row)];
    const int from = jacobian.rows[static_cast<std::size_t>(row)], to = jacobian.rows[static_cast<std::size_t>(row) + 1];
    for (int a = from; a < to; ++a) {
      const int i = jacobian.cols[static_cast<std::size_t>(a)];
      const double vi = jacobian.values[static_cast<std::size_t>(a)];
      out.equation_jacobian[equation](sample, i) = vi;
      out.gradients(sample, i) += vi * residuals[static_cast<std::size_t>(row)];
      for (int c = a; c < to; ++c) {
        const int j = jacobian.cols[static_cast<std::size_t>(c)];
        const double v = vi * jacobian.values[static_cast<std::size_t>(c)];
        out.normal(i, j) += v;
        if (i != j) out.normal(j, i) += v;
      }
    }
  }
  return out;
}

// Every active equation's residuals, in chunks of 64 window rows, on its free coefficients, the shared rotor delay
// and (rigid body) the shared inertia ratios; the window row and the equation of each residual are kept in order.
void AddEquationResiduals(ceres::Problem& problem, const std::vector<Equation*>& active, const std::vector<int>& rows,
                          int n, double samples_per_ms, double* tau_ms, std::array<double, 5>& ratios,
                          const VehicleIdentificationOptions& o, std::vector<int>& residual_row,
                          std::vector<int>& residual_equation) {
  for (std::size_t e = 0; e < active.size(); ++e) {
    Equation& q = *active[e];
    if (q.kept.empty()) {
      q.fit->fitted = false;
      q.fit->message = "no determined parameter";
      continue;
    }
    std::vector<double*> blocks;
    if (!q.free.empty()) blocks.push_back(q.theta.data());
    blocks.push_back(tau_ms);
    if (q.rigid >= 0) blocks.push_back(ratios.data());
    constexpr std::size_t kChunk = 64;
    for (std::size_t r = 0; r < rows.size(); r += kChunk) {
      const std::size_t count = std::min(kChunk, rows.size() - r);
      problem.AddResidualBlock(new EquationResidual(q, rows.data() + r, static_cast<int>(count), n, samples_per_ms, o.loss,
                                                    o.loss_scale_sigmas),
                               nullptr, blocks);
      for (std::size_t c = 0; c < count; ++c) {
        residual_row.push_back(static_cast<int>(r + c));
        residual_equation.push_back(static_cast<int>(e));
      }
    }
  }
}

// The joint fit: Ceres with the rotor delay within ±rotor_delay_max_s (or held at its start when not fitted) and
// the inertia ratios within physical bounds; each fitted equation says whether the solution is usable.
void SolveJointly(ceres::Problem& problem, double* tau_ms, std::array<double, 5>& ratios, bool fit_delay, bool rigid,
                  int ratio_count, const std::vector<Equation*>& active, const VehicleIdentificationOptions& o,
                  VehicleIdentificationSummary& s) {
  if (fit_delay) {
    problem.SetParameterLowerBound(tau_ms, 0, -1e3 * o.rotor_delay_max_s);
    problem.SetParameterUpperBound(tau_ms, 0, 1e3 * o.rotor_delay_max_s);
  } else {
    problem.SetParameterBlockConstant(tau_ms);
  }
  if (rigid) {
    for (int i = 0; i < ratio_count; ++i) {
      problem.SetParameterLowerBound(ratios.data(), i, i < 2 ? 0.05 : -1.0);
      problem.SetParameterUpperBound(ratios.data(), i, i < 2 ? 20.0 : 1.0);
    }
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = 1e-10;
  so.parameter_tolerance = 1e-10;
  so.gradient_tolerance = 1e-12;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  s.iterations = static_cast<int>(summary.iterations.size());
  for (Equation* q : active) {
    if (q->kept.empty()) continue;
    q->fit->fitted = summary.IsSolutionUsable();
    q->fit->message = summary.message;
  }
}

}  // namespace

VehicleIdentificationSummary IdentifyVehicle(const VehicleLog& log, const VehicleIdentificationOptions& o) {
  const Clock::time_point started = Clock::now();
  try {
    o.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("vehicle identification options: ") + e.what());
  }
  double dt = 0.0;
  CheckLog(log, o.axes[3], dt);
  if (o.derivative_cutoff_hz >= 0.5 / dt) {
    throw std::invalid_argument(Format("vehicle identification options: derivative_cutoff_hz %g Hz is not below the "
                                       "log's Nyquist frequency %g Hz",
                                       o.derivative_cutoff_hz, 0.5 / dt));
  }
  const int n = static_cast<int>(log.time_s.size());
  VehicleIdentificationSummary s;
  s.sample_interval_s = dt;
  s.gyro_lowpass_delay_s = Pt1TimeConstant(log.gyro_lowpass_cutoff_hz);

  NameVehicleParameters(s, o, log);
  const Biquad h = Butterworth(o.derivative_cutoff_hz, dt);
  const std::vector<int> rows = WindowRows(log, o, dt, h, s);
  const FilteredSignals signals = FilterSignals(log, h, dt);
  const double fc = signals.gyro_cutoff_hz;
  const std::array<Series, 6>& products = signals.products;
  VehicleEquations equations = BuildEquations(log, o, signals, rows, s);
  std::array<Equation, 4>& eq = equations.eq;
  MarkNotAsked(s, o, equations);

  std::vector<Equation*> active;
  bool any_rotor = false;
  for (Equation& e : eq) {
    if (!e.active) continue;
    active.push_back(&e);
    for (int j : e.kept) any_rotor |= e.columns[static_cast<std::size_t>(j)].rotor;
    std::vector<int> every(e.columns.size());
    std::iota(every.begin(), every.end(), 0);
    e.fit->condition_number_all = ConditionNumber(Design(e, every, rows, 0.0, n));
    e.fit->condition_number = ConditionNumber(Design(e, e.kept, rows, 0.0, n));
    e.fit->samples = static_cast<int>(rows.size());
  }
  const bool fit_delay = o.fit_rotor_delay && any_rotor && o.rotor_delay_max_s > 0.0;
  if (!o.fit_rotor_delay) {
    NotAsked(s.rotor_delay_s, "not fitted (fit_rotor_delay = false): taken as 0");
  } else if (!fit_delay) {
    NotAsked(s.rotor_delay_s, "not determined: no rotor regressor is excited in the window");
  }
  if (active.empty()) {
    s.total_time_s = Seconds(started);
    return s;
  }

  const double samples_per_ms = 1e-3 / dt;
  StartPoint start = StartFromLeastSquares(active, rows, n, dt, fit_delay, products, o, s);
  const std::vector<Eigen::VectorXd>& lhs = start.lhs;
  const double best_shift = start.best_shift;
  const bool rigid = start.rigid;
  const int ratio_count = start.ratio_count;
  std::array<double, 5>& ratios = start.ratios;

  // --- Ceres on all equations, τ and the inertia ratios shared
  double tau_ms = best_shift / samples_per_ms;
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  std::vector<int> residual_row, residual_equation;  // window row and equation of each residual
  AddEquationResiduals(problem, active, rows, n, samples_per_ms, &tau_ms, ratios, o, residual_row, residual_equation);
  // Coordinates of the covariance: each equation's θ, then τ, then the ratios.
  std::vector<double*> blocks;
  std::vector<FitCoordinate> coordinates;
  for (Equation* q : active) {
    if (q->kept.empty() || q->free.empty()) continue;
    blocks.push_back(q->theta.data());
    for (int column : q->free) {
      const Column& c = q->columns[static_cast<std::size_t>(column)];
      coordinates.push_back({c.target, c.scale});
    }
  }
  const int tau_coordinate = fit_delay ? static_cast<int>(coordinates.size()) : -1;
  if (fit_delay) {
    blocks.push_back(&tau_ms);
    coordinates.push_back({&s.rotor_delay_s, 1e3});
  }
  const int ratio_coordinate = rigid ? static_cast<int>(coordinates.size()) : -1;
  if (rigid) {
    blocks.push_back(ratios.data());
    for (int i = 0; i < ratio_count; ++i) coordinates.push_back({&s.inertia_ratio[i], 1.0});
  }
  const bool any_parameters = !residual_row.empty();
  if (any_parameters) SolveJointly(problem, &tau_ms, ratios, fit_delay, rigid, ratio_count, active, o, s);
  const double shift = tau_ms * samples_per_ms;

  // --- residuals and what they say, per equation
  const ResidualSummary residuals_at_fit =
      SummariseResiduals(active, lhs, rows, n, shift, ratios, ratio_count, products, o, s);
  const int total_residuals = residuals_at_fit.total;
  const double robust_sum = residuals_at_fit.robust_sum;
  const std::vector<Series>& residual_series = residuals_at_fit.whitened;

  // --- covariance: ceres::Covariance (the bread) and the Newey–West meat
  const int p = static_cast<int>(coordinates.size());
  const int dof = total_residuals - p;
  const double t95 = StudentT95(std::max(dof, 1));
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Constant(p, p, NAN);
  bool have_covariance = false;
  if (any_parameters && dof > 0 && p > 0) {
    const FitJacobian fit_jacobian =
        EvaluateFitJacobian(problem, blocks, p, active.size(), rows.size(), residual_row, residual_equation);
    if (fit_jacobian.usable) {
      const Eigen::MatrixXd& normal = fit_jacobian.normal;
      // ceres::Covariance refuses (and logs through glog) below a reciprocal condition of 1e-14: check first.
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(normal, Eigen::EigenvaluesOnly);
      const double hi = eigen.eigenvalues().maxCoeff(), lo = eigen.eigenvalues().minCoeff();
      Eigen::MatrixXd bread(p, p);
      if (hi > 0.0 && std::isfinite(hi) && lo / hi > 1e-12) have_covariance = CeresBread(problem, blocks, bread);
      if (have_covariance) {
        covariance = CorrelationCorrectedCovariance(bread, fit_jacobian.gradients, fit_jacobian.equation_jacobian,
                                                    fit_jacobian.equation_residual, robust_sum, dof, residual_series,
                                                    active, rows, n, h, fc, dt, o, s);
      }
    }
  }
  if (any_parameters && !have_covariance) {
    s.notes.push_back("no covariance: the determined parameters are not jointly identifiable (ill-conditioned Jacobian)");
  }

  // --- the estimates, in physical units
  Eigen::MatrixXd physical = covariance;
  for (int i = 0; i < p; ++i) {
    physical.row(i) /= coordinates[static_cast<std::size_t>(i)].scale;
    physical.col(i) /= coordinates[static_cast<std::size_t>(i)].scale;
  }
  {
    int at = 0;
    for (Equation* q : active) {
      if (q->kept.empty() || q->free.empty()) continue;
      for (std::size_t j = 0; j < q->free.size(); ++j, ++at) {
        const FitCoordinate& c = coordinates[static_cast<std::size_t>(at)];
        if (!q->fit->fitted) {
          c.target->determined = false;
          c.target->why_not = Format("the %s equation was not fitted", VehicleAxisName(q->axis));
          c.target->estimate = Estimate{};
          continue;
        }
        SetEstimate(*c.target, q->theta[j] / c.scale, physical(at, at), t95, have_covariance);
      }
    }
  }
  if (fit_delay) {
    SetEstimate(s.rotor_delay_s, 1e-3 * tau_ms, physical(tau_coordinate, tau_coordinate), t95, have_covariance);
    if (std::fabs(tau_ms) >= 1e3 * o.rotor_delay_max_s * (1.0 - 1e-9)) {
      s.rotor_delay_s.determined = false;
      s.rotor_delay_s.estimate.has_interval = false;
      s.rotor_delay_s.why_not = Format("on the search bound %.1f ms: widen rotor_delay_max_s", 1e3 * o.rotor_delay_max_s);
    }
  }
  // Inertia ratios and k: fitted ratios give the k by the delta method, or free k give the ratios.
  SetInertiaEstimates(rigid, ratio_count, ratios, ratio_coordinate, coordinates, physical, t95, have_covariance, o, s);
  if (!o.fit_gyroscopic) {
    for (auto& r : s.inertia_ratio) NotAsked(r, "not fitted (fit_gyroscopic = false)");
  }
  {
    const auto& k = s.gyroscopic_inertia_ratio;
    if (k[0].determined && k[1].determined && k[2].determined) {
      s.gyroscopic_closure = k[0].estimate.value + k[1].estimate.value + k[2].estimate.value +
                             k[0].estimate.value * k[1].estimate.value * k[2].estimate.value;
    }
  }
  if (o.shared_thrust && s.specific_thrust[0].determined) {
    for (int i = 1; i < 4; ++i) {
      s.specific_thrust[i].determined = true;
      s.specific_thrust[i].why_not.clear();
      s.specific_thrust[i].estimate = s.specific_thrust[0].estimate;
    }
  }

  // --- correlated pairs (of the fitted coordinates)
  if (have_covariance) AddCorrelatedPairs(coordinates, physical, o, s);
  s.total_time_s = Seconds(started);
  return s;
}

// ---------------------------------------------------------------------------------------------------------------
// Summary helpers and reports.

bool VehicleIdentificationSummary::usable() const {
  for (const auto& a : axes) {
    if (a.fitted) return true;
  }
  return false;
}

std::vector<const VehicleParameter*> VehicleIdentificationSummary::Parameters() const {
  std::vector<const VehicleParameter*> p;
  for (const auto& axis : effectiveness) {
    for (const auto& q : axis) p.push_back(&q);
  }
  for (const auto& q : yaw_rotor_acceleration) p.push_back(&q);
  for (const auto& q : specific_thrust) p.push_back(&q);
  for (const auto& q : gyroscopic_inertia_ratio) p.push_back(&q);
  for (const auto& q : inertia_ratio) p.push_back(&q);
  for (const auto& q : rotor_inertia_ratio) p.push_back(&q);
  for (const auto& q : rotor_damping) p.push_back(&q);
  for (const auto& q : offset_rad_s2) p.push_back(&q);
  p.push_back(&specific_force_offset_m_s2);
  for (const auto& q : imu_position_B_m) p.push_back(&q);
  p.push_back(&rotor_delay_s);
  return p;
}

VehicleModel VehicleIdentificationSummary::Model() const {
  VehicleModel m;
  auto v = [](const VehicleParameter& p) { return p.determined ? p.estimate.value : 0.0; };
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i < 4; ++i) m.effectiveness_rad_s2_per_rad2_s2(a, i) = v(effectiveness[a][i]);
    m.offset_rad_s2[a] = v(offset_rad_s2[a]);
    m.rotor_damping[a] = v(rotor_damping[a]);
    m.imu_position_B_m[a] = v(imu_position_B_m[a]);
  }
  for (int i = 0; i < 4; ++i) {
    m.yaw_rotor_acceleration[i] = v(yaw_rotor_acceleration[i]);
    m.specific_thrust_m_s2_per_rad2_s2[i] = v(specific_thrust[i]);
  }
  m.gyroscopic = gyroscopic_coefficients;
  m.rotor_inertia_ratio_x = v(rotor_inertia_ratio[0]);
  m.rotor_inertia_ratio_y = v(rotor_inertia_ratio[1]);
  m.spin_directions = rotor_inertia_ratio[0].determined || rotor_inertia_ratio[1].determined ? spin_directions
                                                                                             : std::array<int, 4>{0, 0, 0, 0};
  m.specific_force_offset_m_s2 = v(specific_force_offset_m_s2);
  m.rotor_delay_s = rotor_delay_s.determined ? rotor_delay_s.estimate.value : 0.0;
  return m;
}

namespace {

std::string ParameterText(const VehicleParameter& p) {
  if (!p.determined) return Format("%-38s not determined: %s", p.name.c_str(), p.why_not.c_str());
  const Estimate& e = p.estimate;
  const bool weak = e.upper_95 - e.value > std::fabs(e.value);
  return Format("%-38s %11.4g  [%11.4g, %11.4g]  %s%s", p.name.c_str(), e.value, e.lower_95, e.upper_95, p.unit.c_str(),
                weak ? "  (weak: interval wider than the value)" : "");
}

}  // namespace

std::string VehicleIdentificationSummary::BriefReport() const {
  std::string text = Format("vehicle identification, %.3f .. %.3f s, %.0f ms:\n", window_start_s, window_end_s,
                            1e3 * total_time_s);
  const char* names[3] = {"roll ", "pitch", "yaw  "};
  for (int a = 0; a < 3; ++a) {
    text += Format("  G1 %s [1e-6 rad/s^2 per (rad/s)^2]:", names[a]);
    for (int i = 0; i < 4; ++i) {
      const VehicleParameter& p = effectiveness[a][i];
      text += p.determined ? Format(" %+8.3f +- %.3f", 1e6 * p.estimate.value, 1e6 * (p.estimate.upper_95 - p.estimate.value))
                           : std::string("   (not determined)");
    }
    text += "\n";
  }
  text += "  G2 yaw   [1e-3 rad/s^2 per rad/s^2]:      ";
  for (const auto& p : yaw_rotor_acceleration) {
    text += p.determined ? Format(" %+8.3f +- %.3f", 1e3 * p.estimate.value, 1e3 * (p.estimate.upper_95 - p.estimate.value))
                         : std::string("   (not determined)");
  }
  text += "\n  c_T/m    [1e-7 m/s^2 per (rad/s)^2]:      ";
  for (const auto& p : specific_thrust) {
    text += p.determined ? Format(" %+8.3f +- %.3f", 1e7 * p.estimate.value, 1e7 * (p.estimate.upper_95 - p.estimate.value))
                         : std::string("   (not determined)");
  }
  text += "\n  k (inertia ratios):";
  for (const auto& p : gyroscopic_inertia_ratio) {
    text += p.determined ? Format(" %+.3f +- %.3f", p.estimate.value, p.estimate.upper_95 - p.estimate.value) : std::string(" -");
  }
  text += Format("; J_y/J_x %.3f, J_z/J_x %.3f\n", inertia_ratio[0].estimate.value, inertia_ratio[1].estimate.value);
  if (rotor_delay_s.determined) {
    text += Format("  rotor-speed delay %.2f ms [%.2f, %.2f]\n", 1e3 * rotor_delay_s.estimate.value,
                   1e3 * rotor_delay_s.estimate.lower_95, 1e3 * rotor_delay_s.estimate.upper_95);
  }
  return text;
}

std::string VehicleIdentificationSummary::FullReport() const {
  std::string text;
  text += "equations:\n";
  for (int a = 0; a < 4; ++a) {
    const VehicleAxisFit& f = axes[a];
    if (!f.fitted && f.message.empty()) continue;
    text += Format("  %-6s %s: %d samples, %d parameters, condition %.3g (all asked: %.3g), signal RMS %.4g, RMSE %.4g, "
                   "R^2 %.4f, noise %.4g, %d outliers, lag-1 correlation %.3f, intervals x%.2f, gyroscopic RMS %.3g, "
                   "rotor gyroscopic RMS %.3g\n",
                   VehicleAxisName(static_cast<VehicleAxis>(a)), f.fitted ? "fitted" : f.message.c_str(), f.samples,
                   f.parameters, f.condition_number, f.condition_number_all, f.signal_rms, f.rmse, f.r_squared, f.noise,
                   f.outliers, f.residual_correlation, f.interval_inflation, f.gyroscopic_rms, f.rotor_gyroscopic_rms);
  }
  text += Format("rotors' speed range over the window: %.0f, %.0f, %.0f, %.0f rad/s (means %.0f, %.0f, %.0f, %.0f)\n",
                 rotor_speed_range_rad_s[0], rotor_speed_range_rad_s[1], rotor_speed_range_rad_s[2], rotor_speed_range_rad_s[3],
                 rotor_speed_mean_rad_s[0], rotor_speed_mean_rad_s[1], rotor_speed_mean_rad_s[2], rotor_speed_mean_rad_s[3]);
  text += "parameters (value [95 % interval]):\n";
  for (const VehicleParameter* p : Parameters()) {
    text += "  ";
    text += ParameterText(*p);
    text += "\n";
  }
  if (!correlated.empty()) {
    text += "correlated pairs:\n";
    for (const auto& c : correlated) text += Format("  %+.3f  %s ~ %s\n", c.correlation, c.first.c_str(), c.second.c_str());
  }
  text += Format("spins for Omega_r: %+d %+d %+d %+d; closure k_x+k_y+k_z+k_x k_y k_z = %.3g\n", spin_directions[0],
                 spin_directions[1], spin_directions[2], spin_directions[3], gyroscopic_closure);
  text += "what no such log determines:\n";
  for (const auto& line : not_determined_by_any_log) {
    text += "  ";
    text += line;
    text += "\n";
  }
  text += "notes:\n";
  for (const auto& line : notes) {
    text += "  ";
    text += line;
    text += "\n";
  }
  text += BriefReport();
  return text;
}

// ---------------------------------------------------------------------------------------------------------------
// Replay.

ReplaySummary ReplayFit(const VehicleModel& model, const VehicleLog& log, const ReplayOptions& o) {
  double dt = 0.0;
  CheckLog(log, false, dt);
  if (!(o.horizon_s > 0.0)) throw std::invalid_argument("replay options: horizon_s must be > 0");
  const int n = static_cast<int>(log.time_s.size());
  const int steps = std::max(1, static_cast<int>(std::lround(o.horizon_s / dt)));
  const double t_filter = Pt1TimeConstant(log.gyro_lowpass_cutoff_hz);
  const double shift = model.rotor_delay_s / dt;  // samples: Ω read at t + τ
  // Ω at fractional sample x, and its slope (piecewise linear).
  auto rotor = [&](double x, Eigen::Vector4d& speed, Eigen::Vector4d& rate) {
    double fl = std::clamp(std::floor(x), 0.0, static_cast<double>(n - 2));
    const int i = static_cast<int>(fl);
    const double f = std::clamp(x - fl, 0.0, 1.0);
    const Eigen::Vector4d& a = log.rotor_speed_rad_s[static_cast<std::size_t>(i)];
    const Eigen::Vector4d& b = log.rotor_speed_rad_s[static_cast<std::size_t>(i) + 1];
    speed = a + f * (b - a);
    rate = (b - a) / dt;
  };
  ReplaySummary s;
  const int margin = static_cast<int>(std::ceil(std::fabs(shift))) + 1;
  int k0 = 0;
  while (k0 < n && log.time_s[static_cast<std::size_t>(k0)] < o.start_s) ++k0;
  k0 = std::max({k0, 1, margin});
  // State: the true rate ω and the PT1 output y.
  using State = Eigen::Matrix<double, 6, 1>;
  auto derivative = [&](double x, const State& z) {
    Eigen::Vector4d speed, rate;
    rotor(x + shift, speed, rate);
    State d;
    d.head<3>() = model.AngularAcceleration(z.head<3>(), speed, rate);
    d.tail<3>() = t_filter > 0.0 ? Eigen::Vector3d((z.head<3>() - z.tail<3>()) / t_filter) : Eigen::Vector3d(d.head<3>());
    return d;
  };
  std::vector<Eigen::Vector3d> origin;  // the logged rate at each predicted sample's horizon start
  for (; k0 + steps < n - margin && log.time_s[static_cast<std::size_t>(k0 + steps)] <= o.end_s; k0 += steps) {
    const Eigen::Vector3d& y0 = log.gyro_B_rad_s[static_cast<std::size_t>(k0)];
    const Eigen::Vector3d slope = (y0 - log.gyro_B_rad_s[static_cast<std::size_t>(k0) - 1]) / dt;
    State z;
    z.head<3>() = t_filter > 0.0 ? Eigen::Vector3d(y0 + t_filter * slope) : y0;  // ω = y + T ẏ: the PT1 inverted
    z.tail<3>() = y0;
    for (int j = 0; j < steps; ++j) {
      const double x = k0 + j;
      const State a = derivative(x, z);
      const State b = derivative(x + 0.5, z + 0.5 * dt * a);
      const State c = derivative(x + 0.5, z + 0.5 * dt * b);
      const State d = derivative(x + 1.0, z + dt * c);
      z += dt / 6.0 * (a + 2.0 * b + 2.0 * c + d);
      if (t_filter <= 0.0) z.tail<3>() = z.head<3>();
      const std::size_t k = static_cast<std::size_t>(k0 + j + 1);
      s.time_s.push_back(log.time_s[k]);
      s.predicted_rad_s.push_back(z.tail<3>());
      s.logged_rad_s.push_back(log.gyro_B_rad_s[k]);
      origin.push_back(y0);
    }
    ++s.horizons;
  }
  if (s.horizons == 0) throw std::invalid_argument("replay: the window holds no full horizon");
  s.samples = static_cast<int>(s.time_s.size());
  for (int a = 0; a < 3; ++a) {
    double mean = 0.0;
    for (const auto& v : s.logged_rad_s) mean += v[a];
    mean /= s.samples;
    double err = 0.0, hold = 0.0, var = 0.0;
    for (std::size_t j = 0; j < s.logged_rad_s.size(); ++j) {
      const double yl = s.logged_rad_s[j][a];
      err += (yl - s.predicted_rad_s[j][a]) * (yl - s.predicted_rad_s[j][a]);
      hold += (yl - origin[j][a]) * (yl - origin[j][a]);
      var += (yl - mean) * (yl - mean);
    }
    s.rmse_rad_s[static_cast<std::size_t>(a)] = std::sqrt(err / s.samples);
    s.fit_percent[static_cast<std::size_t>(a)] = var > 0.0 ? 100.0 * (1.0 - std::sqrt(err / var)) : 0.0;
    s.hold_fit_percent[static_cast<std::size_t>(a)] = var > 0.0 ? 100.0 * (1.0 - std::sqrt(hold / var)) : 0.0;
  }
  return s;
}

std::string ReplaySummary::BriefReport() const {
  return Format("replay: %d horizons, %d samples; NRMSE fit roll %.1f %%, pitch %.1f %%, yaw %.1f %% (rate held: %.1f, %.1f, "
                "%.1f %%); RMSE %.3f, %.3f, %.3f rad/s",
                horizons, samples, fit_percent[0], fit_percent[1], fit_percent[2], hold_fit_percent[0], hold_fit_percent[1],
                hold_fit_percent[2], rmse_rad_s[0], rmse_rad_s[1], rmse_rad_s[2]);
}

}  // namespace quadtune
