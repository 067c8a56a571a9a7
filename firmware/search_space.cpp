#include "firmware/search_space.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/format.hpp"
#include "firmware/ardupilot_form.hpp"
#include "firmware/betaflight_form.hpp"
#include "firmware/px4_form.hpp"

namespace quadtune {
namespace {

using Tie = std::pair<std::string, std::string>;

const char* FirmwareTitle(Firmware f) {
  return f == Firmware::kPx4 ? "PX4" : f == Firmware::kArduPilot ? "ArduPilot" : "Betaflight";
}

// The simulator's parameters a firmware keeps in one: (follower, leader, the firmware's parameter).
struct SharedParameter {
  const char* follower;
  const char* leader;
  const char* px4;
  const char* ardupilot;
};
constexpr SharedParameter kShared[] = {
    {"position_p.y", "position_p.x", "MPC_XY_P", "PSC_POSXY_P"},
    {"velocity_pid.y.kp", "velocity_pid.x.kp", "MPC_XY_VEL_P_ACC", "PSC_VELXY_P"},
    {"velocity_pid.y.ki", "velocity_pid.x.ki", "MPC_XY_VEL_I_ACC", "PSC_VELXY_I"},
    {"velocity_pid.y.kd", "velocity_pid.x.kd", "MPC_XY_VEL_D_ACC", "PSC_VELXY_D"},
};

struct FieldRef {
  std::string key;
  FieldInfo info;
};

std::vector<FieldRef> Fields(const CascadeParams& gains) {
  std::vector<FieldRef> fields;
  CascadeParams::VisitFields(gains, [&](const std::string& key, const double&, const FieldInfo& info) {
    fields.push_back({key, info});
  });
  return fields;
}

double& Field(CascadeParams& gains, const std::string& key) {
  double* found = nullptr;
  CascadeParams::VisitFields(gains, [&](const std::string& k, double& value, const FieldInfo&) {
    if (k == key) found = &value;
  });
  if (found == nullptr) throw std::logic_error("no cascade parameter " + key);
  return *found;
}

// A firmware parameter's value as the conversion computes it, before any integer rounding: the
// conversions are affine in each gain before rounding.
double Exact(const FirmwareParameter& p) { return std::isnan(p.unrounded) ? p.value : p.unrounded; }

// Whether the firmware holds `p` as converted: inside its documented range, and not a positive gain
// that its integer rounding turns into 0 (Betaflight: the gain would be lost).
bool Holds(const FirmwareParameter& p) {
  const bool lost = p.unrounded > 0.0 && p.value == 0.0;
  return p.value >= p.min && p.value <= p.max && !lost;
}
// The smallest value the search may give a parameter the firmware rounds to a whole number: 0.5, so
// that a positive gain does not round to 0 (Betaflight would lose it). Small whole numbers are coarse
// steps (a 0.8 flown as 1), which export warns about beyond 5 %; a floor at 10 to avoid that made the
// margin limits unreachable for LOG00258's yaw (its optimum I is below 1 in Betaflight's units).
double SmallestHeld(const FirmwareParameter& p) { return std::isnan(p.unrounded) ? p.min : std::max(p.min, 0.5); }

std::string RangeText(const FirmwareParameter& p) { return "[" + Short(p.min) + ", " + Short(p.max) + "]"; }

// " 1/s" after a value, or nothing for a dimensionless one.
std::string UnitAfter(const FieldInfo& info) {
  const std::string unit = info.unit;
  return unit.empty() || unit == "1" ? "" : " " + unit;
}

// The values of `key` (a gain with `followers`) for which the firmware parameters it moves stay in
// their ranges, probed through the conversion at lo, hi and the midpoint: [lower, upper] and the names
// of the parameters that bound it. lower > upper: no value is representable.
struct Representable {
  double lower = -INFINITY, upper = INFINITY;
  std::vector<std::string> limited_by;  // "MC_ROLLRATE_P [0.01, 0.5]"
  std::vector<std::string> moved;       // every firmware parameter the gain moves
  std::vector<std::pair<double, double>> affine;  // its (slope, offset) of each moved one, in order
  bool moves_any = false;
};

Representable RepresentableRange(Firmware firmware, CascadeParams gains, const Airframe& airframe,
                                 const std::string& key, const std::vector<std::string>& followers, double lo,
                                 double hi) {
  auto plan_at = [&](double v) {
    Field(gains, key) = v;
    for (const std::string& f : followers) Field(gains, f) = v;
    return FirmwarePlan(firmware, gains, airframe);
  };
  const double mid = 0.5 * (lo + hi);
  const ExportPlan a = plan_at(lo), b = plan_at(hi), m = plan_at(mid);
  Representable r;
  for (std::size_t k = 0; k < a.parameters.size(); ++k) {
    const FirmwareParameter& p = a.parameters[k];
    const double ea = Exact(p), eb = Exact(b.parameters[k]), em = Exact(m.parameters[k]);
    if (ea == eb && eb == em) continue;
    r.moves_any = true;
    r.moved.push_back(p.name);
    const double slope = (eb - ea) / (hi - lo), offset = ea - slope * lo;
    // An integer the conversion rounds itself (ArduPilot's ANGLE_MAX) is affine to within its rounding.
    const bool rounded = p.type == ParameterType::kInt && std::isnan(p.unrounded);
    const double tolerance = rounded ? 1.0 : 1e-9 * std::max({std::fabs(ea), std::fabs(eb), std::fabs(em)});
    if (!(std::fabs(em - (slope * mid + offset)) <= tolerance) || slope == 0.0) {
      throw std::logic_error(p.name + " is not affine in " + key);  // every conversion is; a new one must be
    }
    r.affine.push_back({slope, offset});
    double from = (SmallestHeld(p) - offset) / slope, to = (p.max - offset) / slope;
    if (slope < 0.0) std::swap(from, to);
    if (from > r.lower || to < r.upper) r.limited_by.push_back(p.name + " " + RangeText(p));
    r.lower = std::max(r.lower, from);
    r.upper = std::min(r.upper, to);
  }
  return r;
}

// `value` moved toward `inward` (by ulps) until every firmware parameter that `key` moves converts
// inside its range: the bounds come from a division that can round a hair outside.
double NudgedInsideMoved(Firmware firmware, CascadeParams gains, const Airframe& airframe, const std::string& key,
                         const std::vector<std::string>& followers, const std::vector<std::string>& moved,
                         double value, double inward) {
  auto inside = [&](double v) {
    Field(gains, key) = v;
    for (const std::string& f : followers) Field(gains, f) = v;
    const ExportPlan plan = FirmwarePlan(firmware, gains, airframe);
    return std::all_of(plan.parameters.begin(), plan.parameters.end(), [&](const FirmwareParameter& p) {
      const bool counts = std::find(moved.begin(), moved.end(), p.name) != moved.end();
      return !counts || Holds(p);
    });
  };
  for (int i = 0; i < 64 && !inside(value); ++i) value = std::nextafter(value, inward);
  return value;
}

class SearchedSet {
 public:
  explicit SearchedSet(Problem& p) : p_(p) {
    if (p_.tuned_parameters.empty()) {  // "all tunable": made explicit so that it can change
      for (const ParameterInfo& info : ParameterSpace(std::get<CascadeParams>(p_.initial))) {
        if (!IsFollower(info.name)) p_.tuned_parameters.push_back(info.name);
      }
    }
  }
  [[nodiscard]] bool IsFollower(const std::string& name) const {
    return std::any_of(p_.ties.begin(), p_.ties.end(), [&](const Tie& t) { return t.first == name; });
  }
  [[nodiscard]] bool Searched(const std::string& name) const {
    return std::find(p_.tuned_parameters.begin(), p_.tuned_parameters.end(), name) != p_.tuned_parameters.end();
  }
  void Remove(const std::string& name) { std::erase(p_.tuned_parameters, name); }
  void Add(const std::string& name) {
    if (!Searched(name)) p_.tuned_parameters.push_back(name);
  }
  [[nodiscard]] std::vector<std::string> Followers(const std::string& leader) const {
    std::vector<std::string> f;
    for (const Tie& t : p_.ties) {
      if (t.second == leader) f.push_back(t.first);
    }
    return f;
  }

