// Sine-dwell loop-break measurement of L(jω) and the margins read off it (see margins.hpp for the
// method and its sources). Each dwell starts from hover with a fresh controller, so the dwells are
// independent and the result does not depend on their order.
//
// Why the pieces are as they are:
// * The dwell frequency is nudged so that the Fourier window holds exactly K periods in N samples of
//   the break point's own rate: the sampled cos/sin are then exactly orthogonal over the window, and the
//   injection and the fit share the phase reference θ_m = 2π·(K·m mod N)/N.
// * The fit is a least-squares fit of a + b·t + the first three harmonics, streamed into 8×8 normal
//   equations (no stored trajectories): the linear term absorbs what is left of the slow closed-loop
//   modes (the position integrators) after settling, which a plain projection would fold into the
//   first harmonic; the 2nd and 3rd harmonics measure the nonlinearity; what none of them explains
//   (the residual) is what a self-oscillation or an unsettled transient leaves.
// * The injection is faded in with a raised cosine over the first half of the settling time, so that it
//   excites the slow modes far less than a sine switched on at full amplitude.
// * The phase is unwrapped along the sweep; a phase crossover is any crossing of an odd multiple of
//   180°, so the branch chosen for display does not matter.
// * Upper and lower gain margins: for a closed loop that is stable (the measurement runs it, so it is),
//   scaling L by k first destabilises it at k = 1/|L| of the phase crossover nearest to 0 dB on each side.
#include "analysis/margins.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <variant>

#include <Eigen/Cholesky>

#include "core/simulator.hpp"

namespace quadtune {
namespace {

constexpr double kPi = std::numbers::pi;
using Break = LoopId::Kind;
constexpr double kMaxPhaseStepDeg = 45.0;  // between neighbouring dwells, else refine

/// One dwell: K periods in N break-point samples after S settling samples.
struct DwellPlan {
  Break loop = Break::kRate;
  int axis = 0;
  double amplitude = 0.0;
  long window = 0;        // N
  int periods = 0;        // K
  long settle = 0;        // S
  double break_hz = 0.0;  // sample rate of the break point
  int physics_per_control = 1;
  int controls_per_break = 1;
  [[nodiscard]] double frequency_rad_s() const { return 2.0 * kPi * periods * break_hz / static_cast<double>(window); }
  /// θ_m of break-point sample m, reduced exactly before scaling.
  [[nodiscard]] double Angle(long m) const {
    return 2.0 * kPi * static_cast<double>((periods * m) % window) / static_cast<double>(window);
  }
};

/// Streamed least-squares fit of x ≈ a + b·t + Σ_{k=1..3} (c_k·cos kθ + d_k·sin kθ) for two signals
/// (u_c and u). Harmonics whose frequency would reach the Nyquist frequency are left out.
class HarmonicFit {
 public:
  static constexpr int kHarmonics = 3;
  static constexpr int kRegressors = 2 + 2 * kHarmonics;
  using Vector = Eigen::Matrix<double, kRegressors, 1>;

  explicit HarmonicFit(const DwellPlan& plan)
      : plan_(plan),
        harmonics_(static_cast<int>(std::min<long>(kHarmonics, (plan.window - 1) / (2L * plan.periods)))) {}

  void Add(long m, double controller_output, double plant_input) {
    const double half = 0.5 * static_cast<double>(plan_.window - 1);
    const double t = (static_cast<double>(m - plan_.settle) - half) / std::max(half, 1.0);  // in [−1, 1]
    const double theta = plan_.Angle(m), c1 = std::cos(theta), s1 = std::sin(theta);
    Vector r = Vector::Zero();
    r.head<4>() << 1.0, t, c1, s1;
    double c = c1, s = s1;
    for (int k = 2; k <= harmonics_; ++k) {  // cos kθ, sin kθ by the angle-sum recurrence
      const double ck = c * c1 - s * s1, sk = s * c1 + c * s1;
      c = ck, s = sk;
      r.segment<2>(2 * k) << c, s;
    }
    normal_.noalias() += r * r.transpose();
    rhs_.col(0) += r * controller_output;
    rhs_.col(1) += r * plant_input;
    squares_[0] += controller_output * controller_output;
    squares_[1] += plant_input * plant_input;
  }

