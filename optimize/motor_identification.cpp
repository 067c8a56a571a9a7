// The Ceres part of motor identification (the only translation unit that includes Ceres: it is heavy
// to compile). Design notes:
// - The response is linear in the levels (Ω0, k, p) once T_m and τ are fixed, so the coarse grid over
//   (T_m, τ) solves a 3×3 least-squares problem per node instead of searching six dimensions; the best
//   node starts Ceres, which then frees every parameter (variable projection for the start only).
// - The joint fit shares T_rise, T_fall and τ but gives each step its own local throttle map: real
//   maps bend (SO_V5: 1.9 → 1.3 rad/s per DShot unit over the range), and one straight map would
//   push the step-to-step level errors into the time constant.
// - Residuals are whitened by each step's noise σ (the robust spread of its own fit's residuals) so
//   that steps and motors with different sensors weigh what their data are worth, and the Huber
//   loss acts per sample at a threshold in σ (a glitch is one sample, not a step).
// - ceres::Covariance gives (JᵀJ)⁻¹ for unit-variance residuals; it is scaled by the reduced χ²
//   (the whitening is only an estimate) and, for correlated residuals, by the AR(1) factor.
#include "optimize/motor_identification.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Dense>
#include <ceres/ceres.h>

namespace quadtune {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

double MedianAbs(std::vector<double> v) {
  for (double& x : v) x = std::fabs(x);
  if (v.empty()) return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

using Levels = std::array<double, 3>;  // Ω0, k, p

// Linear least squares for the levels from its normal equations; returns the unweighted sum of squares.
double SolveNormalEquations(const LevelNormalEquations& ne, Levels& levels) {
  Eigen::Matrix3d normal = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(ne.ata);
  const Eigen::Vector3d rhs(ne.aty[0], ne.aty[1], ne.aty[2]);
  // A tiny ridge keeps a step with one command level (k and p not separable) solvable.
  normal.diagonal().array() += 1e-12 * (normal.trace() + 1.0);
  const Eigen::Vector3d x = normal.ldlt().solve(rhs);
  levels = {x[0], x[1], x[2]};
  // SSE = yᵀy − 2xᵀAᵀy + xᵀAᵀAx (the ridge's share is negligible).
  const Eigen::Matrix3d ata = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(ne.ata);
  const double sse = ne.yty - 2.0 * x.dot(rhs) + x.dot(ata * x);
  return std::isfinite(sse) ? std::max(sse, 0.0) : INFINITY;
}

// The levels at fixed (T, τ), and the model they give in `model` (when not null).
double SolveLevels(const MotorSegment& s, double time_constant_s, double delay_s, std::vector<double>& work,
                   Levels& levels, std::vector<double>* model = nullptr) {
  SampleDecays(s, time_constant_s, work);
  const double sse = SolveNormalEquations(LinearMotorNormalEquations(s, time_constant_s, delay_s, work), levels);
  if (model) {
    LinearMotorBasis(s, time_constant_s, delay_s, work);
    model->resize(s.time_s.size());
    for (std::size_t j = 0; j < model->size(); ++j) {
      (*model)[j] = work[3 * j] * levels[0] + work[3 * j + 1] * levels[1] + work[3 * j + 2] * levels[2];
    }
  }
  return sse;
}

struct Grid {
  std::vector<double> time_constants_s, delays_s;
  [[nodiscard]] std::size_t size() const { return time_constants_s.size() * delays_s.size(); }
};

Grid MakeGrid(const MotorIdentificationOptions& o) {
  Grid g;
  const int nt = std::max(o.grid_time_constants, 2), nd = std::max(o.grid_delays, 2);
  const double ratio = std::log(o.time_constant_max_s / o.time_constant_min_s);
  for (int i = 0; i < nt; ++i) g.time_constants_s.push_back(o.time_constant_min_s * std::exp(ratio * i / (nt - 1)));
  for (int i = 0; i < nd; ++i) g.delays_s.push_back(o.delay_max_s * i / (nd - 1));
  return g;
}

// At most this many samples per step enter the grid: the grid only picks a starting point, and a
// 1 kHz log would otherwise spend most of the identification there.
constexpr std::size_t kGridSamples = 200;

// Every m-th sample (the first and last kept), all command changes: the exact model at fewer samples.
MotorSegment Decimated(const MotorSegment& s, std::size_t m) {
  MotorSegment d = s;
  d.time_s.clear();
  d.speed_rad_s.clear();
  for (std::size_t j = 0; j < s.time_s.size(); j += m) {
    d.time_s.push_back(s.time_s[j]);
    d.speed_rad_s.push_back(s.speed_rad_s[j]);
  }
  if ((s.time_s.size() - 1) % m != 0) {
    d.time_s.push_back(s.time_s.back());
    d.speed_rad_s.push_back(s.speed_rad_s.back());
  }
  return d;
}

// The unweighted SSE at every node (time constant major), scaled to the segment's full sample count.
// One set of sample decays serves all delays of a time constant.
std::vector<double> GridCosts(const MotorSegment& full, const Grid& g) {
  const std::size_t n = full.time_s.size();
  const std::size_t m = n > kGridSamples ? (n + kGridSamples - 1) / kGridSamples : 1;
  const MotorSegment decimated = m > 1 ? Decimated(full, m) : MotorSegment{};
  const MotorSegment& s = m > 1 ? decimated : full;
  const double scale = static_cast<double>(n) / static_cast<double>(s.time_s.size());
  std::vector<double> costs(g.size());
  std::vector<double> decays;
  Levels levels;
  for (std::size_t i = 0; i < g.time_constants_s.size(); ++i) {
    SampleDecays(s, g.time_constants_s[i], decays);
    for (std::size_t k = 0; k < g.delays_s.size(); ++k) {
      costs[i * g.delays_s.size() + k] =
          scale * SolveNormalEquations(LinearMotorNormalEquations(s, g.time_constants_s[i], g.delays_s[k], decays), levels);
    }
  }
  return costs;
}

std::size_t ArgMin(const std::vector<double>& v) {
  return static_cast<std::size_t>(std::min_element(v.begin(), v.end()) - v.begin());
}

// ceres::Covariance refuses (and logs an error through glog on stderr) when λmin/λmax of JᵀJ is below
// 1e-14; checking first, with a margin, keeps the library silent and says "not identifiable" instead.
constexpr double kMinReciprocalCondition = 1e-12;
constexpr int kMaxCheckedParameters = 600;

double ReciprocalCondition(ceres::Problem& problem, const std::vector<const double*>& blocks) {
  ceres::Problem::EvaluateOptions eo;
  for (const double* b : blocks) eo.parameter_blocks.push_back(const_cast<double*>(b));
  eo.num_threads = 1;
  ceres::CRSMatrix jacobian;
  double cost = 0.0;
  if (!problem.Evaluate(eo, &cost, nullptr, nullptr, &jacobian)) return 0.0;
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(jacobian.num_cols, jacobian.num_cols);
  for (int r = 0; r < jacobian.num_rows; ++r) {
    for (int a = jacobian.rows[r]; a < jacobian.rows[r + 1]; ++a) {
      for (int b = a; b < jacobian.rows[r + 1]; ++b) {
        const int i = jacobian.cols[a], j = jacobian.cols[b];
        const double v = jacobian.values[a] * jacobian.values[b];
        normal(i, j) += v;
        if (i != j) normal(j, i) += v;
      }
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(normal, Eigen::EigenvaluesOnly);
  if (eigen.info() != Eigen::Success) return 0.0;
  const double largest = eigen.eigenvalues().maxCoeff(), smallest = eigen.eigenvalues().minCoeff();
  return largest > 0.0 && std::isfinite(largest) ? smallest / largest : 0.0;
}

struct FitProblem {
  std::vector<const MotorSegment*> segments;
  std::vector<Levels> levels;  // start values, one per segment
  double rise_s = 0.02, fall_s = 0.02, delay_s = 0.0;
  bool separate_fall = false;
  bool shared_map = false;
  std::string directions;
};

Estimate MakeEstimate(double value, double variance, double scale, double t95, bool ok) {
  Estimate e;
  e.value = value;
  if (ok && std::isfinite(variance) && variance >= 0.0) {
    e.standard_error = std::sqrt(variance) * scale;
    e.lower_95 = value - t95 * e.standard_error;
    e.upper_95 = value + t95 * e.standard_error;
    e.has_interval = true;
  }
  return e;
}

// The largest whitened distance of the command target above and below the speed, at the samples
// and just before each delayed switch (the same recursion as SimulateMotorSegment).
void DirectionExcitation(const MotorSegment& s, double rise, double fall, double delay, double speed, double k,
                         double p, double& up, double& down) {
  const std::size_t n = s.time_s.size(), changes = s.change_time_s.size();
  std::size_t next = 0;
  double target = k * s.throttle_before + p;
  while (next < changes && s.change_time_s[next] + delay <= s.time_s[0]) target = k * s.change_throttle[next++] + p;
  double now = s.time_s[0];
  auto look = [&] {
    up = std::max(up, s.weight * (target - speed));
    down = std::max(down, s.weight * (speed - target));
  };
  look();
  for (std::size_t j = 1; j < n; ++j) {
    while (next < changes && s.change_time_s[next] + delay <= s.time_s[j]) {
      const double at = s.change_time_s[next] + delay;
      speed = AdvanceMotorSpeed(speed, target, at - now, rise, fall);
      now = at;
      target = k * s.change_throttle[next++] + p;
      look();
    }
    speed = AdvanceMotorSpeed(speed, target, s.time_s[j] - now, rise, fall);
    now = s.time_s[j];
    look();
  }
}

// The command range of a segment (the reference throttles of its map parameters).
void ThrottleRange(const MotorSegment& s, double& low, double& high) {
  low = high = s.throttle_before;
  for (const double u : s.change_throttle) low = std::min(low, u), high = std::max(high, u);
  if (!(high > low)) high = low + 1.0;  // one level only: any second reference will do
}

// (k, p) and their variances from the map parameters (Ω_lo, Ω_hi) at (Γ_lo, Γ_hi) with covariance
// `c` (2×2, row-major): k = (Ω_hi − Ω_lo)/ΔΓ, p = Ω_lo − k·Γ_lo.
void SlopeOffset(double speed_low, double speed_high, double low, double high, const double* c, double& k,
                 double& p, double& var_k, double& var_p) {
  const double span = high - low;
  k = (speed_high - speed_low) / span;
  p = speed_low - k * low;
  const double gk[2] = {-1.0 / span, 1.0 / span};
  const double gp[2] = {1.0 + low / span, -low / span};
  var_k = var_p = 0.0;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      var_k += gk[i] * c[2 * i + j] * gk[j];
      var_p += gp[i] * c[2 * i + j] * gp[j];
    }
  }
}

// The first figure of a fit that is not a finite number ("" when all are): such a fit is no fit.
std::string NonFiniteFigure(const MotorFit& f) {
  const std::pair<const char*, double> figures[] = {{"T_rise", f.time_constant_s.value},
                                                    {"T_fall", f.time_constant_fall_s.value},
                                                    {"the delay", f.delay_s.value},
                                                    {"the RMSE", f.rmse_rad_s},
                                                    {"R^2", f.r_squared}};
  for (const auto& [what, value] : figures) {
    if (!std::isfinite(value)) return what;
  }
  for (const LocalThrottleMap& m : f.maps) {
    for (const double v : {m.initial_speed_rad_s.value, m.slope_rad_s.value, m.offset_rad_s.value}) {
      if (!std::isfinite(v)) return "a throttle map";
    }
  }
  return "";
}

const char* const kNotFinite = " is not finite (the samples hold values the model cannot follow)";

// Solves one problem (a single step or the joint fit) and fills everything of MotorFit; `model`
// receives the fitted speed of each segment. Inside, times are in ms and maps are two speeds (see
// MotorSegmentResidual); everything reported is converted back to s and (k, p).
MotorFit Solve(const FitProblem& fp, const MotorIdentificationOptions& o, std::vector<std::vector<double>>* model) {
  const Clock::time_point start = Clock::now();
  MotorFit fit;
  fit.directions = fp.directions;
  fit.separate_fall = fp.separate_fall;
  fit.steps = static_cast<int>(fp.segments.size());
  fit.grid_time_constant_s = fp.rise_s;
  fit.grid_delay_s = fp.delay_s;
  const std::size_t S = fp.segments.size();
  double rise = 1e3 * fp.rise_s, fall = 1e3 * fp.fall_s, delay = 1e3 * fp.delay_s;  // [ms]
  // Reference throttles: each segment's own range, or the range of all segments for a shared map.
  std::vector<double> low(S), high(S);
  for (std::size_t i = 0; i < S; ++i) ThrottleRange(*fp.segments[i], low[i], high[i]);
  if (fp.shared_map) {
    const double lo = *std::min_element(low.begin(), low.end()), hi = *std::max_element(high.begin(), high.end());
    std::fill(low.begin(), low.end(), lo);
    std::fill(high.begin(), high.end(), hi);
  }
  std::vector<Levels> levels(S);      // per-segment maps: Ω0, Ω_lo, Ω_hi
  std::vector<double> initial(S);     // shared map: Ω0 per segment
  std::array<double, 2> map = {0.0, 0.0};  // shared map: Ω_lo, Ω_hi
  for (std::size_t i = 0; i < S; ++i) {
    const Levels& v = fp.levels[i];  // Ω0, k, p from the grid
    levels[i] = {v[0], v[1] * low[i] + v[2], v[1] * high[i] + v[2]};
    initial[i] = v[0];
    map[0] += levels[i][1] / static_cast<double>(S);
    map[1] += levels[i][2] / static_cast<double>(S);
  }
  // A start that is not finite would only give Ceres's message about an invalid parameter block.
  bool finite_start = std::isfinite(rise) && std::isfinite(fall) && std::isfinite(delay);
  for (std::size_t i = 0; i < S; ++i) {
    for (const double v : {levels[i][0], levels[i][1], levels[i][2], initial[i]}) finite_start = finite_start && std::isfinite(v);
  }
  if (!finite_start) {
    fit.message = std::string("no fit: the start from the grid") + kNotFinite;
    return fit;
  }
  ceres::Problem problem;
  int samples = 0;
  for (std::size_t i = 0; i < S; ++i) {
    const int n = static_cast<int>(fp.segments[i]->time_s.size());
    samples += n;
    auto* functor =
        new MotorSegmentResidual{fp.segments[i], low[i], high[i], fp.separate_fall, o.loss, o.loss_scale_sigmas};
    if (fp.shared_map) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<MotorSegmentResidual, ceres::DYNAMIC, 1, 1, 1, 1, 2>(
                                   functor, n),
                               nullptr, &rise, &fall, &delay, &initial[i], map.data());
    } else {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<MotorSegmentResidual, ceres::DYNAMIC, 1, 1, 1, 3>(
                                   functor, n),
                               nullptr, &rise, &fall, &delay, levels[i].data());
    }
  }
  for (double* t : {&rise, &fall}) {
    problem.SetParameterLowerBound(t, 0, 0.5e3 * o.time_constant_min_s);
    problem.SetParameterUpperBound(t, 0, 2e3 * o.time_constant_max_s);
  }
  problem.SetParameterLowerBound(&delay, 0, 0.0);
  problem.SetParameterUpperBound(&delay, 0, 1e3 * o.delay_max_s);
  if (!fp.separate_fall) problem.SetParameterBlockConstant(&fall);

  ceres::Solver::Options so;
  so.linear_solver_type = S > 1 ? ceres::DENSE_SCHUR : ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = o.function_tolerance;
  so.parameter_tolerance = o.parameter_tolerance;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  fit.iterations = static_cast<int>(summary.iterations.size()) - 1;
  fit.initial_cost = summary.initial_cost;
  fit.final_cost = summary.final_cost;
  fit.message = summary.message;
  fit.fitted = summary.IsSolutionUsable() && std::isfinite(summary.final_cost);
  if (!fp.separate_fall) fall = rise;
  const double rise_s = 1e-3 * rise, fall_s = 1e-3 * fall, delay_s = 1e-3 * delay;

  // Figures of the fit from the plain (unrobustified, unweighted) residuals.
  double sse = 0.0, sst = 0.0, whitened_sq = 0.0, lag_products = 0.0, lag_squares = 0.0;
  std::vector<double> raw;
  raw.reserve(samples);
  if (model) model->assign(S, {});
  std::vector<double> slope(S), offset(S);
  for (std::size_t i = 0; i < S; ++i) {
    const MotorSegment& s = *fp.segments[i];
    const std::size_t n = s.time_s.size();
    const double a = fp.shared_map ? map[0] : levels[i][1], b = fp.shared_map ? map[1] : levels[i][2];
    slope[i] = (b - a) / (high[i] - low[i]);
    offset[i] = a - slope[i] * low[i];
    const double w0 = fp.shared_map ? initial[i] : levels[i][0];
    std::vector<double> speed(n);
    SimulateMotorSegment(s, rise_s, fall_s, delay_s, w0, slope[i], offset[i], speed.data());
    DirectionExcitation(s, rise_s, fall_s, delay_s, w0, slope[i], offset[i], fit.rise_excitation_sigmas,
                        fit.fall_excitation_sigmas);
    double mean = 0.0;
    for (const double v : s.speed_rad_s) mean += v / static_cast<double>(n);
    double previous = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const double r = speed[j] - s.speed_rad_s[j];
      raw.push_back(r);
      sse += r * r;
      sst += (s.speed_rad_s[j] - mean) * (s.speed_rad_s[j] - mean);
      const double w = s.weight * r;
      const double robust = RobustResidual(w, o.loss, o.loss_scale_sigmas);
      whitened_sq += robust * robust;
      if (std::fabs(w) > o.loss_scale_sigmas) ++fit.outliers;
      if (j > 0) lag_products += w * previous;
      lag_squares += w * w;
      previous = w;
    }
    if (model) (*model)[i] = std::move(speed);
  }
  fit.samples = samples;
  fit.parameters = 1 + (fp.separate_fall ? 1 : 0) + 1 + (fp.shared_map ? static_cast<int>(S) + 2 : 3 * static_cast<int>(S));
  fit.rmse_rad_s = samples > 0 ? std::sqrt(sse / samples) : 0.0;
  fit.r_squared = sst > 0.0 ? 1.0 - sse / sst : 0.0;
  fit.noise_rad_s = 1.4826 * MedianAbs(raw);
  fit.residual_correlation = lag_squares > 0.0 ? lag_products / lag_squares : 0.0;
  const double rho = std::clamp(fit.residual_correlation, 0.0, 0.99);
  fit.interval_inflation = o.correct_for_correlation ? std::sqrt((1.0 + rho) / (1.0 - rho)) : 1.0;
  const int dof = samples - fit.parameters;
  const double reduced_chi2 = dof > 0 ? whitened_sq / dof : INFINITY;
  const double scale = std::sqrt(reduced_chi2) * fit.interval_inflation;
  const double t95 = StudentT95(std::max(dof, 1));

  // Covariance of every free parameter block.
  std::vector<const double*> blocks = {&rise, &delay};
  if (fp.separate_fall) blocks.push_back(&fall);
  if (fp.shared_map) {
    blocks.push_back(map.data());
    for (std::size_t i = 0; i < S; ++i) blocks.push_back(&initial[i]);
  } else {
    for (std::size_t i = 0; i < S; ++i) blocks.push_back(levels[i].data());
  }
  std::vector<std::pair<const double*, const double*>> pairs;
  for (const double* b : blocks) pairs.emplace_back(b, b);
  ceres::Covariance::Options co;
  co.algorithm_type = fit.parameters <= 200 ? ceres::DENSE_SVD : ceres::SPARSE_QR;
  co.num_threads = 1;
  ceres::Covariance covariance(co);
  // The dense check costs O(parameters³): beyond kMaxCheckedParameters (a log of ~200 steps) Ceres
  // judges alone (and may then log its refusal on stderr).
  const double conditioning = !(fit.fitted && dof > 0)                ? 0.0
                              : fit.parameters > kMaxCheckedParameters ? 1.0
                                                                       : ReciprocalCondition(problem, blocks);
  const bool have_covariance = conditioning > kMinReciprocalCondition && covariance.Compute(pairs, &problem);
  auto block_covariance = [&](const double* block, int size) {
    std::vector<double> c(size * size, static_cast<double>(NAN));
    if (have_covariance && !covariance.GetCovarianceBlock(block, block, c.data())) c.assign(size * size, NAN);
    return c;
  };
  const double ms2 = 1e-6;  // ms² → s²
  fit.time_constant_s = MakeEstimate(rise_s, ms2 * block_covariance(&rise, 1)[0], scale, t95, have_covariance);
  if (fp.separate_fall) {
    fit.time_constant_fall_s = MakeEstimate(fall_s, ms2 * block_covariance(&fall, 1)[0], scale, t95, have_covariance);
  }
  fit.delay_s = MakeEstimate(delay_s, ms2 * block_covariance(&delay, 1)[0], scale, t95, have_covariance);
  fit.delay_at_bound = delay <= 1e-9 || delay >= 1e3 * o.delay_max_s - 1e-9;
  for (const double t : {rise, fall}) {
    fit.time_constant_at_bound |= t <= 0.5e3 * o.time_constant_min_s * (1.0 + 1e-9) || t >= 2e3 * o.time_constant_max_s * (1.0 - 1e-9);
  }
  for (Estimate* e : {&fit.time_constant_s, &fit.time_constant_fall_s, &fit.delay_s}) {
    e->lower_95 = std::max(e->lower_95, 0.0);  // physical: no negative lag or delay
  }
  if (fit.fitted && !have_covariance) {
    fit.message += dof > 0 ? "; no covariance: the parameters are not all identifiable from these data"
                           : "; no degrees of freedom left for a covariance";
  }
  for (std::size_t i = 0; i < (fp.shared_map ? 1 : S); ++i) {
    LocalThrottleMap m;
    double c2[4];
    double w0_variance;
    if (fp.shared_map) {
      const std::vector<double> c = block_covariance(map.data(), 2);
      std::copy(c.begin(), c.end(), c2);
      w0_variance = block_covariance(&initial[0], 1)[0];
      m.initial_speed_rad_s = MakeEstimate(initial[0], w0_variance, scale, t95, have_covariance);
    } else {
      const std::vector<double> c = block_covariance(levels[i].data(), 3);
      c2[0] = c[4], c2[1] = c[5], c2[2] = c[7], c2[3] = c[8];
      m.initial_speed_rad_s = MakeEstimate(levels[i][0], c[0], scale, t95, have_covariance);
    }
    const double a = fp.shared_map ? map[0] : levels[i][1], b = fp.shared_map ? map[1] : levels[i][2];
    double k, p, var_k, var_p;
    SlopeOffset(a, b, low[i], high[i], c2, k, p, var_k, var_p);
    m.slope_rad_s = MakeEstimate(k, var_k, scale, t95, have_covariance);
    m.offset_rad_s = MakeEstimate(p, var_p, scale, t95, have_covariance);
    m.throttle_min = low[i];
    m.throttle_max = high[i];
    fit.maps.push_back(m);
  }
  if (const std::string figure = NonFiniteFigure(fit); fit.fitted && !figure.empty()) {
    fit.fitted = false;
    fit.message = "no fit: " + figure + kNotFinite;
  }
  fit.solve_time_s = Seconds(start);
  return fit;
}