 private:
  Problem& p_;
};

std::pair<double, double>* BoundsOf(Problem& p, const std::string& name) {
  for (auto& [n, range] : p.bounds) {
    if (n == name) return &range;
  }
  return nullptr;
}

// The firmware's shared parameters become ties (follower = leader).
void TieSharedParameters(Problem& p, SearchedSet& searched, std::vector<std::string>& notes) {
  CascadeParams& gains = std::get<CascadeParams>(p.initial);
  std::string tied;
  for (const SharedParameter& s : kShared) {
    const char* shared = p.firmware == Firmware::kPx4 ? s.px4 : s.ardupilot;
    const std::string follower = s.follower, leader = s.leader;
    bool already = false;
    for (const Tie& t : p.ties) {
      if ((t.first == follower && t.second == leader) || (t.first == leader && t.second == follower)) already = true;
      if (t.first == follower && t.second != leader) {
        throw std::invalid_argument("tie." + follower + ": expected " + leader + " (" + FirmwareTitle(p.firmware) +
                                    " has one " + shared + " for both horizontal axes), found " + t.second);
      }
    }
    if (already) continue;
    if (searched.Searched(follower)) {
      searched.Remove(follower);
      if (!searched.IsFollower(leader)) searched.Add(leader);
    }
    for (Tie& t : p.ties) {
      if (t.second == follower) t.second = leader;
    }
    if (auto* fb = BoundsOf(p, follower)) {  // the follower's bounds narrow the leader's
      const auto range = *fb;
      std::erase_if(p.bounds, [&](const auto& b) { return b.first == follower; });
      if (auto* lb = BoundsOf(p, leader)) {
        lb->first = std::max(lb->first, range.first), lb->second = std::min(lb->second, range.second);
      } else {
        p.bounds.push_back({leader, range});
      }
    }
    if (Field(gains, follower) != Field(gains, leader)) {
      notes.push_back(follower + " = " + Short(Field(gains, follower)) + " set to " + leader + "'s " +
                      Short(Field(gains, leader)) + " (" + FirmwareTitle(p.firmware) + " has one " + shared + ")");
      Field(gains, follower) = Field(gains, leader);
    }
    p.ties.push_back({follower, leader});
    tied += (tied.empty() ? "" : ", ") + follower + " = " + leader + " (" + shared + ")";
  }
  if (!tied.empty()) notes.push_back("tied as " + std::string(FirmwareTitle(p.firmware)) + " shares them: " + tied);
}

void ApplyTies(Problem& p) {
  CascadeParams& gains = std::get<CascadeParams>(p.initial);
  for (const Tie& t : p.ties) Field(gains, t.first) = Field(gains, t.second);
}

// Each searched gain's bounds ∩ what the firmware can hold; a gain with no representable value in
// its bounds is fixed at the nearest one the firmware can hold.
void BoundSearchedGains(Problem& p, SearchedSet& searched, std::vector<std::string>& notes) {
  CascadeParams& gains = std::get<CascadeParams>(p.initial);
  const std::vector<std::string> names = p.tuned_parameters;
  for (const FieldRef& f : Fields(gains)) {
    if (std::find(names.begin(), names.end(), f.key) == names.end()) continue;
    double lo = f.info.search_lower, hi = f.info.search_upper;
    if (const auto* b = BoundsOf(p, f.key)) lo = b->first, hi = b->second;
    if (!(lo < hi)) continue;
    const Representable r = RepresentableRange(p.firmware, gains, p.airframe, f.key, searched.Followers(f.key), lo, hi);
    if (!r.moves_any || (r.lower <= lo && r.upper >= hi)) continue;
    std::string why;
    for (const std::string& l : r.limited_by) why += (why.empty() ? "" : ", ") + l;
    const std::vector<std::string> followers = searched.Followers(f.key);
    double new_lo = std::max(lo, r.lower), new_hi = std::min(hi, r.upper);
    if (new_lo <= new_hi) {
      // Only the moved parameters decide "inside" here: the others do not depend on this gain, and an
      // unsearched one outside its range is FixUnsearchedValues' to mend.
      new_lo = NudgedInsideMoved(p.firmware, gains, p.airframe, f.key, followers, r.moved, new_lo, new_hi);
      new_hi = NudgedInsideMoved(p.firmware, gains, p.airframe, f.key, followers, r.moved, new_hi, new_lo);
      if (auto* b = BoundsOf(p, f.key)) {
        *b = {new_lo, new_hi};
      } else {
        p.bounds.push_back({f.key, {new_lo, new_hi}});
      }
      Field(gains, f.key) = std::clamp(Field(gains, f.key), new_lo, new_hi);
      notes.push_back("bounds " + f.key + ": [" + Short(lo) + ", " + Short(hi) + "] -> [" + Short(new_lo) + ", " +
                      Short(new_hi) + "]" + UnitAfter(f.info) + " (" + why + ")");
      continue;
    }
    if (r.lower > r.upper) {
      throw std::invalid_argument(f.key + ": expected a value " + FirmwareTitle(p.firmware) +
                                  " can hold, found none (" + why + " exclude each other)");
    }
    const double fixed = NudgedInsideMoved(p.firmware, gains, p.airframe, f.key, followers, r.moved,
                                           std::clamp(Field(gains, f.key), r.lower, r.upper), 0.5 * (r.lower + r.upper));
    Field(gains, f.key) = fixed;
    searched.Remove(f.key);
    std::erase_if(p.bounds, [&](const auto& b) { return b.first == f.key; });
    notes.push_back(f.key + " fixed at " + Short(fixed) + UnitAfter(f.info) + ": its search range [" + Short(lo) + ", " +
                    Short(hi) + "] lies outside what " + FirmwareTitle(p.firmware) + " can hold (" + why + ")");
  }
}

// Parameters the search does not move but the firmware cannot hold: moved to the nearest value it can
// (through the one unsearched gain that moves them), or an error when no gain moves them.
void FixUnsearchedValues(Problem& p, SearchedSet& searched, std::vector<std::string>& notes) {
  CascadeParams& gains = std::get<CascadeParams>(p.initial);
  ExportPlan plan = FirmwarePlan(p.firmware, gains, p.airframe);
  std::vector<std::string> stuck;
  for (const FirmwareParameter& fp : plan.parameters) {
    if (Holds(fp)) continue;
    bool mended = false;
    for (const FieldRef& f : Fields(gains)) {
      if (searched.Searched(f.key) || searched.IsFollower(f.key)) continue;
      const double v = Field(gains, f.key);
      const double probe = v != 0.0 ? 2.0 * v : 1.0;
      const Representable r =
          RepresentableRange(p.firmware, gains, p.airframe, f.key, searched.Followers(f.key), std::min(v, probe),
                             std::max(v, probe));
      const auto at = std::find(r.moved.begin(), r.moved.end(), fp.name);
      if (at == r.moved.end() || !(r.lower <= r.upper)) continue;
      double to = std::clamp(v, r.lower, r.upper);
      if (!std::isnan(fp.unrounded)) {  // a whole firmware value, so that the simulator flies what it will
        const auto [slope, offset] = r.affine[static_cast<std::size_t>(at - r.moved.begin())];
        const double whole = std::clamp(std::round(slope * v + offset), std::max(fp.min, 1.0), fp.max);
        to = (whole - offset) / slope;
      }
      to = NudgedInsideMoved(p.firmware, gains, p.airframe, f.key, searched.Followers(f.key), r.moved, to,
                             0.5 * (r.lower + r.upper));
      if (!(to >= f.info.valid_min && to <= f.info.valid_max)) continue;
      Field(gains, f.key) = to;
      for (const std::string& follower : searched.Followers(f.key)) Field(gains, follower) = to;
      const bool lost = fp.value >= fp.min && fp.value <= fp.max;  // in range but rounded to 0
      notes.push_back(f.key + " = " + Short(v) + " set to " + Short(to) + UnitAfter(f.info) + ": " + fp.name + " = " +
                      Short(Exact(fp)) +
                      (lost ? " rounds to 0 in " + std::string(FirmwareTitle(p.firmware)) + ", which would lose the gain"
                            : " is outside " + std::string(FirmwareTitle(p.firmware)) + "'s range " + RangeText(fp)));
      mended = true;
      break;
    }
    if (!mended) stuck.push_back(fp.name + " = " + Short(Exact(fp)) + " (range " + RangeText(fp) + ")");
  }
  if (stuck.empty()) return;
  std::string list;
  for (const std::string& s : stuck) list += (list.empty() ? "" : "; ") + s;
  throw std::invalid_argument(std::string("firmware ") + FirmwareKey(p.firmware) + ": expected every " +
                              FirmwareTitle(p.firmware) + " parameter inside its documented range, found " + list +
                              ", which no gain changes: it follows from the airframe (see docs/firmware.md)");
}

}  // namespace

ExportPlan FirmwarePlan(Firmware firmware, const CascadeParams& gains, const Airframe& airframe) {
  switch (firmware) {
    case Firmware::kPx4: return ConvertToPx4(gains, airframe).plan;
    case Firmware::kArduPilot: return ConvertToArduPilot(gains, airframe).plan;
    case Firmware::kBetaflight: return ConvertToBetaflight(gains, airframe).plan;
    case Firmware::kNone: break;
  }
  throw std::logic_error("FirmwarePlan: no firmware");
}

FirmwareGyroFilter GyroFilterOf(Firmware firmware) {
  switch (firmware) {
    case Firmware::kPx4: return {"IMU_GYRO_CUTOFF", 40.0, "2nd-order Butterworth, as PX4's"};
    case Firmware::kArduPilot: return {"INS_GYRO_FILTER", 20.0, "2nd-order Butterworth, as ArduPilot's"};
    case Firmware::kBetaflight:
      return {"gyro_lpf1_static_hz", 250.0,
              "2nd-order Butterworth standing for Betaflight's PT1 (its dynamic lpf1 and lpf2 are not modelled)"};
    case Firmware::kNone: break;
  }
  return {"", 0.0, ""};
}

FirmwareSearch SearchForFirmware(const Problem& problem, double gyro_cutoff_hz) {
  FirmwareSearch out{problem, {}};
  Problem& p = out.problem;
  if (p.firmware == Firmware::kNone) return out;
  const std::string title = FirmwareTitle(p.firmware);
  auto* gains = std::get_if<CascadeParams>(&p.initial);
  if (gains == nullptr) {
    throw std::invalid_argument(std::string("firmware ") + FirmwareKey(p.firmware) + ": expected cascade gains (" +
                                title + " flies a cascade PID), found " + FamilyName(p.initial) +
                                " gains (tune those with firmware: none; DCLIPID gains export to the C module)");
  }
  std::vector<std::string>& notes = out.notes;
  const ThrustForm form = p.firmware == Firmware::kPx4         ? ThrustForm::kPx4
                          : p.firmware == Firmware::kArduPilot ? ThrustForm::kArduPilot
                                                               : gains->velocity.thrust_form;
  if (form != gains->velocity.thrust_form) {
    gains->velocity.thrust_form = form;
    notes.push_back(std::string("velocity_pid.thrust_form ") + (form == ThrustForm::kPx4 ? "px4" : "ardupilot") +
                    ": the velocity loop flies " + title + "'s thrust and tilt laws, as the vehicle will");
  }
  if (p.firmware == Firmware::kBetaflight) {
    notes.push_back("Betaflight holds the rate loop only: the position, velocity and attitude gains are searched "
                    "as given and not exported");
  }
  SearchedSet searched(p);
  if (p.firmware != Firmware::kBetaflight) TieSharedParameters(p, searched, notes);
  ApplyTies(p);
  BoundSearchedGains(p, searched, notes);
  ApplyTies(p);  // the followers of gains moved into their bounds
  FixUnsearchedValues(p, searched, notes);
  ApplyTies(p);

  const FirmwareGyroFilter filter = GyroFilterOf(p.firmware);
  const double cutoff = gyro_cutoff_hz < 0.0 ? filter.default_cutoff_hz : gyro_cutoff_hz;
  if (!(cutoff < 0.5 * p.simulation.physics_rate_hz)) {  // the simulated filter runs at the physics rate
    throw std::invalid_argument("firmware_gyro_cutoff_hz: expected 0 (off) or a cut-off below half the physics rate (" +
                                Short(0.5 * p.simulation.physics_rate_hz) + " Hz), found " + Short(cutoff) + " Hz");
  }
  for (ScenarioTerm& term : p.scenarios) {
    SensorParams& sensors = term.scenario.environment.sensors;
    if (sensors.gyro_cutoff_hz == 0.0) sensors.gyro_cutoff_hz = cutoff;
  }
  if (cutoff > 0.0) {
    notes.push_back(std::string("gyro: the controller sees the gyro through ") + filter.parameter + " " +
                    Short(cutoff) + " Hz" + (gyro_cutoff_hz < 0.0 ? " (" + title + "'s default)" : "") + ", a " +
                    filter.model);
  }
  try {
    p.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("firmware ") + FirmwareKey(p.firmware) + ": " + e.what());
  }
  return out;
}