  /// L = −U_c/U, and the harmonic distortion and the residual of the worse signal.
  [[nodiscard]] FrequencyPoint Solve() const {
    Eigen::Matrix<double, kRegressors, kRegressors> normal = normal_;
    for (int i = 2 + 2 * harmonics_; i < kRegressors; ++i) normal(i, i) = 1.0;  // unused: β = 0
    const Eigen::Matrix<double, kRegressors, 2> beta = normal.ldlt().solve(rhs_);
    FrequencyPoint p;
    p.frequency_rad_s = plan_.frequency_rad_s();
    std::complex<double> first[2];
    for (int j = 0; j < 2; ++j) {
      first[j] = {beta(2, j), -beta(3, j)};  // c·cos θ + d·sin θ = Re((c − jd)·e^{jθ})
      const double first_energy = 0.5 * std::norm(first[j]);
      const double higher_energy = 0.5 * beta.col(j).tail<kRegressors - 4>().squaredNorm();
      const double residual =
          std::max(squares_[j] - beta.col(j).dot(rhs_.col(j)), 0.0) / static_cast<double>(plan_.window);
      p.harmonic_distortion = std::max(p.harmonic_distortion, Ratio(higher_energy, first_energy));
      p.residual = std::max(p.residual, Ratio(residual, first_energy));
    }
    p.open_loop = -first[0] / first[1];
    return p;
  }

 private:
  static double Ratio(double energy, double reference) {
    return reference > 0.0 ? std::sqrt(energy / reference) : kNoMargin;
  }

