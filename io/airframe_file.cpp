#include "io/airframe_file.hpp"

#include <optional>

#include <yaml-cpp/yaml.h>

#include "io/input_error.hpp"
#include "io/number_text.hpp"
#include "io/output_file.hpp"
#include "io/yaml_reader.hpp"
#include "io/yaml_writing.hpp"

namespace quadtune {
namespace {

int SpinFromText(YamlMap& rotor) {
  const std::string spin = rotor.Text("spin", "cw or ccw (seen from above)");
  if (spin == "ccw") return +1;
  if (spin == "cw") return -1;
  rotor.Fail("spin", "cw or ccw (seen from above)", Quoted(spin));
}

// An identified 95 % interval [lo, hi] (required key); lo may be 0 unless `positive`.
Interval RequiredInterval(YamlMap& map, const char* key, const char* unit, bool positive) {
  const std::vector<double> v = map.ListOfNumbers(key, 2, unit);
  const bool lo_ok = positive ? v[0] > 0.0 : v[0] >= 0.0;
  if (!(lo_ok && v[0] <= v[1])) {
    map.Fail(key, positive ? "an interval [lo, hi] with 0 < lo <= hi" : "an interval [lo, hi] with 0 <= lo <= hi",
             "[" + ShortestText(v[0]) + ", " + ShortestText(v[1]) + "]");
  }
  return Interval{.lo = v[0], .hi = v[1]};
}

// The same, as an optional key.
std::optional<Interval> OptionalInterval(YamlMap& map, const char* key, const char* unit, bool positive) {
  if (!map.Has(key)) return std::nullopt;
  return RequiredInterval(map, key, unit, positive);
}

}  // namespace

AirframeFile ReadAirframeFile(const std::filesystem::path& path) {
  YamlMap root = YamlMap::LoadFile(path, "airframe file");
  if (root.Mentions("controller") && !root.Mentions("mass_kg")) {
    root.Fail("controller", "an airframe file (name, mass_kg, inertia_kg_m2, rotors, motor, ...)",
              "a gains file; pass it as --controller or --gains");
  }
  AirframeFile file;
  Airframe& a = file.airframe;
  a.name = root.Text("name", "an airframe name");
  if (!IsPlainName(a.name)) root.Fail("name", PlainNameExpected("it names the bundled gains files"), Quoted(a.name));
  file.description = root.OptionalText("description", "a text").value_or("");
  a.mass_kg = root.Number("mass_kg", "kg");
  a.gravity_m_s2 = root.Number("gravity_m_s2", "m/s^2");
  YamlMap& inertia = root.Map("inertia_kg_m2");
  a.inertia_kg_m2 = {inertia.Number("x", "kg m^2"), inertia.Number("y", "kg m^2"), inertia.Number("z", "kg m^2")};
  if (root.Has("inertia_ci95_kg_m2")) {
    YamlMap& ci = root.Map("inertia_ci95_kg_m2");
    a.inertia_ci95_kg_m2 = {RequiredInterval(ci, "x", "kg m^2", true), RequiredInterval(ci, "y", "kg m^2", true),
                            RequiredInterval(ci, "z", "kg m^2", true)};
  }
  a.thrust_coefficient_N_per_rad2_s2 = root.Number("thrust_coefficient_N_per_rad2_s2", "N/(rad/s)^2");
  a.thrust_coefficient_ci95_N_per_rad2_s2 =
      OptionalInterval(root, "thrust_coefficient_ci95_N_per_rad2_s2", "N/(rad/s)^2", true);
  a.torque_coefficient_Nm_per_rad2_s2 = root.Number("torque_coefficient_Nm_per_rad2_s2", "N m/(rad/s)^2");
  a.torque_coefficient_ci95_Nm_per_rad2_s2 =
      OptionalInterval(root, "torque_coefficient_ci95_Nm_per_rad2_s2", "N m/(rad/s)^2", true);
  a.rotor_inertia_kg_m2 = root.Number("rotor_inertia_kg_m2", "kg m^2");
  const std::vector<YamlMap*> rotors = root.ListOfMaps("rotors", 4, "rotor maps {name, position_m, spin}");
  for (std::size_t i = 0; i < 4; ++i) {
    YamlMap& r = *rotors[i];
    file.rotor_names[i] = r.OptionalText("name", "a rotor name").value_or("");
    const std::vector<double> p = r.ListOfNumbers("position_m", 3, "m");
    a.rotors[i].position_B_m = {p[0], p[1], p[2]};
    a.rotors[i].spin_direction = SpinFromText(r);
  }
  YamlMap& motor = root.Map("motor");
  MotorModel& m = a.motor;
  m.time_constant_s = motor.Number("time_constant_s", "s");
  m.time_constant_fall_s = motor.OptionalNumber("time_constant_fall_s", "s").value_or(0.0);
  m.delay_s = motor.Number("delay_s", "s");
  m.speed_min_rad_s = motor.Number("speed_min_rad_s", "rad/s");
  m.speed_max_rad_s = motor.Number("speed_max_rad_s", "rad/s");
  m.throttle_slope_rad_s = motor.OptionalNumber("throttle_slope_rad_s", "rad/s").value_or(0.0);
  m.throttle_offset_rad_s = motor.OptionalNumber("throttle_offset_rad_s", "rad/s").value_or(0.0);
  m.time_constant_ci95_s = OptionalInterval(motor, "time_constant_ci95_s", "s", false);
  m.delay_ci95_s = OptionalInterval(motor, "delay_ci95_s", "s", false);
  if (root.Has("aero")) {
    YamlMap& aero = root.Map("aero");
    a.aero.linear_drag_xy_1_s = aero.OptionalNumber("linear_drag_xy_1_s", "1/s").value_or(0.0);
    a.aero.linear_drag_z_1_s = aero.OptionalNumber("linear_drag_z_1_s", "1/s").value_or(0.0);
    a.aero.quadratic_drag_N_per_m2_s2 = aero.OptionalNumber("quadratic_drag_N_per_m2_s2", "N/(m/s)^2").value_or(0.0);
    a.aero.centre_offset_m = aero.OptionalNumber("centre_offset_m", "m").value_or(0.0);
  }
  if (root.Has("sources")) file.sources = root.TextMap("sources");
  root.RejectUnknown();
  try {
    a.Validate();
  } catch (const std::invalid_argument& e) {
    throw root.lines().Locate(e);
  }
  return file;
}

Airframe LoadAirframe(const std::filesystem::path& path) { return ReadAirframeFile(path).airframe; }

std::string AirframeYaml(const AirframeFile& file) {
  const Airframe& a = file.airframe;
  auto number = [](YAML::Emitter& out, const char* key, double value, const char* unit) {
    out << YAML::Key << key << YAML::Value << ShortestText(value) << YAML::Comment(unit);
  };
  auto interval = [](YAML::Emitter& out, const char* key, const std::optional<Interval>& ci, const char* unit) {
    if (!ci) return;
    out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq << ShortestText(ci->lo)
        << ShortestText(ci->hi) << YAML::EndSeq
        << YAML::Comment(std::string("identified 95 % interval [") + unit + "]");
  };
  YAML::Emitter out;
  out << YAML::Comment("quadtune airframe (FLU body axes, SI units). Written by quadtune.") << YAML::Newline;
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << a.name;
  if (!file.description.empty()) EmitText(out, "description", file.description);
  number(out, "mass_kg", a.mass_kg, "kg");
  number(out, "gravity_m_s2", a.gravity_m_s2, "m/s^2");
  out << YAML::Key << "inertia_kg_m2" << YAML::Value << YAML::BeginMap;
  number(out, "x", a.inertia_kg_m2.x(), "kg m^2");
  number(out, "y", a.inertia_kg_m2.y(), "kg m^2");
  number(out, "z", a.inertia_kg_m2.z(), "kg m^2");
  out << YAML::EndMap;
  if (a.inertia_ci95_kg_m2) {
    out << YAML::Key << "inertia_ci95_kg_m2" << YAML::Value << YAML::BeginMap;
    interval(out, "x", (*a.inertia_ci95_kg_m2)[0], "kg m^2");
    interval(out, "y", (*a.inertia_ci95_kg_m2)[1], "kg m^2");
    interval(out, "z", (*a.inertia_ci95_kg_m2)[2], "kg m^2");
    out << YAML::EndMap;
  }
  number(out, "thrust_coefficient_N_per_rad2_s2", a.thrust_coefficient_N_per_rad2_s2, "N/(rad/s)^2: f = c_T w^2");
  interval(out, "thrust_coefficient_ci95_N_per_rad2_s2", a.thrust_coefficient_ci95_N_per_rad2_s2, "N/(rad/s)^2");
  number(out, "torque_coefficient_Nm_per_rad2_s2", a.torque_coefficient_Nm_per_rad2_s2, "N m/(rad/s)^2: |tau| = c_Q w^2");
  interval(out, "torque_coefficient_ci95_Nm_per_rad2_s2", a.torque_coefficient_ci95_Nm_per_rad2_s2, "N m/(rad/s)^2");
  number(out, "rotor_inertia_kg_m2", a.rotor_inertia_kg_m2, "kg m^2, one rotor");
  out << YAML::Key << "rotors" << YAML::Value << YAML::BeginSeq;
  for (std::size_t i = 0; i < 4; ++i) {
    const Rotor& r = a.rotors[i];
    out << YAML::BeginMap;
    if (!file.rotor_names[i].empty()) out << YAML::Key << "name" << YAML::Value << file.rotor_names[i];
    out << YAML::Key << "position_m" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int k = 0; k < 3; ++k) out << ShortestText(r.position_B_m[k]);
    out << YAML::EndSeq;
    out << YAML::Key << "spin" << YAML::Value << (r.spin_direction > 0 ? "ccw" : "cw");
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  const MotorModel& m = a.motor;
  out << YAML::Key << "motor" << YAML::Value << YAML::BeginMap;
  number(out, "time_constant_s", m.time_constant_s, "rise; 0 = ideal motor");
  if (m.time_constant_fall_s != 0.0) number(out, "time_constant_fall_s", m.time_constant_fall_s, "fall");
  number(out, "delay_s", m.delay_s, "pure delay");
  number(out, "speed_min_rad_s", m.speed_min_rad_s, "rad/s");
  number(out, "speed_max_rad_s", m.speed_max_rad_s, "rad/s");
  if (m.throttle_slope_rad_s != 0.0 || m.throttle_offset_rad_s != 0.0) {
    number(out, "throttle_slope_rad_s", m.throttle_slope_rad_s, "w = slope * throttle + offset");
    number(out, "throttle_offset_rad_s", m.throttle_offset_rad_s, "rad/s");
  }
  interval(out, "time_constant_ci95_s", m.time_constant_ci95_s, "s");
  interval(out, "delay_ci95_s", m.delay_ci95_s, "s");
  out << YAML::EndMap;
  const AeroModel& aero = a.aero;
  if (aero.HasDrag() || aero.centre_offset_m != 0.0) {
    out << YAML::Key << "aero" << YAML::Value << YAML::BeginMap;
    number(out, "linear_drag_xy_1_s", aero.linear_drag_xy_1_s, "rotor drag per unit mass at hover");
    number(out, "linear_drag_z_1_s", aero.linear_drag_z_1_s, "1/s");
    number(out, "quadratic_drag_N_per_m2_s2", aero.quadratic_drag_N_per_m2_s2, "body drag 1/2 rho C_d A");
    number(out, "centre_offset_m", aero.centre_offset_m, "aerodynamic centre above the CG");
    out << YAML::EndMap;
  }
  if (!file.sources.empty()) {
    out << YAML::Key << "sources" << YAML::Value << YAML::BeginMap;
    for (const auto& [key, text] : file.sources) out << YAML::Key << key << YAML::Value << text;
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  return ReplaceFoldedText(std::string(out.c_str()) + "\n", "description", file.description);
}

void SaveAirframe(const std::filesystem::path& path, const AirframeFile& file, bool overwrite) {
  const std::string text = AirframeYaml(file);
  OutputFile output(path, overwrite);
  output.stream() << text;
  output.Commit();
}

void SaveAirframe(const std::filesystem::path& path, const Airframe& airframe, bool overwrite) {
  AirframeFile file;
  file.airframe = airframe;
  SaveAirframe(path, file, overwrite);
}

}  // namespace quadtune