double RobustSigma(const MotorSegment& s, const std::vector<double>& model, double floor) {
  std::vector<double> r(model.size());
  for (std::size_t j = 0; j < model.size(); ++j) r[j] = model[j] - s.speed_rad_s[j];
  return std::max(1.4826 * MedianAbs(r), floor);
}

std::string Directions(bool rises, bool falls) { return rises && falls ? "both" : rises ? "rising" : "falling"; }

std::string ExcludedBecause(unsigned flags, const StepQuality& q) {
  std::string why;
  for (unsigned bit = 1; bit <= kExcludeMask; bit <<= 1) {
    if (!(flags & bit)) continue;
    if (!why.empty()) why += "; ";
    why += StepFlagText(static_cast<StepFlag>(bit));
    if (bit == kExcludeLoggingGap) {
      char text[96];
      std::snprintf(text, sizeof text, " (%.0f ms hole %.0f ms after the step)", 1e3 * q.gap_over_response.length_s,
                    1e3 * q.gap_after_step_s);
      why += text;
    }
  }
  return why;
}

double Percentile(std::vector<double> v, double fraction) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::lround(fraction * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

GlobalThrottleMap LineThroughMaps(const std::vector<LocalThrottleMap>& maps) {
  GlobalThrottleMap g;
  std::vector<std::pair<double, double>> points;
  for (const LocalThrottleMap& m : maps) {
    for (const double u : {m.throttle_min, m.throttle_max}) {
      points.emplace_back(u, m.slope_rad_s.value * u + m.offset_rad_s.value);
    }
  }
  g.points = static_cast<int>(points.size());
  double mu = 0.0, mw = 0.0;
  for (const auto& [u, w] : points) mu += u / g.points, mw += w / g.points;
  double suu = 0.0, suw = 0.0;
  for (const auto& [u, w] : points) suu += (u - mu) * (u - mu), suw += (u - mu) * (w - mw);
  if (!(suu > 0.0)) return g;
  const double k = suw / suu, p = mw - k * mu;
  double sse = 0.0;
  for (const auto& [u, w] : points) {
    const double r = w - (k * u + p);
    sse += r * r;
    g.max_deviation_rad_s = std::max(g.max_deviation_rad_s, std::fabs(r));
  }
  const int dof = g.points - 2;
  const double s2 = dof > 0 ? sse / dof : NAN;
  const double t95 = StudentT95(std::max(dof, 1));
  g.slope_rad_s = MakeEstimate(k, s2 / suu, 1.0, t95, dof > 0);
  g.offset_rad_s = MakeEstimate(p, s2 * (1.0 / g.points + mu * mu / suu), 1.0, t95, dof > 0);
  return g;
}

}  // namespace