  DwellPlan plan_;
  int harmonics_;
  Eigen::Matrix<double, kRegressors, kRegressors> normal_ = Eigen::Matrix<double, kRegressors, kRegressors>::Zero();
  Eigen::Matrix<double, kRegressors, 2> rhs_ = Eigen::Matrix<double, kRegressors, 2>::Zero();
  double squares_[2] = {0.0, 0.0};
};

struct DwellOutcome {
  SimulationStatus status = SimulationStatus::kCompleted;
  double end_time_s = 0.0;
  FrequencyPoint point;
};

/// w_m = A·ramp(m)·sin θ_m, the ramp a raised cosine over the first half of the settling samples.
double Injection(const DwellPlan& plan, long m) {
  const long ramp = plan.settle / 2;
  const double fade = m < ramp ? 0.5 * (1.0 - std::cos(kPi * static_cast<double>(m) / static_cast<double>(ramp))) : 1.0;
  return plan.amplitude * fade * std::sin(plan.Angle(m));
}

LoopInjection InjectionAt(const DwellPlan& plan, double w) {
  LoopInjection injection;
  if (plan.loop == Break::kRate) {
    injection.angular_acceleration_B_rad_s2[plan.axis] = w;
  } else {
    injection.acceleration_W_m_s2[plan.axis] = w;
  }
  return injection;
}

double ControllerOutput(const ControllerTelemetry& telemetry, const DwellPlan& plan) {
  return plan.loop == Break::kRate ? telemetry.angular_acceleration_sp_B_rad_s2[plan.axis]
                                   : telemetry.acceleration_sp_W_m_s2[plan.axis];
}

/// The closed loop from hover with the injection; the break point is sampled on the updates where its
/// loop runs (the first of every `controls_per_break`), which is also when the injection is read.
template <class Controller>
DwellOutcome RunDwell(Controller& controller, Plant& plant, const DwellPlan& plan, const Setpoint& setpoint) {
  const DivergenceCheck check(setpoint.position_W_m, SimulationOptions{});
  HarmonicFit fit(plan);
  DwellOutcome outcome;
  for (long m = 0; m < plan.settle + plan.window; ++m) {
    const double w = Injection(plan, m);
    const LoopInjection injection = InjectionAt(plan, w);
    for (int c = 0; c < plan.controls_per_break; ++c) {
      const Eigen::Vector4d command = controller.Update(plant.state(), setpoint, injection);
      if (c == 0 && m >= plan.settle) {
        const double u_c = ControllerOutput(controller.telemetry(), plan);
        fit.Add(m, u_c, u_c + w);
      }
      for (int k = 0; k < plan.physics_per_control; ++k) {
        plant.Step(command);
        outcome.status = check(plant.state());
        if (outcome.status != SimulationStatus::kCompleted) {
          outcome.end_time_s = plant.time_s();
          return outcome;
        }
      }
    }
  }
  outcome.end_time_s = plant.time_s();
  outcome.point = fit.Solve();
  return outcome;
}

template <class Params>
using ControllerFor =
    std::conditional_t<std::is_same_v<Params, CascadeParams>, CascadeController,
                       std::conditional_t<std::is_same_v<Params, DclipidParams>, DclipidController, PidController>>;

DwellOutcome Dwell(const Airframe& airframe, const ControllerParams& params, const DwellPlan& plan,
                   const MarginOptions& options) {
  return std::visit(
      [&](const auto& p) {
        ControllerFor<std::decay_t<decltype(p)>> controller(airframe, p);
        Plant plant(options.plant_airframe ? *options.plant_airframe : airframe, 1.0 / options.physics_rate_hz);
        plant.ResetToHover(options.hover_position_W_m);
        const Setpoint setpoint{.position_W_m = options.hover_position_W_m, .yaw_rad = 0.0};
        return RunDwell(controller, plant, plan, setpoint);
      },
      params);
}

/// Rate of the controller's innermost update and of the loop whose output is the break point [Hz].
struct Rates {
  double update_hz, break_hz;
};

Rates RatesOf(const ControllerParams& params, Break loop) {
  return std::visit(
      [&](const auto& p) {
        const LoopRates& r = p.loop_rates_hz;
        const double update =
            std::is_same_v<std::decay_t<decltype(p)>, PidControllerParams> ? r.attitude_hz : r.rate_hz;
        return Rates{update, loop == Break::kRate ? update : r.position_hz};
      },
      params);
}

/// The dwell nearest to `frequency_rad_s` with whole periods in whole samples.
DwellPlan PlanDwell(double frequency_rad_s, const DwellPlan& base, const MarginOptions& options) {
  DwellPlan plan = base;
  plan.periods = options.measure_periods;
  const double samples_per_period = 2.0 * kPi * base.break_hz / frequency_rad_s;
  plan.window = std::max(std::lround(samples_per_period * plan.periods), 2L * plan.periods + 1);
  const double settle_periods_samples = options.settle_periods * static_cast<double>(plan.window) / plan.periods;
  plan.settle = std::lround(std::ceil(std::max(settle_periods_samples, options.min_settle_s * base.break_hz)));
  return plan;
}

std::string Fixed(double value, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << value;
  return s.str();
}

std::string Range(const std::vector<FrequencyPoint>& r) {
  return "[" + Fixed(r.front().frequency_rad_s, 3) + ", " + Fixed(r.back().frequency_rad_s, 3) + "] rad/s";
}

double WrapDegrees(double deg) {  // to (−180, 180]
  const double wrapped = std::remainder(deg, 360.0);
  return wrapped <= -180.0 ? wrapped + 360.0 : wrapped;
}

/// Magnitude, sensitivity and the phase unwrapped along the sweep.
void FillDerived(std::vector<FrequencyPoint>& r) {
  double previous_arg = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    FrequencyPoint& p = r[i];
    const double arg = std::arg(p.open_loop) * 180.0 / kPi;
    p.magnitude_db = 20.0 * std::log10(std::abs(p.open_loop));
    p.sensitivity = 1.0 / std::abs(1.0 + p.open_loop);
    p.phase_deg = i == 0 ? (arg > 0.0 ? arg - 360.0 : arg) : r[i - 1].phase_deg + WrapDegrees(arg - previous_arg);
    previous_arg = arg;
  }
}

struct Crossing {
  double frequency_rad_s, value;  // value: phase [deg] at a gain crossover, gain [dB] at a phase crossover
  std::size_t interval;           // between points interval and interval + 1
};

/// Linear interpolation in log-frequency between points i and i + 1 at fraction f.
Crossing Interpolate(const std::vector<FrequencyPoint>& r, std::size_t i, double f, double a, double b) {
  const double lw =
      std::log(r[i].frequency_rad_s) + f * (std::log(r[i + 1].frequency_rad_s) - std::log(r[i].frequency_rad_s));
  return {std::exp(lw), a + f * (b - a), i};
}

std::vector<Crossing> GainCrossovers(const std::vector<FrequencyPoint>& r) {
  std::vector<Crossing> out;
  for (std::size_t i = 0; i + 1 < r.size(); ++i) {
    const double a = r[i].magnitude_db, b = r[i + 1].magnitude_db;
    if ((a > 0.0) != (b > 0.0)) out.push_back(Interpolate(r, i, a / (a - b), r[i].phase_deg, r[i + 1].phase_deg));
  }
  return out;
}

std::vector<Crossing> PhaseCrossovers(const std::vector<FrequencyPoint>& r) {
  std::vector<Crossing> out;
  for (std::size_t i = 0; i + 1 < r.size(); ++i) {
    const double a = r[i].phase_deg, b = r[i + 1].phase_deg;
    // Odd multiples of 180° in [min(a,b), max(a,b)).
    for (double c = 360.0 * std::ceil((std::min(a, b) - 180.0) / 360.0) + 180.0; c < std::max(a, b); c += 360.0) {
      out.push_back(Interpolate(r, i, (c - a) / (b - a), r[i].magnitude_db, r[i + 1].magnitude_db));
    }
  }
  return out;
}

bool AtEdge(const Crossing& c, const std::vector<FrequencyPoint>& r) {
  return c.interval == 0 || c.interval + 2 == r.size();
}

void SetPhaseMargin(LoopMargins& m) {
  const std::vector<FrequencyPoint>& r = m.response;
  const std::vector<Crossing> crossings = GainCrossovers(r);
  if (crossings.empty()) {
    m.warnings.push_back(std::string("no gain crossover in ") + Range(r) + " (|L| stays " +
                         (r.front().magnitude_db > 0.0 ? "above" : "below") + " 1): phase margin none");
    return;
  }
  for (const Crossing& c : crossings) {
    const double pm = WrapDegrees(c.value + 180.0);
    if (pm < m.phase_margin_deg) {
      m.phase_margin_deg = pm;
      m.gain_crossover_rad_s = c.frequency_rad_s;
    }
    m.delay_margin_s = std::min(m.delay_margin_s, std::max(pm, 0.0) * kPi / 180.0 / c.frequency_rad_s);
    if (AtEdge(c, r)) {
      m.warnings.push_back("gain crossover at the edge of the swept range (" + Fixed(c.frequency_rad_s, 3) + " rad/s)");
    }
  }
}

void SetGainMargins(LoopMargins& m) {
  const std::vector<FrequencyPoint>& r = m.response;
  const std::vector<Crossing> crossings = PhaseCrossovers(r);
  for (const Crossing& c : crossings) {
    const double gm = -c.value;
    if (gm > 0.0 && gm < m.gain_margin_db) {
      m.gain_margin_db = gm;
      m.phase_crossover_rad_s = c.frequency_rad_s;
    } else if (gm <= 0.0 && gm > m.lower_gain_margin_db) {
      m.lower_gain_margin_db = gm;
      m.lower_phase_crossover_rad_s = c.frequency_rad_s;
    }
    if (AtEdge(c, r)) {
      m.warnings.push_back("phase crossover at the edge of the swept range (" + Fixed(c.frequency_rad_s, 3) + " rad/s)");
    }
  }
  for (const FrequencyPoint* end : {&r.front(), &r.back()}) {  // a crossover just outside the range?
    const double to_crossing = std::fabs(WrapDegrees(end->phase_deg + 180.0));
    if (crossings.empty() && to_crossing < 20.0) {
      m.warnings.push_back("phase within " + Fixed(to_crossing, 1) + " deg of -180 at " +
                           Fixed(end->frequency_rad_s, 3) + " rad/s: a phase crossover may lie outside the range");
    }
  }
}

void SetPeakSensitivity(LoopMargins& m) {
  const auto peak =
      std::max_element(m.response.begin(), m.response.end(),
                       [](const FrequencyPoint& a, const FrequencyPoint& b) { return a.sensitivity < b.sensitivity; });
  m.peak_sensitivity = peak->sensitivity;
  m.peak_sensitivity_db = 20.0 * std::log10(peak->sensitivity);
  m.peak_sensitivity_rad_s = peak->frequency_rad_s;
  if (peak == m.response.begin() || peak + 1 == m.response.end()) {
    m.warnings.push_back("peak sensitivity at the edge of the swept range (" + Fixed(peak->frequency_rad_s, 3) +
                         " rad/s): it may be larger outside");
  }
}

/// Frequencies worth a dwell of their own: the crossovers that set the margins and the vertex of a
/// parabola (in log-frequency) through the sensitivity peak and its neighbours.
std::vector<double> RefinementTargets(const LoopMargins& m) {
  std::vector<double> targets;
  for (const std::optional<double>& w :
       {m.gain_crossover_rad_s, m.phase_crossover_rad_s, m.lower_phase_crossover_rad_s}) {
    if (w) targets.push_back(*w);
  }
  const std::vector<FrequencyPoint>& r = m.response;
  for (std::size_t i = 1; i + 1 < r.size(); ++i) {
    if (r[i].frequency_rad_s != m.peak_sensitivity_rad_s) continue;
    const double x0 = std::log(r[i - 1].frequency_rad_s), x1 = std::log(r[i].frequency_rad_s),
                 x2 = std::log(r[i + 1].frequency_rad_s);
    const double y0 = std::log(r[i - 1].sensitivity), y1 = std::log(r[i].sensitivity),
                 y2 = std::log(r[i + 1].sensitivity);
    const double d01 = (y1 - y0) / (x1 - x0), d12 = (y2 - y1) / (x2 - x1), curvature = (d12 - d01) / (x2 - x0);
    if (curvature < 0.0) targets.push_back(std::exp(0.5 * (x0 + x1) - 0.5 * d01 / curvature));
  }
  // Split intervals across which the phase turns fast (a lightly damped pair): the unwrapping and the
  // interpolation both assume a smooth phase between neighbours.
  for (std::size_t i = 0; i + 1 < r.size(); ++i) {
    if (std::fabs(r[i + 1].phase_deg - r[i].phase_deg) > kMaxPhaseStepDeg) {
      targets.push_back(std::sqrt(r[i].frequency_rad_s * r[i + 1].frequency_rad_s));
    }
  }
  // Drop targets that an existing dwell already covers.
  std::erase_if(targets, [&](double w) {
    return std::any_of(r.begin(), r.end(),
                       [&](const FrequencyPoint& p) { return std::fabs(p.frequency_rad_s / w - 1.0) < 1e-3; });
  });
  return targets;
}

/// Frequencies outside a narrow sweep worth one dwell (SweepOptions::reach_*): on a side where the Ms
/// peak is the end dwell, a crossover lies in the end interval, |L| puts the gain crossover beyond the
/// range or the phase ends within 20° of −180° without a phase crossover.
std::vector<double> ReachTargets(const LoopMargins& m, const SweepOptions& sweep) {
  const std::vector<FrequencyPoint>& r = m.response;
  const std::size_t last = r.size() - 2;
  bool low = m.peak_sensitivity_rad_s == r.front().frequency_rad_s;
  bool high = m.peak_sensitivity_rad_s == r.back().frequency_rad_s;
  const std::vector<Crossing> gains = GainCrossovers(r), phases = PhaseCrossovers(r);
  for (const std::vector<Crossing>* crossings : {&gains, &phases}) {
    for (const Crossing& c : *crossings) low = low || c.interval == 0, high = high || c.interval == last;
  }
  if (gains.empty()) low = low || r.front().magnitude_db < 0.0, high = high || r.back().magnitude_db > 0.0;
  auto near_crossing = [](const FrequencyPoint& p) { return std::fabs(WrapDegrees(p.phase_deg + 180.0)) < 20.0; };
  if (phases.empty()) low = low || near_crossing(r.front()), high = high || near_crossing(r.back());
  std::vector<double> out;
  if (low && sweep.reach_min_rad_s > 0.0 && sweep.reach_min_rad_s < r.front().frequency_rad_s) {
    out.push_back(sweep.reach_min_rad_s);
  }
  if (high && sweep.reach_max_rad_s > r.back().frequency_rad_s) out.push_back(sweep.reach_max_rad_s);
  return out;
}

const char* AxisName(Break loop, int axis) {
  static constexpr const char* kRate[] = {"roll", "pitch", "yaw"};
  static constexpr const char* kPosition[] = {"x", "y", "z"};
  return loop == Break::kRate ? kRate[axis] : kPosition[axis];
}

std::string UnitOf(const std::string& loop) { return loop.rfind("rate", 0) == 0 ? "rad/s^2" : "m/s^2"; }

/// The dwell with the largest `field`, and how many exceed `limit`.
std::pair<const FrequencyPoint*, std::size_t> Worst(const std::vector<FrequencyPoint>& r, double FrequencyPoint::*field,
                                                    double limit) {
  const FrequencyPoint* worst = &r.front();
  std::size_t above = 0;
  for (const FrequencyPoint& p : r) {
    above += p.*field > limit ? 1 : 0;
    if (p.*field > worst->*field) worst = &p;
  }
  return {worst, above};
}

/// A residual beyond the limit means the loop does not answer periodically at ω (self-oscillation,
/// instability held by the clamps, a slow transient): invalid when it is so at most dwells. Harmonics
/// mean a nonlinear answer: the describing function is still the first harmonic, so only a warning.
void JudgeWaveforms(LoopMargins& m, const MarginOptions& options) {
  const std::string n = " of " + std::to_string(m.response.size()) + " dwells";
  auto worst_text = [](const FrequencyPoint& p, double value) {
    return " (worst " + Fixed(100.0 * value, 0) + " % at " + Fixed(p.frequency_rad_s, 3) + " rad/s)";
  };
  const auto [noisy, noisy_count] = Worst(m.response, &FrequencyPoint::residual, options.max_residual);
  if (noisy_count > 0) {
    const std::string what = std::to_string(noisy_count) + n + " with a non-periodic residual beyond " +
                             Fixed(100.0 * options.max_residual, 0) + " %" + worst_text(*noisy, noisy->residual);
    if (2 * noisy_count > m.response.size()) {
      m.valid = false;
      m.warnings.clear();  // about a response that is not one
      m.note = what +
               ": the closed loop does not answer the injection periodically (self-oscillation, instability "
               "bounded by the clamps, or an unsettled transient)";
      return;
    }
    m.warnings.push_back(what);
  }
  const auto [bent, bent_count] =
      Worst(m.response, &FrequencyPoint::harmonic_distortion, options.max_harmonic_distortion);
  if (bent_count > 0) {
    m.warnings.push_back(std::to_string(bent_count) + n + " with harmonics beyond " +
                         Fixed(100.0 * options.max_harmonic_distortion, 0) + " % of the first" +
                         worst_text(*bent, bent->harmonic_distortion) + ": nonlinear at this amplitude");
  }
}

LoopMargins Analyse(const std::vector<FrequencyPoint>& response, const MarginOptions& options) {
  LoopMargins m = MarginsFromResponse(response);
  if (m.valid) JudgeWaveforms(m, options);
  return m;
}

/// Measures the dwells at `frequencies` into `response`; false (with `note`) if the loop diverged.
bool MeasureDwells(const Airframe& airframe, const ControllerParams& params, const DwellPlan& base,
                   const MarginOptions& options, const std::vector<double>& frequencies,
                   std::vector<FrequencyPoint>& response, std::string& note) {
  for (double w : frequencies) {
    const DwellPlan plan = PlanDwell(w, base, options);
    const DwellOutcome outcome = Dwell(airframe, params, plan, options);
    if (outcome.status != SimulationStatus::kCompleted) {
      note = "closed loop " + std::string(ToString(outcome.status)) + " at t = " + Fixed(outcome.end_time_s, 3) +
             " s of the dwell at " + Fixed(plan.frequency_rad_s(), 3) +
             " rad/s: unstable (or not stable at this amplitude)";
      return false;
    }
    response.push_back(outcome.point);
  }
  return true;
}

LoopMargins MeasureLoop(const Airframe& airframe, const ControllerParams& params, Break loop, int axis,
                        const MarginOptions& options) {
  options.Validate();
  if (axis < 0 || axis > 2)
    throw std::invalid_argument("margins: expected an axis 0, 1 or 2, found " + std::to_string(axis));
  const SweepOptions& sweep = loop == Break::kRate ? options.rate : options.position;
  const Rates rates = RatesOf(params, loop);
  const char* name = loop == Break::kRate ? "rate" : "position";
  const double highest = std::max(sweep.max_rad_s, sweep.reach_max_rad_s);
  if (!(highest < kPi * rates.break_hz)) {
    throw std::invalid_argument(std::string(name) + ".max_rad_s: expected below the loop's Nyquist frequency " +
                                Fixed(kPi * rates.break_hz, 1) + " rad/s, found " + Fixed(highest, 1));
  }
  DwellPlan base{
      .loop = loop,
      .axis = axis,
      .amplitude = sweep.amplitude,
      .break_hz = rates.break_hz,
      .physics_per_control =
          WholeRatio(options.physics_rate_hz, rates.update_hz, "margins: physics rate / controller rate"),
      .controls_per_break = WholeRatio(rates.update_hz, rates.break_hz, "margins: controller rate / loop rate")};
  std::vector<double> frequencies(static_cast<std::size_t>(sweep.points));
  const double ratio = std::log(sweep.max_rad_s / sweep.min_rad_s) / (sweep.points - 1);
  for (int i = 0; i < sweep.points; ++i) frequencies[i] = sweep.min_rad_s * std::exp(ratio * i);

  std::vector<FrequencyPoint> response;
  std::string note;
  bool completed = MeasureDwells(airframe, params, base, options, frequencies, response, note);
  LoopMargins m = completed ? Analyse(response, options) : LoopMargins{};
  if (completed && m.valid) {
    const std::vector<double> reach = ReachTargets(m, sweep);
    if (!reach.empty()) {
      completed = MeasureDwells(airframe, params, base, options, reach, response, note);
      if (completed) m = Analyse(response, options);
    }
  }
  for (int pass = 0; completed && m.valid && pass < options.refine_passes; ++pass) {
    completed = MeasureDwells(airframe, params, base, options, RefinementTargets(m), response, note);
    if (completed) m = Analyse(response, options);
  }
  if (!completed) {
    m = LoopMargins{};
    m.note = note;
  }
  m.loop = std::string(name) + " " + AxisName(loop, axis);
  m.amplitude = sweep.amplitude;
  m.describing_function = std::holds_alternative<DclipidParams>(params);
  return m;
}

}  // namespace

