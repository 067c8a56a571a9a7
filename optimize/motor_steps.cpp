#include "optimize/motor_steps.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/format.hpp"

namespace quadtune {
namespace {

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  double m = values[mid];
  if (values.size() % 2 == 0) m = 0.5 * (m + *std::max_element(values.begin(), values.begin() + mid));
  return m;
}

double Percentile(std::vector<double> values, double fraction) {
  if (values.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::lround(fraction * static_cast<double>(values.size() - 1)));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

// σ of white noise from sample-to-sample changes: a difference has σ·√2, and the median absolute
// value of a normal is 0.6745 σ. A quantised sensor can make most changes zero; then the noise is at
// most about half the quantum, taken as half the smallest non-zero change.
double NoiseFromDifferences(const std::vector<double>& speed, int begin, int end) {
  std::vector<double> changes;
  double smallest = INFINITY;
  for (int i = begin + 1; i < end; ++i) {
    const double d = std::fabs(speed[i] - speed[i - 1]);
    changes.push_back(d);
    if (d > 0.0) smallest = std::min(smallest, d);
  }
  const double sigma = 1.4826 * Median(changes) / std::sqrt(2.0);
  const double floor = std::isfinite(smallest) ? 0.5 * smallest : 1e-9;
  return std::max(sigma, floor);
}

// Repeated time stamps (some loggers write two rows per tick) do not count: a zero median would make
// every interval a gap.
double MedianInterval(const std::vector<double>& t) {
  std::vector<double> dt;
  dt.reserve(t.size());
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (t[i] > t[i - 1]) dt.push_back(t[i] - t[i - 1]);
  }
  return Median(dt);
}

int FirstAtOrAfter(const std::vector<double>& t, double time) {
  return static_cast<int>(std::lower_bound(t.begin(), t.end(), time) - t.begin());
}

int PastLastAtOrBefore(const std::vector<double>& t, double time) {
  return static_cast<int>(std::upper_bound(t.begin(), t.end(), time) - t.begin());
}

bool Driven(const MotorChannel& c, int i) { return c.driven.empty() || c.driven[i]; }

void Quality(const MotorChannel& c, double median_interval, const MotorStepOptions& o, MotorStep& step) {
  StepQuality& q = step.quality;
  const std::vector<double>& t = c.time_s;
  q.samples = step.end - step.begin;
  q.flags = 0;
  if (q.samples < 2) {
    q.flags |= kExcludeTooFewSamples;
    return;
  }
  q.duration_s = t[step.end - 1] - t[step.begin];
  const std::vector<double> stretch(t.begin() + step.begin, t.begin() + step.end);
  q.median_interval_s = MedianInterval(stretch);
  q.sample_rate_hz = q.median_interval_s > 0.0 ? 1.0 / q.median_interval_s : 0.0;
  q.max_interval_s = 0.0;
  for (int i = step.begin + 1; i < step.end; ++i) q.max_interval_s = std::max(q.max_interval_s, t[i] - t[i - 1]);
  q.gaps.clear();
  for (int i = step.begin + 1; i < step.end; ++i) {
    if (t[i] - t[i - 1] > o.gap_factor * median_interval) q.gaps.push_back({t[i - 1], t[i] - t[i - 1]});
  }
  double lo = INFINITY, hi = -INFINITY;
  int saturated = 0, stopped = 0, not_driven = 0, at_limit = 0;
  std::vector<double> speeds;
  for (int i = step.begin; i < step.end; ++i) {
    lo = std::min(lo, c.throttle[i]);
    hi = std::max(hi, c.throttle[i]);
    speeds.push_back(c.speed_rad_s[i]);
    const bool off = !Driven(c, i), zero = c.speed_rad_s[i] <= 0.0;
    const bool limit = !off && (c.throttle[i] <= 0.0 || c.throttle[i] >= 1.0);
    not_driven += off;
    stopped += zero;
    at_limit += limit;
    saturated += off || zero || limit;
  }
  q.throttle_range = hi - lo;
  q.speed_range_rad_s = Percentile(speeds, 0.95) - Percentile(speeds, 0.05);
  q.noise_rad_s = NoiseFromDifferences(c.speed_rad_s, step.begin, step.end);
  q.signal_to_noise = q.speed_range_rad_s / q.noise_rad_s;
  q.saturated_fraction = static_cast<double>(saturated) / q.samples;
  if (q.samples < o.min_samples) q.flags |= kExcludeTooFewSamples;
  if (not_driven > 0) q.flags |= kExcludeNotDriven;
  if (stopped > 0) q.flags |= kExcludeStopped;
  if (at_limit > 0) q.flags |= kWarnCommandAtLimit;
  if (q.signal_to_noise < o.min_signal_to_noise) q.flags |= kExcludeNoResponse;
  if (t[step.end - 1] - step.step_times_s.back() < o.min_after_step_s) q.flags |= kExcludeTruncated;
  // Settled before the first step: the spread of the speed there small against noise and response.
  const int first_step = FirstAtOrAfter(t, step.step_times_s.front());
  if (first_step - step.begin >= 5) {
    std::vector<double> before(c.speed_rad_s.begin() + step.begin, c.speed_rad_s.begin() + first_step);
    const double spread = Percentile(before, 0.95) - Percentile(before, 0.05);
    if (spread > std::max(6.0 * q.noise_rad_s, 0.05 * q.speed_range_rad_s)) q.flags |= kWarnNotSettled;
  }
}

}  // namespace