std::map<std::string, double, std::less<>> FirmwareDefaults(Firmware firmware) {
  std::map<std::string, double, std::less<>> values;
  if (firmware == Firmware::kPx4) {
    const Px4Parameters defaults;
    for (const Px4ParameterSpec& spec : Px4Table()) values[spec.name] = spec.get(defaults);
  } else if (firmware == Firmware::kArduPilot) {
    const ArduPilotParameters defaults;
    for (const ArduPilotParameterSpec& spec : ArduPilotTable()) values[spec.name] = spec.get(defaults);
  } else if (firmware == Firmware::kBetaflight) {
    // src/main/pg/pid.c (Betaflight 4.4) pidProfile defaults: roll 45/80/40, pitch 47/84/46, yaw 45/80/0, F 120/125/120;
    // the D-term lpf1 at 75 Hz (its dynamic range 75-150 Hz starts there), lpf2 150 Hz.
    values = {{"p_roll", 45},  {"i_roll", 80},  {"d_roll", 40},  {"f_roll", 120},
              {"p_pitch", 47}, {"i_pitch", 84}, {"d_pitch", 46}, {"f_pitch", 125},
              {"p_yaw", 45},   {"i_yaw", 80},   {"d_yaw", 0},    {"f_yaw", 120},
              {"dterm_lpf1_static_hz", 75}, {"dterm_lpf1_dyn_min_hz", 75}, {"dterm_lpf1_dyn_max_hz", 150},
              {"dterm_lpf2_static_hz", 150}};
  }
  return values;
}