void MarginOptions::Validate() const {
  auto require = [](bool ok, const std::string& field, const std::string& expected, double found) {
    if (!ok)
      throw std::invalid_argument("margin options " + field + ": expected " + expected + ", found " + Fixed(found, 6));
  };
  for (const auto& [sweep, name] : {std::pair{&rate, "rate"}, std::pair{&position, "position"}}) {
    const std::string n = name;
    require(std::isfinite(sweep->amplitude) && sweep->amplitude > 0.0, n + ".amplitude", "a positive amplitude",
            sweep->amplitude);
    require(std::isfinite(sweep->min_rad_s) && sweep->min_rad_s > 0.0, n + ".min_rad_s", "a positive frequency",
            sweep->min_rad_s);
    require(std::isfinite(sweep->max_rad_s) && sweep->max_rad_s > sweep->min_rad_s, n + ".max_rad_s",
            "a frequency above min_rad_s = " + Fixed(sweep->min_rad_s, 6), sweep->max_rad_s);
    require(sweep->points >= 2, n + ".points", "at least 2", sweep->points);
    require(sweep->reach_min_rad_s >= 0.0 && sweep->reach_min_rad_s <= sweep->min_rad_s, n + ".reach_min_rad_s",
            "0 or a frequency up to min_rad_s", sweep->reach_min_rad_s);
    require(sweep->reach_max_rad_s == 0.0 || sweep->reach_max_rad_s >= sweep->max_rad_s, n + ".reach_max_rad_s",
            "0 or a frequency from max_rad_s", sweep->reach_max_rad_s);
  }
  require(settle_periods >= 0, "settle_periods", "at least 0", settle_periods);
  require(std::isfinite(min_settle_s) && min_settle_s >= 0.0, "min_settle_s", "a time >= 0 s", min_settle_s);
  require(measure_periods >= 1, "measure_periods", "at least 1", measure_periods);
  require(std::isfinite(physics_rate_hz) && physics_rate_hz > 0.0, "physics_rate_hz", "a positive rate",
          physics_rate_hz);
  require(hover_position_W_m.allFinite(), "hover_position_W_m", "finite coordinates", hover_position_W_m.norm());
  require(max_residual > 0.0, "max_residual", "a positive fraction", max_residual);
  require(max_harmonic_distortion > 0.0, "max_harmonic_distortion", "a positive fraction", max_harmonic_distortion);
  require(refine_passes >= 0, "refine_passes", "at least 0", refine_passes);
}