void MotorChannel::Validate() const {
  const std::size_t n = time_s.size();
  if (throttle.size() != n || speed_rad_s.size() != n || (!driven.empty() && driven.size() != n)) {
    throw std::invalid_argument(name + ": expected time, throttle, speed (and driven) of equal length");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(time_s[i]) || !std::isfinite(throttle[i]) || !std::isfinite(speed_rad_s[i])) {
      throw std::invalid_argument(name + ": expected finite values, found a non-finite one at sample " +
                                  std::to_string(i));
    }
    if (!(std::fabs(speed_rad_s[i]) <= kMaxRotorSpeedRadS)) {
      throw std::invalid_argument(name + Format(": expected rotor speeds within +-%g rad/s, found %g at sample ",
                                                kMaxRotorSpeedRadS, speed_rad_s[i]) + std::to_string(i));
    }
    if (!(throttle[i] >= kMinThrottle && throttle[i] <= kMaxThrottle)) {
      throw std::invalid_argument(name + Format(": expected throttles within [%g, %g], found %g at sample ", kMinThrottle,
                                                kMaxThrottle, throttle[i]) + std::to_string(i));
    }
    if (i > 0 && time_s[i] < time_s[i - 1]) {
      throw std::invalid_argument(name + ": expected non-decreasing times, found time going back at sample " +
                                  std::to_string(i));
    }
  }
}

void MotorStepOptions::Validate() const {
  auto fail = [](const char* what) { throw std::invalid_argument(what); };
  if (!(step_threshold > 0.0 && step_threshold < 1.0)) fail("step_threshold: expected a value in (0, 1)");
  if (!(merge_window_s >= 0.0)) fail("merge_window_s: expected a value >= 0");
  if (!(pre_window_s > 0.0) || !(post_window_s > 0.0)) fail("pre/post_window_s: expected values > 0");
  if (!(gap_factor > 1.0)) fail("gap_factor: expected a value > 1");
  if (!(response_window_s > 0.0)) fail("response_window_s: expected a value > 0");
  if (min_samples < 5) fail("min_samples: expected at least 5");
  if (!(min_signal_to_noise >= 0.0)) fail("min_signal_to_noise: expected a value >= 0");
  if (!(min_after_step_s >= 0.0)) fail("min_after_step_s: expected a value >= 0");
}

const char* StepFlagText(StepFlag flag) {
  switch (flag) {
    case kExcludeLoggingGap: return "logging gap over the response";
    case kExcludeNotDriven: return "command disarms the motor (DShot 0)";
    case kExcludeStopped: return "motor stopped (speed 0): start-up or coasting";
    case kExcludeTooFewSamples: return "too few samples";
    case kExcludeNoResponse: return "no visible response above the noise";
    case kExcludeTruncated: return "log ends before the response is over";
    case kWarnCommandAtLimit: return "command at 0 or full throttle";
    case kWarnNotSettled: return "speed not settled before the step";
    case kWarnGap: return "logging gap away from the response";
  }
  return "?";
}