std::vector<std::string> SetGainsFromFirmwareValues(Firmware firmware, CascadeParams& gains, const Airframe& airframe,
                                                    const std::map<std::string, double, std::less<>>& values) {
  std::vector<std::string> set;
  std::vector<Tie> shared;
  if (firmware != Firmware::kBetaflight) {
    for (const SharedParameter& s : kShared) shared.push_back({s.follower, s.leader});
  }
  for (const FieldRef& f : Fields(gains)) {
    const bool follower = std::any_of(shared.begin(), shared.end(), [&](const Tie& t) { return t.first == f.key; });
    if (follower) continue;
    std::vector<std::string> followers;
    for (const Tie& t : shared) {
      if (t.second == f.key) followers.push_back(t.first);
    }
    for (const std::string& name : followers) Field(gains, name) = Field(gains, f.key);
    const double v = Field(gains, f.key);
    const double probe = v != 0.0 ? 2.0 * v : 1.0;
    const Representable r =
        RepresentableRange(firmware, gains, airframe, f.key, followers, std::min(v, probe), std::max(v, probe));
    // The gain is set from the first of the parameters it moves that `values` has (one gain can make
    // several, as the rate integrator limit makes MC_RR/PR/YR_INT_LIM).
    for (std::size_t k = 0; k < r.moved.size(); ++k) {
      const auto it = values.find(r.moved[k]);
      if (it == values.end()) continue;
      const auto [slope, offset] = r.affine[k];
      const double value = (it->second - offset) / slope;
      if (!(std::isfinite(value) && value >= f.info.valid_min && value <= f.info.valid_max)) {
        throw std::invalid_argument(r.moved[k] + ": expected a value that gives " + f.key + " in [" +
                                    Short(f.info.valid_min * f.info.file_scale) + ", " +
                                    Short(f.info.valid_max * f.info.file_scale) + "], found " + Short(it->second) +
                                    " (" + f.key + " = " + Short(value * f.info.file_scale) + ")");
      }
      Field(gains, f.key) = value;
      for (const std::string& name : followers) Field(gains, name) = value;
      set.push_back(f.key + " = " + Short(value * f.info.file_scale) + " from " + r.moved[k] + " " +
                    Short(it->second));
      break;
    }
  }
  return set;
}

std::vector<FirmwareParameter> FirmwareValues(Firmware firmware, const CascadeParams& gains, const Airframe& airframe) {
  return FirmwarePlan(firmware, gains, airframe).parameters;
}

}  // namespace quadtune