LoopMargins MarginsFromResponse(std::vector<FrequencyPoint> response) {
  LoopMargins m;
  std::sort(response.begin(), response.end(),
            [](const FrequencyPoint& a, const FrequencyPoint& b) { return a.frequency_rad_s < b.frequency_rad_s; });
  FillDerived(response);
  m.response = std::move(response);
  if (m.response.size() < 2) {
    m.note = "fewer than two dwells";
    return m;
  }
  m.valid = true;
  SetPhaseMargin(m);
  SetGainMargins(m);
  SetPeakSensitivity(m);
  return m;
}

std::string LoopName(const LoopId& loop) {
  return std::string(loop.kind == Break::kRate ? "rate " : "position ") + AxisName(loop.kind, loop.axis);
}

std::string LoopKey(const LoopId& loop) {
  return std::string(loop.kind == Break::kRate ? "rate_" : "position_") + AxisName(loop.kind, loop.axis);
}

namespace {

/// `options` with each sweep's highest dwell below 0.8 of its loop's Nyquist frequency.
MarginOptions BelowNyquist(MarginOptions options, const ControllerParams& params, double physics_rate_hz) {
  options.physics_rate_hz = physics_rate_hz;
  for (const auto& [sweep, loop] : {std::pair{&options.rate, Break::kRate}, std::pair{&options.position, Break::kPosition}}) {
    const double highest = 0.8 * kPi * RatesOf(params, loop).break_hz;
    sweep->max_rad_s = std::min(sweep->max_rad_s, highest);
    if (sweep->reach_max_rad_s > 0.0) sweep->reach_max_rad_s = std::min(sweep->reach_max_rad_s, highest);
  }
  return options;
}

}  // namespace