std::vector<MotorStep> DetectMotorSteps(const std::vector<MotorChannel>& channels, const MotorStepOptions& options) {
  std::vector<MotorStep> steps;
  for (std::size_t ci = 0; ci < channels.size(); ++ci) {
    const MotorChannel& c = channels[ci];
    c.Validate();
    const std::vector<double>& t = c.time_s;
    const int n = static_cast<int>(t.size());
    if (n < 2) continue;
    const double median_interval = MedianInterval(t);
    // Samples where the command jumps (or the motor is armed/disarmed), grouped into bursts.
    std::vector<std::vector<int>> bursts;
    for (int i = 1; i < n; ++i) {
      const bool jump = std::fabs(c.throttle[i] - c.throttle[i - 1]) >= options.step_threshold ||
                        Driven(c, i) != Driven(c, i - 1);
      if (!jump) continue;
      if (!bursts.empty() && t[i] - t[bursts.back().back()] < options.merge_window_s) {
        bursts.back().push_back(i);
      } else {
        bursts.push_back({i});
      }
    }
    for (std::size_t b = 0; b < bursts.size(); ++b) {
      const double first = t[bursts[b].front()], last = t[bursts[b].back()];
      double start = first - options.pre_window_s, stop = last + options.post_window_s;
      if (b > 0) start = std::max(start, first - 0.5 * (first - t[bursts[b - 1].back()]));
      if (b + 1 < bursts.size()) stop = std::min(stop, last + 0.5 * (t[bursts[b + 1].front()] - last));
      MotorStep step;
      step.channel = static_cast<int>(ci);
      step.begin = FirstAtOrAfter(t, start);
      step.end = PastLastAtOrBefore(t, stop);
      for (const int i : bursts[b]) {
        step.step_times_s.push_back(t[i]);
        const bool up = c.throttle[i] > c.throttle[i - 1] || (!Driven(c, i - 1) && Driven(c, i));
        (up ? step.rises : step.falls) = true;
      }
      // Ramps count too (LOG00258 ramps its commands down after the jump): a rise or fall of at
      // least the threshold from the running extreme.
      double low = INFINITY, high = -INFINITY;
      for (int i = std::max(step.begin, 0); i < step.end; ++i) {
        low = std::min(low, c.throttle[i]);
        high = std::max(high, c.throttle[i]);
        step.rises |= c.throttle[i] - low >= options.step_threshold;
        step.falls |= high - c.throttle[i] >= options.step_threshold;
      }
      step.throttle_from = c.throttle[bursts[b].front() - 1];
      step.throttle_to = c.throttle[bursts[b].front()];
      Quality(c, median_interval, options, step);
      steps.push_back(std::move(step));
    }
  }
  CheckGapsOverResponse(options.response_window_s, steps);
  return steps;
}

void CheckGapsOverResponse(double response_s, std::vector<MotorStep>& steps) {
  for (MotorStep& step : steps) {
    StepQuality& q = step.quality;
    q.flags &= ~(kExcludeLoggingGap | kWarnGap);
    q.gap_over_response = {};
    q.gap_after_step_s = 0.0;
    for (const LoggingGap& gap : q.gaps) {
      bool over = false;
      for (const double s : step.step_times_s) {
        if (gap.start_s < s + response_s && gap.start_s + gap.length_s > s) {
          over = true;
          if (gap.length_s > q.gap_over_response.length_s) {
            q.gap_over_response = gap;
            q.gap_after_step_s = gap.start_s - s;
          }
        }
      }
      q.flags |= over ? kExcludeLoggingGap : kWarnGap;
    }
  }
}

MotorSegment MakeMotorSegment(const MotorChannel& c, const MotorStep& step, double history_s) {
  MotorSegment s;
  const std::vector<double>& t = c.time_s;
  s.origin_s = t[step.begin];
  s.time_s.reserve(step.end - step.begin);
  s.speed_rad_s.reserve(step.end - step.begin);
  for (int i = step.begin; i < step.end; ++i) {
    s.time_s.push_back(t[i] - s.origin_s);
    s.speed_rad_s.push_back(c.speed_rad_s[i]);
  }
  const int h = FirstAtOrAfter(t, s.origin_s - history_s);
  s.throttle_before = c.throttle[h > 0 ? h - 1 : h];
  double current = s.throttle_before;
  for (int i = h; i < step.end; ++i) {
    if (c.throttle[i] != current) {
      s.change_time_s.push_back(t[i] - s.origin_s);
      s.change_throttle.push_back(c.throttle[i]);
      current = c.throttle[i];
    }
  }
  return s;
}

