#include "io/problem_file.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include <yaml-cpp/yaml.h>

#include "io/airframe_file.hpp"
#include "io/config_paths.hpp"
#include "io/gains_file.hpp"
#include "io/input_error.hpp"
#include "io/number_text.hpp"
#include "io/yaml_reader.hpp"
#include "optimize/dispersions.hpp"
#include "core/control_common.hpp"

namespace quadtune {
namespace {

constexpr const char* kScenarioNames = "step, sine, waypoint or wind-hover";
constexpr double kMaxSeed = 9007199254740992.0;  // 2^53: every whole number below it is a double

std::string Range(double lower, double upper, std::string_view unit) {
  std::string text = "[" + ShortestText(lower) + ", " + ShortestText(upper) + "]";
  if (!unit.empty()) text += " " + std::string(unit);
  return text;
}

// ---- small typed readers on top of YamlMap ----

double NumberIn(YamlMap& map, std::string_view key, std::string_view unit, double lower, double upper,
                bool lower_open = false) {
  const double value = map.Number(key, unit);
  if (!(lower_open ? value > lower : value >= lower) || !(value <= upper)) {
    std::string expected = "a value in " + std::string(lower_open ? "(" : "[") + ShortestText(lower) + ", " +
                           (std::isinf(upper) ? "inf)" : ShortestText(upper) + "]");
    if (!unit.empty()) expected += " " + std::string(unit);
    map.Fail(key, expected, ShortestText(value));
  }
  return value;
}

std::optional<double> OptionalNumberIn(YamlMap& map, std::string_view key, std::string_view unit, double lower,
                                       double upper, bool lower_open = false) {
  if (!map.Has(key)) return std::nullopt;
  return NumberIn(map, key, unit, lower, upper, lower_open);
}

std::optional<long long> OptionalWhole(YamlMap& map, std::string_view key, double lower, double upper,
                                       std::string_view what = "a whole number") {
  if (!map.Has(key)) return std::nullopt;
  const double value = map.Number(key, "");
  if (!(value >= lower && value <= upper && value == std::floor(value))) {
    map.Fail(key, std::string(what) + " in " + Range(lower, upper, ""), ShortestText(value));
  }
  return static_cast<long long>(value);
}

std::optional<std::uint64_t> OptionalSeed(YamlMap& map, std::string_view key) {
  const auto seed = OptionalWhole(map, key, 0.0, kMaxSeed, "a whole-number seed");
  if (!seed) return std::nullopt;
  return static_cast<std::uint64_t>(*seed);
}

std::optional<bool> OptionalBool(YamlMap& map, std::string_view key) {
  const auto text = map.OptionalText(key, "true or false");
  if (!text) return std::nullopt;
  if (*text == "true") return true;
  if (*text == "false") return false;
  map.Fail(key, "true or false", Quoted(*text));
}

std::optional<Eigen::Vector3d> OptionalVector3(YamlMap& map, std::string_view key, std::string_view unit) {
  if (!map.Has(key)) return std::nullopt;
  const std::vector<double> v = map.ListOfNumbers(key, 3, unit);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

std::filesystem::path ExistingFile(YamlMap& root, std::string_view key, std::string_view what,
                                   const std::filesystem::path& base) {
  const std::string text = root.Text(key, "the path of " + std::string(what) + " (relative to this file)");
  std::filesystem::path resolved = std::filesystem::path(text);
  if (resolved.is_relative()) resolved = base / resolved;
  resolved = resolved.lexically_normal();
  std::error_code ec;
  const auto status = std::filesystem::status(resolved, ec);
  if (!std::filesystem::exists(status)) {
    root.Fail(key, "an existing " + std::string(what),
              "no such file " + Quoted(text, 80) + " (looked for " + resolved.string() + ")");
  }
  if (std::filesystem::is_directory(status)) root.Fail(key, "a file (" + std::string(what) + ")", "a directory");
  return resolved;
}

// ---- the parameters of a family ----

struct Field {
  std::string key;
  FieldInfo info;
  double value;
};

std::vector<Field> FieldsOf(const ControllerParams& params) {
  std::vector<Field> fields;
  std::visit(
      [&](const auto& p) {
        using P = std::decay_t<decltype(p)>;
        P::VisitFields(p, [&](const std::string& key, const double& value, const FieldInfo& info) {
          fields.push_back({key, info, value});
        });
      },
      params);
  return fields;
}

// Checks names against the family's tunable parameters with a helpful "found" text.
class ParameterNames {
 public:
  explicit ParameterNames(const ControllerParams& initial)
      : family_(FamilyName(initial)), fields_(FieldsOf(initial)) {}

  [[nodiscard]] const Field* Find(std::string_view name) const {
    for (const Field& f : fields_) {
      if (f.key == name) return &f;
    }
    return nullptr;
  }
  [[nodiscard]] const std::string& family() const { return family_; }

  /// Throws at (file, line, key) unless `name` is a tunable parameter of the family.
  const Field& Require(const std::filesystem::path& file, int line, const std::string& key,
                       const std::string& name) const {
    const Field* field = Find(name);
    const std::string expected = "a tunable parameter of " + family_;
    if (field != nullptr && field->info.tunable) return *field;
    std::string found = Quoted(name, 60);
    if (field != nullptr) {
      found += ", a field of " + family_ + " that is not tunable";
    } else {
      std::string other;
      for (const char* family : {"pid", "cascade", "dclipid"}) {
        if (family == family_) continue;
        for (const Field& f : FieldsOf(DefaultParams(family))) {
          if (f.key == name && f.info.tunable && other.empty()) other = family;
        }
      }
      const Field* closest = nullptr;
      std::size_t best = 4;
      for (const Field& f : fields_) {
        const std::size_t d = Distance(f.key, name);
        if (f.info.tunable && d < best) best = d, closest = &f;
      }
      if (!other.empty()) {
        found += ", a parameter of " + other + " (the gains file is for " + family_ + ")";
      } else if (closest != nullptr) {
        found += " (did you mean '" + closest->key + "'?)";
      } else {
        found += ", an unknown name";
      }
    }
    throw MakeInputError(file, line, key, expected, found);
  }

 private:
  std::string family_;
  std::vector<Field> fields_;
};

// ---- sections ----

struct Context {
  std::filesystem::path path;
  std::shared_ptr<YamlLines> lines;
};

std::vector<std::string> ReadTune(const Context& c, const YAML::Node& node, int key_line,
                                  const ParameterNames& names) {
  const std::string expected = "a list of parameter names, e.g. [hsic.k1, hsic.k2]";
  if (!node.IsSequence()) throw MakeInputError(c.path, key_line, "tune", expected, DescribeNode(node));
  if (node.size() == 0) {
    throw MakeInputError(c.path, key_line, "tune", "at least one parameter (leave tune out to tune them all)",
                         "an empty list");
  }
  std::vector<std::string> tuned;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YAML::Node element = node[i];
    const std::string key = "tune[" + std::to_string(i) + "]";
    const int line = LineOfNode(element) > 0 ? LineOfNode(element) : key_line;
    c.lines->Record(key, line);
    if (!element.IsScalar()) throw MakeInputError(c.path, line, key, "a parameter name", DescribeNode(element));
    const std::string name = element.Scalar();
    names.Require(c.path, line, key, name);
    const auto repeated = std::find(tuned.begin(), tuned.end(), name);
    if (repeated != tuned.end()) {
      throw MakeInputError(c.path, line, key, "each parameter once",
                           Quoted(name, 60) + " again (tune[" + std::to_string(repeated - tuned.begin()) + "])");
    }
    tuned.push_back(name);
  }
  return tuned;
}

std::vector<std::pair<std::string, std::string>> ReadTies(const Context& c, YamlMap& root,
                                                          const std::vector<std::string>& tuned,
                                                          const ParameterNames& names) {
  if (!root.Has("tie")) return {};
  const auto ties = root.TextMap("tie");
  for (const auto& [follower, leader] : ties) {
    const std::string key = "tie." + follower;
    const int line = c.lines->LineOf(key);
    const Field& f = names.Require(c.path, line, "tie", follower);
    const Field& l = names.Require(c.path, line, key, leader);
    if (follower == leader) throw MakeInputError(c.path, line, key, "another parameter as leader", "the follower itself");
    if (std::find(tuned.begin(), tuned.end(), follower) != tuned.end()) {
      throw MakeInputError(c.path, line, key, "a follower that is not also in tune (it takes the value of '" + leader + "')",
                           "it in tune as well");
    }
    for (const auto& [other, other_leader] : ties) {
      if (other == leader) {
        throw MakeInputError(c.path, line, key, "a leader that follows no one",
                             Quoted(leader, 60) + ", itself tied to '" + other_leader + "'");
      }
    }
    if (std::string(f.info.unit) != l.info.unit) {
      throw MakeInputError(c.path, line, key, std::string("a leader in the follower's unit (") + f.info.unit + ")",
                           Quoted(leader, 60) + " in " + (l.info.unit[0] != '\0' ? l.info.unit : "no unit"));
    }
  }
  return ties;
}

// The parameters the search will move: `tuned`, or every tunable one when the list is empty, minus followers.
bool Searched(const std::string& name, const std::vector<std::string>& tuned,
              const std::vector<std::pair<std::string, std::string>>& ties) {
  for (const auto& tie : ties) {
    if (tie.first == name) return false;
  }
  return tuned.empty() || std::find(tuned.begin(), tuned.end(), name) != tuned.end();
}

std::vector<std::pair<std::string, std::pair<double, double>>> ReadBounds(
    const Context& c, YamlMap& root, const YAML::Node& raw, const std::vector<std::string>& tuned,
    const std::vector<std::pair<std::string, std::string>>& ties, const ParameterNames& names) {
  std::vector<std::pair<std::string, std::pair<double, double>>> bounds;
  if (!root.Has("bounds")) return bounds;
  YamlMap& map = root.Map("bounds");
  for (auto it = raw.begin(); it != raw.end(); ++it) {
    const auto pair = *it;
    const std::string name = pair.first.Scalar();
    const std::string key = "bounds." + name;
    const int line = c.lines->LineOf(key);
    const Field& field = names.Require(c.path, line, key, name);
    const std::string unit = FileUnit(name, field.info);
    const std::vector<double> v = map.ListOfNumbers(name, 2, unit);
    const double lower = FromFileUnits(v[0], name, field.info), upper = FromFileUnits(v[1], name, field.info);
    if (!(v[0] <= v[1])) {
      map.Fail(name, "[lower, upper] with lower <= upper", Range(v[0], v[1], unit));
    }
    if (!(lower >= field.info.valid_min && upper <= field.info.valid_max)) {
      const double k = field.info.file_scale;
      map.Fail(name, "bounds inside the valid range " + Range(field.info.valid_min * k, field.info.valid_max * k, unit),
               Range(v[0], v[1], unit));
    }
    if (!Searched(name, tuned, ties)) {
      map.Fail(name, "bounds of a searched parameter (one in tune, not a tie follower)",
               Quoted(name, 60) + ", which is not searched");
    }
    bounds.push_back({name, {lower, upper}});
  }
  return bounds;
}

// sensors: {gyro_noise_rad_s, position_noise_m, velocity_noise_m_s, latency_s, gyro_cutoff_hz}: what the
// controller sees instead of the true state (core/environment.hpp SensorParams); each key optional, on top
// of `base` (the problem's sensors for a scenario's own).
SensorParams ReadSensors(YamlMap& parent, const SensorParams& base) {
  SensorParams sensors = base;
  if (!parent.Has("sensors")) return sensors;
  YamlMap& m = parent.Map("sensors");
  const struct {
    const char* key;
    const char* unit;
    double upper;
    double* value;
  } fields[] = {{"gyro_noise_rad_s", "rad/s", 100.0, &sensors.gyro_noise_rad_s},
                {"position_noise_m", "m", 100.0, &sensors.position_noise_m},
                {"velocity_noise_m_s", "m/s", 100.0, &sensors.velocity_noise_m_s},
                {"latency_s", "s", 1.0, &sensors.latency_s},
                {"gyro_cutoff_hz", "Hz", 1e5, &sensors.gyro_cutoff_hz}};
  for (const auto& f : fields) {
    if (const auto v = OptionalNumberIn(m, f.key, f.unit, 0.0, f.upper)) *f.value = *v;
  }
  return sensors;
}

std::vector<ScenarioTerm> ReadScenarios(YamlMap& root, const YAML::Node& raw) {
  const SensorParams problem_sensors = ReadSensors(root, SensorParams{});
  const std::string expected = "a list of scenarios, e.g. [{name: step, weight: 1}]";
  if (!raw.IsDefined() || !raw.IsSequence() || raw.size() == 0) {
    if (!root.Has("scenarios")) root.Fail("scenarios", expected, "no such key");
    root.Fail("scenarios", expected, raw.IsSequence() ? std::string("an empty list") : DescribeNode(raw));
  }
  std::vector<ScenarioTerm> terms;
  const std::vector<YamlMap*> maps = root.ListOfMaps("scenarios", raw.size(), "scenario maps");
  for (std::size_t i = 0; i < maps.size(); ++i) {
    YamlMap& m = *maps[i];
    const std::string name = m.Text("name", kScenarioNames);
    ScenarioTerm term;
    try {
      term.scenario = ScenarioByName(name);
    } catch (const std::invalid_argument&) {
      m.Fail("name", kScenarioNames, Quoted(name));
    }
    Scenario& s = term.scenario;
    if (const auto label = m.OptionalText("label", "a label")) {
      if (label->empty() || label->find_first_of(" \t,/") != std::string::npos) {
        m.Fail("label", "a label without spaces, commas or slashes", Quoted(*label));
      }
      s.name = *label;
    }
    for (std::size_t j = 0; j < terms.size(); ++j) {
      if (terms[j].scenario.name == s.name) {
        m.Fail(m.Mentions("label") ? "label" : "name",
               "each scenario once (add label: to tell two " + name + " scenarios apart)",
               Quoted(s.name) + " again (scenarios[" + std::to_string(j) + "])");
      }
    }
    if (const auto w = m.OptionalNumber("weight", "")) term.weight = *w;  // checked by Problem::Validate
    if (const auto d = OptionalNumberIn(m, "duration_s", "s", 0.0, 3600.0, true)) s.duration_s = *d;
    if (const auto start = OptionalVector3(m, "start_m", "m")) s.start_W_m = *start;
    if (s.kind != ScenarioKind::kHover) {
      if (const auto a = OptionalVector3(m, "amplitude_m", "m")) s.amplitude_m = *a;
    }
    if (s.kind == ScenarioKind::kSine) {
      if (const auto w = OptionalVector3(m, "angular_frequency_rad_s", "rad/s")) {
        if ((w->array() <= 0.0).any()) {
          m.Fail("angular_frequency_rad_s", "positive frequencies [rad/s]",
                 Range(w->minCoeff(), w->maxCoeff(), "rad/s") + " (min, max)");
        }
        s.angular_frequency_rad_s = *w;
      }
      const double slowest = s.angular_frequency_rad_s.minCoeff();
      const double needed = 2.0 * 2.0 * std::numbers::pi / slowest;
      if (s.duration_s < needed - 1e-9) {
        m.Fail(m.Mentions("duration_s") ? "duration_s" : "name",
               "a sine of at least two periods (" + ShortestText(std::ceil(needed * 100.0) / 100.0) +
                   " s: one to settle, one measured)",
               ShortestText(s.duration_s) + " s");
      }
    }
    if (s.kind == ScenarioKind::kWaypoint) {
      if (const auto r = OptionalNumberIn(m, "arrival_radius_m", "m", 0.0, 1e3, true)) s.arrival_radius_m = *r;
    }
    if (s.kind == ScenarioKind::kWaypoint || s.kind == ScenarioKind::kHover) {
      if (const auto seed = OptionalSeed(m, "seed")) s.environment.seed = *seed;
    }
    s.environment.sensors = ReadSensors(m, problem_sensors);
    terms.push_back(std::move(term));
  }
  return terms;
}

Spread ReadSpread(YamlMap& root) {
  Spread s;
  if (!root.Has("spread")) return s;
  YamlMap& m = root.Map("spread");
  if (const auto n = OptionalWhole(m, "samples", 0, 1000)) s.samples = static_cast<int>(*n);
  if (const auto d = m.OptionalText("distribution", "uniform or normal")) {
    if (*d == "uniform") {
      s.distribution = Spread::Distribution::kUniform;
    } else if (*d == "normal") {
      s.distribution = Spread::Distribution::kNormal;
    } else {
      m.Fail("distribution", "uniform or normal", Quoted(*d));
    }
  }
  const std::pair<const char*, double*> fractions[] = {
      {"mass_fraction", &s.mass_fraction},
      {"inertia_fraction", &s.inertia_fraction},
      {"thrust_coefficient_fraction", &s.thrust_coefficient_fraction},
      {"motor_time_constant_fraction", &s.motor_time_constant_fraction},
      {"motor_delay_fraction", &s.motor_delay_fraction}};
  for (const auto& [key, value] : fractions) {
    if (!m.Has(key)) continue;
    *value = m.Number(key, "");
    if (!(*value >= 0.0 && *value < 1.0)) m.Fail(key, "a fraction in [0, 1)", ShortestText(*value));
  }
  if (const auto b = OptionalBool(m, "motor_from_identified_intervals")) s.motor_from_identified_intervals = *b;
  if (const auto b = OptionalBool(m, "airframe_from_identified_intervals")) s.airframe_from_identified_intervals = *b;
  if (const auto b = OptionalBool(m, "include_nominal")) s.include_nominal = *b;
  if (const auto seed = OptionalSeed(m, "seed")) s.seed = *seed;
  return s;
}

[[noreturn]] void ThrowLocated(const Context& c, const std::vector<ScenarioTerm>& scenarios,
                               const std::string& prefix, const std::invalid_argument& e);

// validation: {QUANTITY: {distribution: uniform|normal, min, max, mean, sigma, from_identified}, …,
//              correlations: {QUANTITY: {QUANTITY: rho}}} (optimize/dispersions.hpp).
Dispersions ReadDispersions(const Context& c, YamlMap& root, const Airframe& airframe) {
  Dispersions d;
  YamlMap& m = root.Map("validation");
  for (const DispersedQuantityInfo& info : DispersibleQuantities()) {
    if (!m.Has(info.key)) continue;
    YamlMap& q = m.Map(info.key);
    DispersedQuantity dq;
    dq.kind = info.kind;
    const std::string distribution = q.Text("distribution", "uniform or normal");
    if (distribution == "normal") {
      dq.distribution = DispersedQuantity::Distribution::kNormal;
    } else if (distribution != "uniform") {
      q.Fail("distribution", "uniform or normal", Quoted(distribution));
    }
    if (const auto b = OptionalBool(q, "from_identified")) dq.from_identified = *b;
    const bool uniform = dq.distribution == DispersedQuantity::Distribution::kUniform;
    if (dq.from_identified) {
      for (const char* key : {"min", "max", "mean", "sigma"}) {
        if (q.Has(key)) q.Fail(key, "no range, mean or sigma beside from_identified: true (the interval gives them)", "one");
      }
    } else if (uniform) {
      dq.lower = q.Number("min", info.unit);
      dq.upper = q.Number("max", info.unit);
      for (const char* key : {"mean", "sigma"}) {
        if (q.Has(key)) q.Fail(key, "min and max only for a uniform distribution", "a " + std::string(key));
      }
    } else {
      dq.sigma = q.Number("sigma", info.unit);
      if (const auto mean = q.OptionalNumber("mean", info.unit)) dq.mean = *mean;
      if (const auto lower = q.OptionalNumber("min", info.unit)) dq.lower = *lower;
      if (const auto upper = q.OptionalNumber("max", info.unit)) dq.upper = *upper;
    }
    d.quantities.push_back(dq);
  }
  if (m.Has("correlations")) {
    YamlMap& correlations = m.Map("correlations");
    for (const DispersedQuantityInfo& a : DispersibleQuantities()) {
      if (!correlations.Has(a.key)) continue;
      YamlMap& with = correlations.Map(a.key);
      for (const DispersedQuantityInfo& b : DispersibleQuantities()) {
        if (with.Has(b.key)) d.correlations.push_back({.a = a.kind, .b = b.kind, .rho = with.Number(b.key, "")});
      }
    }
  }
  m.RejectUnknown();  // a misspelt quantity is named before "none dispersed"
  if (d.quantities.empty()) root.Fail("validation", "at least one dispersed quantity (" + DispersibleQuantityKeys() + ")", "none");
  try {
    d.Validate(airframe);
  } catch (const std::invalid_argument& e) {
    ThrowLocated(c, {}, "", e);
  }
  return d;
}

// The margin_loops list, taken out of the limits map before the strict reader sees it (as tune is).
struct LoopList {
  std::optional<YAML::Node> node;
  int line = 0;
};

constexpr const char* kLoopNames =
    "rate, rate_roll, rate_pitch, rate_yaw, position, position_x, position_y or position_z";

std::vector<LoopId> ReadMarginLoops(const Context& c, const LoopList& list) {
  const std::string key = "limits.margin_loops";
  const YAML::Node& node = *list.node;
  if (!node.IsSequence() && !node.IsScalar()) {
    throw MakeInputError(c.path, list.line, key, std::string("a list of loops: ") + kLoopNames, DescribeNode(node));
  }
  if (node.IsSequence() && node.size() == 0) {
    throw MakeInputError(c.path, list.line, key, "at least one loop (leave margin_loops out for the rate loops)",
                         "an empty list");
  }
  std::vector<LoopId> loops;
  const std::size_t count = node.IsSequence() ? node.size() : 1;
  for (std::size_t i = 0; i < count; ++i) {
    const YAML::Node element = node.IsSequence() ? node[i] : node;
    const std::string element_key = node.IsSequence() ? key + "[" + std::to_string(i) + "]" : key;
    const int line = LineOfNode(element) > 0 ? LineOfNode(element) : list.line;
    if (!element.IsScalar()) throw MakeInputError(c.path, line, element_key, kLoopNames, DescribeNode(element));
    const std::string name = element.Scalar();
    std::vector<LoopId> named;
    for (const LoopId::Kind kind : {LoopId::Kind::kRate, LoopId::Kind::kPosition}) {
      for (int axis = 0; axis < 3; ++axis) {
        const LoopId loop{kind, axis};
        const std::string k = LoopKey(loop);
        if (name == k || name == k.substr(0, k.find('_'))) named.push_back(loop);
      }
    }
    if (named.empty()) throw MakeInputError(c.path, line, element_key, kLoopNames, Quoted(name, 60));
    for (const LoopId& loop : named) {
      if (std::find(loops.begin(), loops.end(), loop) != loops.end()) {
        throw MakeInputError(c.path, line, element_key, "each loop once", Quoted(name, 60) + ", which repeats " + LoopKey(loop));
      }
      loops.push_back(loop);
    }
  }
  return loops;
}

HardLimits ReadLimits(const Context& c, YamlMap& root, const LoopList& loops) {
  HardLimits limits;
  if (!root.Has("limits")) return limits;
  YamlMap& m = root.Map("limits");
  if (const auto v = OptionalNumberIn(m, "max_overshoot_percent", "%", 0.0, 1e6)) limits.max_overshoot_percent = *v;
  if (const auto v = OptionalNumberIn(m, "max_saturated_fraction", "", 0.0, 1.0)) limits.max_saturated_fraction = *v;
  MarginLimits& margins = limits.margins;
  if (const auto v = OptionalNumberIn(m, "min_gain_margin_db", "dB", 0.0, 1e3)) margins.min_gain_margin_db = *v;
  if (const auto v = OptionalNumberIn(m, "min_phase_margin_deg", "deg", 0.0, 180.0)) margins.min_phase_margin_deg = *v;
  if (const auto v = OptionalNumberIn(m, "max_peak_sensitivity_db", "dB", 0.0, 1e3)) margins.max_peak_sensitivity_db = *v;
  (void)m.Has("margin_loops");  // listed among the known keys in messages
  if (loops.node) {
    if (!margins.Any()) {
      throw MakeInputError(c.path, loops.line, "limits.margin_loops",
                           "a margin limit beside it (min_gain_margin_db, min_phase_margin_deg or max_peak_sensitivity_db)",
                           "margin_loops alone");
    }
    limits.margin_loops = ReadMarginLoops(c, loops);
  } else if (margins.Any()) {
    limits.margin_loops = {{LoopId::Kind::kRate, 0}, {LoopId::Kind::kRate, 1}, {LoopId::Kind::kRate, 2}};
  }
  return limits;
}

SimulationOptions ReadSimulation(YamlMap& root, const ControllerParams& initial, const Airframe& airframe) {
  SimulationOptions options;
  if (!root.Has("simulation")) return options;
  YamlMap& m = root.Map("simulation");
  if (const auto rate = OptionalNumberIn(m, "physics_rate_hz", "Hz", 1.0, 1e5)) {
    options.physics_rate_hz = *rate;
    try {
      WithController(airframe, initial, [&](const auto& controller) {
        return WholeRatio(*rate, controller.update_rate_hz(), "physics rate");
      });
    } catch (const std::invalid_argument& e) {
      m.Fail("physics_rate_hz", "a whole multiple of the controller's innermost loop rate (gains file loop_rates_hz)",
             ShortestText(*rate) + " Hz (" + OneLine(e.what()) + ")");
    }
  }
  if (const auto v = OptionalNumberIn(m, "max_distance_m", "m", 0.0, 1e6, true)) options.max_distance_m = *v;
  if (const auto v = OptionalNumberIn(m, "max_body_rate_rad_s", "rad/s", 0.0, 1e6, true)) options.max_body_rate_rad_s = *v;
  if (const auto v = OptionalNumberIn(m, "max_tilt_deg", "deg", 0.0, 180.0, true)) options.max_tilt_rad = *v * M_PI / 180.0;
  return options;
}

void ReadStage(YamlMap& m, StageOptions& s, bool& run) {
  if (const auto enabled = OptionalBool(m, "enabled")) run = *enabled;
  auto algorithm = [&](const char* key, std::string& value) {
    const std::vector<std::string> known = TunerAlgorithms();
    std::string list;
    for (const std::string& a : known) list += (list.empty() ? "" : ", ") + a;
    const auto name = m.OptionalText(key, "an NLopt algorithm name");
    if (!name) return;
    if (std::find(known.begin(), known.end(), *name) == known.end()) m.Fail(key, "one of " + list, Quoted(*name));
    value = *name;
  };
  algorithm("algorithm", s.algorithm);
  algorithm("local_algorithm", s.local_algorithm);
  if (m.Has("max_evaluations")) {
    const double n = m.Number("max_evaluations", "");
    if (!(n >= 1.0 && n <= 1e8 && n == std::floor(n))) {
      m.Fail("max_evaluations", "an evaluation budget (a whole number from 1 to 100000000)", ShortestText(n));
    }
    s.max_evaluations = static_cast<int>(n);
  }
  if (const auto t = OptionalNumberIn(m, "max_time_s", "s", 0.0, 1e7)) s.max_time_s = *t;
  if (const auto t = OptionalNumberIn(m, "relative_x_tolerance", "", 0.0, 1.0)) s.relative_x_tolerance = *t;
  if (const auto t = OptionalNumberIn(m, "relative_f_tolerance", "", 0.0, 1.0)) s.relative_f_tolerance = *t;
  if (const auto seed = OptionalSeed(m, "seed")) s.seed = *seed;
  if (const auto p = OptionalWhole(m, "population", 0, 1e6)) s.population = static_cast<int>(*p);
}

TunerOptions ReadOptimizer(YamlMap& root) {
  TunerOptions options;
  if (!root.Has("optimizer")) return options;
  YamlMap& m = root.Map("optimizer");
  if (const auto t = OptionalWhole(m, "threads", 1, 256)) options.threads = static_cast<int>(*t);
  if (m.Has("global")) ReadStage(m.Map("global"), options.global, options.run_global);
  if (m.Has("local")) ReadStage(m.Map("local"), options.local, options.run_local);
  if (!options.run_global && !options.run_local) {
    m.Fail(m.Mentions("local") ? "local" : "global", "at least one stage enabled", "both with enabled: false");
  }
  return options;
}

// A validation message "key: …" of Problem/TunerOptions/Scenario, placed at the file key it names.
[[noreturn]] void ThrowLocated(const Context& c, const std::vector<ScenarioTerm>& scenarios,
                               const std::string& prefix, const std::invalid_argument& e) {
  std::string message = e.what();
  const std::size_t colon = message.find(": ");
  std::string key = colon == std::string::npos ? std::string() : message.substr(0, colon);
  std::string rest = colon == std::string::npos ? message : message.substr(colon + 2);
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    const std::string& name = scenarios[i].scenario.name;
    const std::string index = "scenarios[" + std::to_string(i) + "]";
    if (key == "scenario " + name) key = index;  // Scenario::Validate: "scenario NAME: field: …"
    if (key.starts_with("scenarios." + name + ".")) key = index + key.substr(10 + name.size());  // ".field"
  }
  if (!key.empty()) key = prefix + key;
  std::string located = c.path.string();
  if (const int line = key.empty() ? 0 : c.lines->LineOf(key); line > 0) located += ":" + std::to_string(line);
  throw InputError(located + ": " + (key.empty() ? "" : key + ": ") + rest);
}

}  // namespace