MarginOptions FullMarginOptions(const ControllerParams& params, double physics_rate_hz) {
  return BelowNyquist(MarginOptions{}, params, physics_rate_hz);
}

MarginOptions CoarseMarginOptions(const ControllerParams& params, double physics_rate_hz) {
  MarginOptions o;
  o.rate = {.amplitude = 2.0, .min_rad_s = 5.0, .max_rad_s = 300.0, .points = 6, .reach_min_rad_s = 1.0};
  o.position = {.amplitude = 0.2, .min_rad_s = 0.5, .max_rad_s = 20.0, .points = 5, .reach_min_rad_s = 0.2};
  o.settle_periods = 2;
  o.min_settle_s = 0.5;
  o.measure_periods = 2;
  o.refine_passes = 2;
  return BelowNyquist(o, params, physics_rate_hz);
}

LoopMargins MeasureLoopMargins(const Airframe& airframe, const ControllerParams& params, const LoopId& loop,
                               const MarginOptions& options) {
  return MeasureLoop(airframe, params, loop.kind, loop.axis, options);
}

LoopMargins MeasureRateLoopMargins(const Airframe& airframe, const ControllerParams& params, int axis,
                                   const MarginOptions& options) {
  return MeasureLoop(airframe, params, Break::kRate, axis, options);
}