void LinearMotorBasis(const MotorSegment& s, double time_constant_s, double delay_s, std::vector<double>& basis) {
  const std::size_t n = s.time_s.size();
  basis.assign(3 * n, 0.0);
  if (n == 0) return;
  const std::size_t changes = s.change_time_s.size();
  std::size_t next = 0;
  double u = s.throttle_before;
  while (next < changes && s.change_time_s[next] + delay_s <= s.time_s[0]) u = s.change_throttle[next++];
  double a = 1.0, b = 0.0, d = 0.0, now = s.time_s[0];  // Ω = a·Ω0 + b·k + d·p
  const double rate = 1.0 / time_constant_s;
  auto advance = [&](double dt) {
    const double e = std::exp(-dt * rate);
    a *= e;
    b = e * b + (1.0 - e) * u;
    d = e * d + (1.0 - e);
  };
  basis[0] = 1.0;
  for (std::size_t j = 1; j < n; ++j) {
    const double tj = s.time_s[j];
    while (next < changes && s.change_time_s[next] + delay_s <= tj) {
      const double at = s.change_time_s[next] + delay_s;
      advance(at - now);
      now = at;
      u = s.change_throttle[next++];
    }
    advance(tj - now);
    now = tj;
    basis[3 * j] = a;
    basis[3 * j + 1] = b;
    basis[3 * j + 2] = d;
  }
}

void SampleDecays(const MotorSegment& s, double time_constant_s, std::vector<double>& decays) {
  const std::size_t n = s.time_s.size();
  decays.resize(n);
  if (n > 0) decays[0] = 1.0;
  const double rate = 1.0 / time_constant_s;
  for (std::size_t j = 1; j < n; ++j) decays[j] = std::exp(-(s.time_s[j] - s.time_s[j - 1]) * rate);
}

LevelNormalEquations LinearMotorNormalEquations(const MotorSegment& s, double time_constant_s, double delay_s,
                                                const std::vector<double>& decays) {
  // The same recursion as LinearMotorBasis; an interval without a command switch uses its decay from
  // `decays`, one with a switch is split at the switch (two exponentials).
  LevelNormalEquations ne;
  const std::size_t n = s.time_s.size();
  if (n == 0) return ne;
  const std::size_t changes = s.change_time_s.size();
  std::size_t next = 0;
  double u = s.throttle_before;
  while (next < changes && s.change_time_s[next] + delay_s <= s.time_s[0]) u = s.change_throttle[next++];
  double a = 1.0, b = 0.0, d = 0.0;
  const double rate = 1.0 / time_constant_s;
  auto accumulate = [&](double y) {
    const double row[3] = {a, b, d};
    for (int r = 0; r < 3; ++r) {
      for (int c = r; c < 3; ++c) ne.ata[3 * r + c] += row[r] * row[c];
      ne.aty[r] += row[r] * y;
    }
    ne.yty += y * y;
  };
  accumulate(s.speed_rad_s[0]);
  for (std::size_t j = 1; j < n; ++j) {
    const double tj = s.time_s[j];
    if (next < changes && s.change_time_s[next] + delay_s <= tj) {
      double now = s.time_s[j - 1];
      while (next < changes && s.change_time_s[next] + delay_s <= tj) {
        const double at = s.change_time_s[next] + delay_s;
        const double e = std::exp(-(at - now) * rate);
        a *= e;
        b = e * b + (1.0 - e) * u;
        d = e * d + (1.0 - e);
        now = at;
        u = s.change_throttle[next++];
      }
      const double e = std::exp(-(tj - now) * rate);
      a *= e;
      b = e * b + (1.0 - e) * u;
      d = e * d + (1.0 - e);
    } else {
      const double e = decays[j];
      a *= e;
      b = e * b + (1.0 - e) * u;
      d = e * d + (1.0 - e);
    }
    accumulate(s.speed_rad_s[j]);
  }
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < r; ++c) ne.ata[3 * r + c] = ne.ata[3 * c + r];
  }
  return ne;
}

}  // namespace quadtune