std::filesystem::path DefaultProblemPath() { return BundledConfigDir() / "problems" / "dclipid_paper.yaml"; }

std::filesystem::path ResolveProblemPath(std::string_view argument) {
  const std::filesystem::path given(argument);
  std::error_code ec;
  if (std::filesystem::exists(given, ec)) return given;
  if (!argument.empty() && argument.find('/') == std::string_view::npos && !given.has_extension()) {
    const std::filesystem::path bundled = BundledConfigDir() / "problems" / (std::string(argument) + ".yaml");
    if (std::filesystem::exists(bundled, ec)) return bundled;
  }
  return given;
}

ProblemFile ReadProblemFile(const std::filesystem::path& path) {
  YamlMap::LoadFile(path, "problem file");  // the file exists and is a YAML map (else one-line errors)
  YAML::Node raw = YAML::LoadFile(path.string());
  Context c{path, std::make_shared<YamlLines>(path)};

  // `tune` is a list of names, which the strict map reader has no accessor for: it is taken out here.
  std::optional<YAML::Node> tune_node;
  int tune_line = 0;
  for (auto it = raw.begin(); it != raw.end(); ++it) {
    const auto pair = *it;
    if (pair.first.IsScalar() && pair.first.Scalar() == "tune") tune_node = pair.second, tune_line = LineOfNode(pair.first);
  }
  if (tune_node) c.lines->Record("tune", tune_line);
  const YAML::Node& lookup = raw;  // const: looking up a missing key must not add it
  const YAML::Node bounds_node = lookup["bounds"];
  const YAML::Node scenarios_node = lookup["scenarios"];
  if (tune_node) raw.remove("tune");
  // `limits.margin_loops` is a list of names too.
  LoopList margin_loops;
  if (YAML::Node limits_node = lookup["limits"]; limits_node.IsDefined() && limits_node.IsMap()) {
    for (auto it = limits_node.begin(); it != limits_node.end(); ++it) {
      const auto pair = *it;
      if (pair.first.IsScalar() && pair.first.Scalar() == "margin_loops") {
        margin_loops = {pair.second, LineOfNode(pair.first)};
      }
    }
    if (margin_loops.node) {
      c.lines->Record("limits.margin_loops", margin_loops.line);
      limits_node.remove("margin_loops");
    }
  }
  YamlMap root(c.lines, raw, "", LineOfNode(raw));
  (void)root.Has("tune");  // listed among the known keys in messages

  if (root.Mentions("mass_kg") && !root.Mentions("airframe")) {
    root.Fail("mass_kg", "a problem file (name, airframe, gains, tune, scenarios, …)",
              "an airframe file; pass a problem file as --problem");
  }
  if (root.Mentions("controller") && root.Mentions("loop_rates_hz")) {
    root.Fail("controller", "a problem file (name, airframe, gains, tune, scenarios, …)",
              "a gains file; name it in a problem file's gains: key");
  }
  ProblemFile file;
  file.path = path;
  Problem& problem = file.problem;
  problem.name = root.Text("name", "a problem name");
  if (!IsPlainName(problem.name)) {
    root.Fail("name", PlainNameExpected("it names the output folder"), Quoted(problem.name));
  }
  file.description = root.OptionalText("description", "a text").value_or("");
  const std::filesystem::path base = path.parent_path();
  file.airframe_path = ExistingFile(root, "airframe", "airframe file", base);
  file.gains_path = ExistingFile(root, "gains", "gains file", base);
  problem.airframe = ReadAirframeFile(file.airframe_path).airframe;
  const GainsFile gains = ReadGainsFile(file.gains_path, "any", &problem.airframe);
  problem.initial = gains.params;
  const std::string family = FamilyName(gains.params);
  if (const auto controller = root.OptionalText("controller", "pid, cascade or dclipid")) {
    if (*controller != "pid" && *controller != "cascade" && *controller != "dclipid") {
      root.Fail("controller", "pid, cascade or dclipid", Quoted(*controller));
    }
    if (*controller != family) {
      root.Fail("gains", "a gains file for " + *controller + " (controller: " + *controller + ")",
                file.gains_path.string() + ", a gains file for " + family);
    }
  }
  if (!gains.airframe.empty() && gains.airframe != problem.airframe.name) {
    file.notes.push_back("the gains " + file.gains_path.string() + " were made for airframe '" + gains.airframe +
                         "'; tuned here on '" + problem.airframe.name + "'");
  }

  if (const auto firmware = root.OptionalText("firmware", kFirmwareKeys)) {
    if (!ParseFirmware(*firmware, problem.firmware)) root.Fail("firmware", kFirmwareKeys, Quoted(*firmware));
  } else if (const auto* cascade = std::get_if<CascadeParams>(&problem.initial)) {
    // Gains in a firmware's thrust form are meant for that firmware.
    const ThrustForm form = cascade->velocity.thrust_form;
    if (form == ThrustForm::kPx4 || form == ThrustForm::kArduPilot) {
      problem.firmware = form == ThrustForm::kPx4 ? Firmware::kPx4 : Firmware::kArduPilot;
      file.notes.push_back(std::string("firmware: ") + FirmwareKey(problem.firmware) + ", as the gains' velocity_pid.thrust_form " +
                           FirmwareKey(problem.firmware) + " says (firmware: none to tune without its ranges)");
    }
  }
  if (const auto cutoff = OptionalNumberIn(root, "firmware_gyro_cutoff_hz", "Hz", 0.0, 1e4)) {
    if (problem.firmware == Firmware::kNone) {
      root.Fail("firmware_gyro_cutoff_hz", "a firmware: px4, ardupilot or betaflight beside it", "firmware: none");
    }
    file.firmware_gyro_cutoff_hz = *cutoff;
  }

  const ParameterNames names(problem.initial);
  if (tune_node) problem.tuned_parameters = ReadTune(c, *tune_node, tune_line, names);
  problem.ties = ReadTies(c, root, problem.tuned_parameters, names);
  problem.bounds = ReadBounds(c, root, bounds_node, problem.tuned_parameters, problem.ties, names);
  problem.scenarios = ReadScenarios(root, scenarios_node);
  problem.spread = ReadSpread(root);
  problem.limits = ReadLimits(c, root, margin_loops);
  problem.simulation = ReadSimulation(root, problem.initial, problem.airframe);
  file.options = ReadOptimizer(root);
  if (root.Has("validation")) file.validation = ReadDispersions(c, root, problem.airframe);
  root.RejectUnknown();

  try {
    problem.Validate();
  } catch (const std::invalid_argument& e) {
    ThrowLocated(c, problem.scenarios, "", e);
  }
  try {
    file.options.Validate();
  } catch (const std::invalid_argument& e) {
    ThrowLocated(c, problem.scenarios, "optimizer.", e);
  }

  // The search starts from the gains clamped into the bounds: say so when that moves them.
  for (const Field& field : FieldsOf(problem.initial)) {
    if (!field.info.tunable || !Searched(field.key, problem.tuned_parameters, problem.ties)) continue;
    double lower = field.info.search_lower, upper = field.info.search_upper;
    for (const auto& [name, range] : problem.bounds) {
      if (name == field.key) lower = range.first, upper = range.second;
    }
    if (field.value < lower || field.value > upper) {
      const double k = field.info.file_scale;
      const std::string unit = FileUnit(field.key, field.info);
      file.notes.push_back("the initial " + field.key + " = " + ShortestText(field.value * k) +
                           " lies outside its search bounds " + Range(lower * k, upper * k, unit) +
                           "; the search starts from the nearest bound");
    }
  }
  return file;
}

Dispersions ReadDispersionsFile(const std::filesystem::path& path, const Airframe& airframe) {
  YamlMap::LoadFile(path, "dispersions file");
  const YAML::Node raw = YAML::LoadFile(path.string());
  Context c{path, std::make_shared<YamlLines>(path)};
  YamlMap root(c.lines, raw, "", LineOfNode(raw));
  Dispersions d = ReadDispersions(c, root, airframe);
  root.RejectUnknown();
  return d;
}

}  // namespace quadtune