LoopMargins MeasurePositionLoopMargins(const Airframe& airframe, const ControllerParams& params, int axis,
                                       const MarginOptions& options) {
  return MeasureLoop(airframe, params, Break::kPosition, axis, options);
}

AxisMargins MeasureAllMargins(const Airframe& airframe, const ControllerParams& params, const MarginOptions& options) {
  AxisMargins all;
  for (int axis = 0; axis < 3; ++axis) {
    all.rate[axis] = MeasureRateLoopMargins(airframe, params, axis, options);
    all.position[axis] = MeasurePositionLoopMargins(airframe, params, axis, options);
  }
  return all;
}

std::string LoopMargins::BriefReport() const {
  if (!valid) return loop + ": not measured: " + note;
  auto at = [](double value, const std::optional<double>& w, const std::string& unit, int digits) {
    return w ? Fixed(value, digits) + unit + " @ " + Fixed(*w, 3) + " rad/s" : std::string("none");
  };
  std::string s = loop + ": GM " + at(gain_margin_db, phase_crossover_rad_s, " dB", 1);
  if (lower_phase_crossover_rad_s) s += ", lower GM " + at(lower_gain_margin_db, lower_phase_crossover_rad_s, " dB", 1);
  s += ", PM " + at(phase_margin_deg, gain_crossover_rad_s, " deg", 1);
  s += ", Ms " + Fixed(peak_sensitivity, 2) + " (" + Fixed(peak_sensitivity_db, 1) + " dB) @ " +
       Fixed(peak_sensitivity_rad_s, 3) + " rad/s";
  s += describing_function ? " [describing-function estimate at A = " : " [A = ";
  s += Fixed(amplitude, 3) + " " + UnitOf(loop) + "]";
  return s;
}