MotorIdentificationSummary IdentifyMotor(const std::vector<MotorChannel>& channels,
                                         const MotorIdentificationOptions& options) {
  const Clock::time_point start = Clock::now();
  try {
    options.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("motor identification options: ") + e.what());
  }
  MotorIdentificationSummary out;
  std::vector<MotorStep> steps = DetectMotorSteps(channels, options.steps);
  if (steps.size() < 2) {
    throw std::invalid_argument("expected at least two command steps (|change| >= " +
                                std::to_string(options.steps.step_threshold) + " of full throttle between samples), found " +
                                std::to_string(steps.size()));
  }
  const Grid grid = MakeGrid(options);
  const std::size_t n_steps = steps.size();
  std::vector<MotorSegment> segments(n_steps);
  std::vector<std::vector<double>> grid_costs(n_steps);
  std::vector<double> sigma(n_steps, 1.0);
  out.steps.resize(n_steps);
  for (std::size_t i = 0; i < n_steps; ++i) {
    const MotorChannel& c = channels[steps[i].channel];
    StepResult& r = out.steps[i];
    r.step = steps[i];
    r.channel_name = c.name;
    for (int j = steps[i].begin; j < steps[i].end; ++j) {
      r.time_s.push_back(c.time_s[j]);
      r.throttle.push_back(c.throttle[j]);
      r.measured_rad_s.push_back(c.speed_rad_s[j]);
    }
    if (steps[i].end - steps[i].begin < 2) continue;
    segments[i] = MakeMotorSegment(c, steps[i], options.delay_max_s);
    sigma[i] = steps[i].quality.noise_rad_s;
  }

  // Per-step grids and fits (each usable step once; the joint loop below only removes steps).
  for (std::size_t i = 0; i < n_steps; ++i) {
    StepResult& r = out.steps[i];
    if (!r.step.quality.usable()) continue;
    MotorSegment& s = segments[i];
    grid_costs[i] = GridCosts(s, grid);
    const std::size_t best = ArgMin(grid_costs[i]);
    FitProblem fp;
    fp.segments = {&s};
    fp.rise_s = fp.fall_s = grid.time_constants_s[best / grid.delays_s.size()];
    fp.delay_s = grid.delays_s[best % grid.delays_s.size()];
    std::vector<double> work, grid_model;
    Levels levels;
    SolveLevels(s, fp.rise_s, fp.delay_s, work, levels, &grid_model);
    fp.levels = {levels};
    fp.separate_fall = options.separate_fall && r.step.rises && r.step.falls;
    fp.directions = Directions(r.step.rises, r.step.falls);
    // The step's own noise, first from its sample-to-sample changes, then from the grid optimum's
    // residuals, then from its fit: the robust spread of what the model does not explain.
    const double floor = 1e-6 * (1.0 + std::fabs(levels[1]));
    sigma[i] = RobustSigma(s, grid_model, std::max(floor, 0.5 * sigma[i]));
    s.weight = 1.0 / sigma[i];
    if (!options.fit_each_step) continue;
    std::vector<std::vector<double>> model;
    r.fit = Solve(fp, options, &model);
    if (r.fit.fitted) {
      r.fitted_rad_s = model[0];
      sigma[i] = RobustSigma(s, model[0], floor);
      s.weight = 1.0 / sigma[i];
    }
  }

  // The joint fit; steps whose gaps turn out to lie over the fitted response are removed and the fit
  // repeated (the response window only grows, so this ends).
  double response_s = options.steps.response_window_s;
  std::vector<std::vector<double>> joint_model;
  std::vector<std::size_t> used;
  for (int round = 0; round < 4; ++round) {
    used.clear();
    bool rises = false, falls = false;
    for (std::size_t i = 0; i < n_steps; ++i) {
      if (!out.steps[i].step.quality.usable()) continue;
      used.push_back(i);
      rises |= out.steps[i].step.rises;
      falls |= out.steps[i].step.falls;
    }
    if (used.empty()) {
      out.joint = {};
      out.joint.message = "no usable step: every step is excluded (see the steps' reasons)";
      break;
    }
    std::vector<double> total(grid.size(), 0.0);
    for (const std::size_t i : used) {
      for (std::size_t g = 0; g < grid.size(); ++g) total[g] += grid_costs[i][g] / (sigma[i] * sigma[i]);
    }
    const std::size_t best = ArgMin(total);
    FitProblem fp;
    fp.rise_s = fp.fall_s = grid.time_constants_s[best / grid.delays_s.size()];
    fp.delay_s = grid.delays_s[best % grid.delays_s.size()];
    fp.separate_fall = options.separate_fall && rises && falls;
    fp.shared_map = options.shared_throttle_map;
    fp.directions = Directions(rises, falls);
    std::vector<double> basis;
    for (const std::size_t i : used) {
      Levels levels;
      SolveLevels(segments[i], fp.rise_s, fp.delay_s, basis, levels);
      fp.segments.push_back(&segments[i]);
      fp.levels.push_back(levels);
    }
    out.joint = Solve(fp, options, &joint_model);
    if (!out.joint.fitted) break;
    const double slowest = std::max(out.joint.time_constant_s.value,
                                    fp.separate_fall ? out.joint.time_constant_fall_s.value : 0.0);
    const double fitted_response = out.joint.delay_s.value + 3.0 * slowest;
    if (fitted_response <= response_s) break;
    response_s = fitted_response;
    std::vector<MotorStep> check;
    for (const StepResult& r : out.steps) check.push_back(r.step);
    CheckGapsOverResponse(response_s, check);
    bool removed = false;
    for (std::size_t i = 0; i < n_steps; ++i) {
      const bool was = out.steps[i].step.quality.usable();
      // Keep the other flags; take the gap verdict of the wider window.
      StepQuality& q = out.steps[i].step.quality;
      const unsigned others = q.flags & ~(kExcludeLoggingGap | kWarnGap);
      q.flags = others | (check[i].quality.flags & (kExcludeLoggingGap | kWarnGap));
      q.gap_over_response = check[i].quality.gap_over_response;
      q.gap_after_step_s = check[i].quality.gap_after_step_s;
      if (was && !q.usable()) removed = true;
    }
    if (!removed) break;
    char note[160];
    std::snprintf(note, sizeof note,
                  "the fitted response (delay + 3 T_m = %.0f ms) is longer than the %.0f ms gap window: steps with "
                  "a gap within it were removed and the joint fit repeated",
                  1e3 * response_s, 1e3 * options.steps.response_window_s);
    out.notes.push_back(note);
  }

  // Per-step verdicts, the joint model at every step, and the excluded steps' predictions.
  std::vector<double> basis;
  for (std::size_t i = 0; i < n_steps; ++i) {
    StepResult& r = out.steps[i];
    const auto u = std::find(used.begin(), used.end(), i);
    r.used = out.joint.fitted && u != used.end();
    if (!r.step.quality.usable()) {
      r.excluded_because = ExcludedBecause(r.step.quality.flags, r.step.quality);
      if (r.fit.fitted || !r.fit.message.empty()) {  // fitted before the wider window removed it
        r.fit = {};
        r.fit.message = "not fitted: " + r.excluded_because;
        r.fitted_rad_s.clear();
      } else {
        r.fit.message = "not fitted: " + r.excluded_because;
      }
    } else if (!out.joint.fitted) {
      r.excluded_because = "the joint fit failed";
    }
    if (r.used) {
      r.joint_rad_s = joint_model[u - used.begin()];
    } else if (out.joint.fitted && segments[i].time_s.size() >= 2 &&
               !(r.step.quality.flags & (kExcludeNotDriven | kExcludeStopped))) {  // the model has no meaning there
      const bool fall_only = r.step.falls && !r.step.rises && out.joint.separate_fall;
      const double tc = fall_only ? out.joint.time_constant_fall_s.value : out.joint.time_constant_s.value;
      Levels levels;
      SolveLevels(segments[i], tc, out.joint.delay_s.value, basis, levels, &r.joint_rad_s);
    }
  }

  // What the samples after a gap say: if the speed there is far behind (or ahead of) the joint
  // model's prediction, the response did not start at the logged command time, and the gap steps
  // could not have been fitted with this model anyway.
  int checked = 0, behind = 0;
  std::vector<double> measured_done, model_done;
  for (StepResult& r : out.steps) {
    const StepQuality& q = r.step.quality;
    if (!(q.flags & kExcludeLoggingGap) || r.joint_rad_s.size() != r.time_s.size() || r.time_s.size() < 3) continue;
    const double after = q.gap_over_response.start_s + q.gap_over_response.length_s;
    const auto it = std::lower_bound(r.time_s.begin(), r.time_s.end(), after - 1e-12);
    if (it == r.time_s.end()) continue;
    const std::size_t j = static_cast<std::size_t>(it - r.time_s.begin());
    const double m0 = r.measured_rad_s.front(), m1 = r.measured_rad_s.back();
    const double p0 = r.joint_rad_s.front(), p1 = r.joint_rad_s.back();
    if (!(std::fabs(m1 - m0) > 0.0) || !(std::fabs(p1 - p0) > 0.0)) continue;
    r.gap_checked = true;
    r.done_after_gap_measured = (r.measured_rad_s[j] - m0) / (m1 - m0);
    r.done_after_gap_model = (r.joint_rad_s[j] - p0) / (p1 - p0);
    ++checked;
    behind += std::fabs(r.done_after_gap_measured - r.done_after_gap_model) > 0.2;
    measured_done.push_back(r.done_after_gap_measured);
    model_done.push_back(r.done_after_gap_model);
  }
  if (behind > 0) {
    std::sort(measured_done.begin(), measured_done.end());
    std::sort(model_done.begin(), model_done.end());
    char note[320];
    std::snprintf(note, sizeof note,
                  "at the first sample after the gap, %d of %d gap steps are more than 20 %% of their change away from "
                  "the joint model (median %.0f %% done, model %.0f %%): their response does not start at the logged "
                  "command time, so neither their time constant nor their delay can be read from this log",
                  behind, checked, 100.0 * measured_done[measured_done.size() / 2], 100.0 * model_done[model_done.size() / 2]);
    out.notes.push_back(note);
  }

  int excluded = 0;
  for (const StepResult& r : out.steps) excluded += !r.used;
  if (excluded > 0) {
    out.notes.push_back(std::to_string(excluded) + " of " + std::to_string(n_steps) +
                        " steps left out of the fits (reasons in the table)");
  }
  if (out.joint.fitted && out.joint.directions != "both") {
    out.notes.push_back("only " + out.joint.directions + " steps were usable: the one time constant comes from " +
                        out.joint.directions + " steps and is written for both directions");
  }
  if (out.joint.fitted) {
    if (options.shared_throttle_map) {
      out.map.slope_rad_s = out.joint.maps[0].slope_rad_s;
      out.map.offset_rad_s = out.joint.maps[0].offset_rad_s;
    } else {
      out.map = LineThroughMaps(out.joint.maps);
    }
  }
  std::vector<double> speeds;
  for (const MotorChannel& c : channels) speeds.insert(speeds.end(), c.speed_rad_s.begin(), c.speed_rad_s.end());
  out.speed_min_rad_s = Percentile(speeds, 0.005);
  out.speed_max_rad_s = Percentile(speeds, 0.995);
  out.total_time_s = Seconds(start);
  return out;
}

}  // namespace quadtune