bool MarginLimits::Any() const {
  return std::isfinite(min_gain_margin_db) || std::isfinite(min_phase_margin_deg) ||
         std::isfinite(max_peak_sensitivity_db) || std::isfinite(max_lower_gain_margin_db);
}

MarginLimits MarginLimits::Tightened(const MarginLimits& guard) const {
  MarginLimits t = *this;
  t.min_gain_margin_db += guard.min_gain_margin_db;  // ±∞ stays ±∞
  t.min_phase_margin_deg += guard.min_phase_margin_deg;
  t.max_peak_sensitivity_db -= guard.max_peak_sensitivity_db;
  t.max_lower_gain_margin_db -= guard.max_lower_gain_margin_db;
  return t;
}

double MarginViolationOf(const LoopMargins& m, const MarginLimits& limits) {
  if (!m.valid) return kInvalidMarginViolation;
  double worst = -1.0;  // "met by a wide margin"; also when no limit is on
  auto shortfall = [&](double excess, double limit, double floor) {
    if (!std::isfinite(limit)) return;
    const double v = excess / std::max(std::fabs(limit), floor);
    worst = std::isnan(v) ? kInvalidMarginViolation : std::max(worst, std::min(v, 0.99 * kInvalidMarginViolation));
  };
  shortfall(limits.min_gain_margin_db - m.gain_margin_db, limits.min_gain_margin_db, 1.0);
  shortfall(limits.min_phase_margin_deg - m.phase_margin_deg, limits.min_phase_margin_deg, 1.0);
  shortfall(m.peak_sensitivity_db - limits.max_peak_sensitivity_db, limits.max_peak_sensitivity_db, 1.0);
  shortfall(m.lower_gain_margin_db - limits.max_lower_gain_margin_db, limits.max_lower_gain_margin_db, 1.0);
  return worst;
}

std::vector<MarginViolation> CheckMarginLimits(const LoopMargins& m, const MarginLimits& limits) {
  if (!m.valid) return {{.quantity = "valid", .message = m.loop + ": margins not measured: " + m.note}};
  std::vector<MarginViolation> out;
  auto below = [&](const char* quantity, const char* what, const char* unit, double measured, double limit) {
    if (!(measured >= limit)) {
      out.push_back({quantity, measured, limit,
                     m.loop + ": " + what + " " + Fixed(measured, 1) + unit + " below " + Fixed(limit, 1) + unit});
    }
  };
  auto above = [&](const char* quantity, const char* what, const char* unit, double measured, double limit) {
    if (!(measured <= limit)) {
      out.push_back({quantity, measured, limit,
                     m.loop + ": " + what + " " + Fixed(measured, 1) + unit + " above " + Fixed(limit, 1) + unit});
    }
  };
  below("gain_margin_db", "gain margin", " dB", m.gain_margin_db, limits.min_gain_margin_db);
  below("phase_margin_deg", "phase margin", " deg", m.phase_margin_deg, limits.min_phase_margin_deg);
  above("peak_sensitivity_db", "peak sensitivity", " dB", m.peak_sensitivity_db, limits.max_peak_sensitivity_db);
  above("lower_gain_margin_db", "lower gain margin", " dB", m.lower_gain_margin_db, limits.max_lower_gain_margin_db);
  return out;
}

}  // namespace quadtune
