// Airframe YAML: every bad input gives one line "FILE:LINE: KEY: expected …, found …"; the bundled
// airframes load, round-trip through Save exactly, and paper_table1 is docs/model.md §1.2.
#include "io/airframe_file.hpp"

#include <limits>
#include <optional>
#include <stdexcept>

#include <gtest/gtest.h>

#include "io/input_error.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/test_data.hpp"

namespace quadtune::app {
namespace {

using test::LineContaining;
using test::Replace;
using test::ScratchDir;
using test::WriteFile;

const std::string kValid = R"(name: small_x
mass_kg: 1.5
gravity_m_s2: 9.81
inertia_kg_m2:
  x: 0.01
  y: 0.01
  z: 0.018
thrust_coefficient_N_per_rad2_s2: 6e-6
torque_coefficient_Nm_per_rad2_s2: 1e-7
rotor_inertia_kg_m2: 2e-5
rotors:
  - {name: M1, position_m: [-0.15, -0.15, 0], spin: cw}
  - {name: M2, position_m: [0.15, 0.15, 0], spin: cw}
  - {name: M3, position_m: [-0.15, 0.15, 0], spin: ccw}
  - {name: M4, position_m: [0.15, -0.15, 0], spin: ccw}
motor:
  time_constant_s: 0.02
  delay_s: 0.003
  speed_min_rad_s: 100
  speed_max_rad_s: 1000
)";

// Loads `text` as a file and returns the error message (the test fails if it loads).
std::string LoadError(const ScratchDir& dir, const std::string& text, std::string* path_out = nullptr) {
  const auto path = WriteFile(dir / "frame.yaml", text);
  if (path_out != nullptr) *path_out = path.string();
  try {
    (void)LoadAirframe(path);
  } catch (const InputError& e) {
    EXPECT_ONE_LINE(std::string(e.what()));
    return e.what();
  }
  ADD_FAILURE() << "loaded without error:\n" << text;
  return "";
}

// "FILE:LINE: " for the line of `needle` in `text`.
std::string At(const ScratchDir& dir, const std::string& text, const std::string& needle) {
  return (dir / "frame.yaml").string() + ":" + std::to_string(LineContaining(text, needle)) + ": ";
}

bool StartsWith(const std::string& text, const std::string& prefix) { return text.rfind(prefix, 0) == 0; }

TEST(AirframeFile, ValidFileLoads) {
  ScratchDir dir;
  const AirframeFile file = ReadAirframeFile(WriteFile(dir / "frame.yaml", kValid));
  EXPECT_EQ(file.airframe.name, "small_x");
  EXPECT_EQ(file.airframe.mass_kg, 1.5);
  EXPECT_EQ(file.airframe.rotors[2].spin_direction, +1);
  EXPECT_EQ(file.airframe.rotors[0].spin_direction, -1);
  EXPECT_EQ(file.airframe.motor.delay_s, 0.003);
  EXPECT_EQ(file.rotor_names[3], "M4");
}

TEST(AirframeFile, MissingFile) {
  ScratchDir dir;
  const auto path = dir / "nowhere.yaml";
  try {
    (void)LoadAirframe(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_ONE_LINE(std::string(e.what()));
    EXPECT_EQ(std::string(e.what()), path.string() + ": expected an existing airframe file, found no such file");
  }
}

TEST(AirframeFile, YamlSyntaxError) {
  ScratchDir dir;
  const std::string text = Replace(kValid, "mass_kg: 1.5", "mass_kg: [1.5");
  const std::string error = LoadError(dir, text);
  EXPECT_TRUE(StartsWith(error, (dir / "frame.yaml").string() + ":")) << error;
  EXPECT_NE(error.find("expected valid YAML, found a syntax error"), std::string::npos) << error;
}

TEST(AirframeFile, MissingKey) {
  ScratchDir dir;
  const std::string text = Replace(kValid, "gravity_m_s2: 9.81\n", "");
  EXPECT_EQ(LoadError(dir, text), (dir / "frame.yaml").string() +
                                      ":1: gravity_m_s2: expected a number [m/s^2], found no such key");
  // A nested key names its parent's line.
  const std::string nested = Replace(kValid, "  delay_s: 0.003\n", "");
  EXPECT_EQ(LoadError(dir, nested),
            At(dir, nested, "motor:") + "motor.delay_s: expected a number [s], found no such key");
}

TEST(AirframeFile, MisspeltKeyIsPointedAt) {
  ScratchDir dir;
  const std::string text = Replace(kValid, "mass_kg: 1.5", "mas_kg: 1.5");
  const std::string error = LoadError(dir, text);
  EXPECT_NE(error.find("mass_kg: expected a number [kg], found no such key (is 'mas_kg' at line 2 a misspelling?)"),
            std::string::npos)
      << error;
}

TEST(AirframeFile, UnknownKey) {
  ScratchDir dir;
  const std::string text = kValid + "colour: red\n";
  const std::string error = LoadError(dir, text);
  EXPECT_TRUE(StartsWith(error, At(dir, text, "colour:") + "colour: expected one of name, ")) << error;
  EXPECT_NE(error.find(", found an unknown key"), std::string::npos) << error;
  const std::string nested = Replace(kValid, "  delay_s: 0.003\n", "  delay_s: 0.003\n  lag_s: 0.1\n");
  EXPECT_TRUE(StartsWith(LoadError(dir, nested), At(dir, nested, "lag_s") + "motor.lag_s: expected one of"));
}

TEST(AirframeFile, RepeatedKey) {
  ScratchDir dir;
  const std::string text = kValid + "mass_kg: 2\n";
  EXPECT_EQ(LoadError(dir, text),
            (dir / "frame.yaml").string() + ":21: mass_kg: expected each key once, found it again (first at line 2)");
}

TEST(AirframeFile, NegativeMass) {
  ScratchDir dir;
  const std::string text = Replace(kValid, "mass_kg: 1.5", "mass_kg: -1.5");
  EXPECT_EQ(LoadError(dir, text), At(dir, text, "mass_kg") + "mass_kg: expected a positive mass, found -1.5");
}

// An absurd value is refused by its own key and line, not by a key computed from it (the motor's maximum
// speed, from the mass) or not at all (a 1e308 s motor time constant).
TEST(AirframeFile, AbsurdMassAndMotorLagAreRefusedByName) {
  ScratchDir dir;
  const std::string heavy = Replace(kValid, "mass_kg: 1.5", "mass_kg: 1e308");
  EXPECT_EQ(LoadError(dir, heavy), At(dir, heavy, "mass_kg") + "mass_kg: expected a mass up to 10000 kg, found 1e+308");
  const std::string slow = Replace(kValid, "time_constant_s: 0.02", "time_constant_s: 1e308");
  ASSERT_NE(slow, kValid);
  EXPECT_NE(LoadError(dir, slow).find("motor.time_constant_s: expected a motor time constant up to 10 s, found 1e+308"),
            std::string::npos)
      << LoadError(dir, slow);
}

TEST(AirframeFile, NestingAThousandDeepIsSaidToBeThat) {
  ScratchDir dir;
  const std::string deep = kValid + "extra: " + std::string(1000, '[') + std::string(1000, ']') + "\n";
  EXPECT_NE(LoadError(dir, deep).find(":21: expected YAML nested at most 64 deep, found deeper nesting of [ and {"),
            std::string::npos)
      << LoadError(dir, deep);
  // Brackets in comments and quotes do not count.
  EXPECT_NO_THROW((void)LoadAirframe(WriteFile(dir / "commented.yaml", kValid + "# " + std::string(100, '[') + "\n")));
}

TEST(AirframeFile, ASecondDocumentIsRefused) {  // YAML::Load read the first and dropped the rest
  ScratchDir dir;
  const std::string two = kValid + "---\nmass_kg: 99\n";
  EXPECT_NE(LoadError(dir, two).find(":21: expected one YAML document, found a second one starting here"),
            std::string::npos)
      << LoadError(dir, two);
  EXPECT_NO_THROW((void)LoadAirframe(WriteFile(dir / "marked.yaml", "---\n" + kValid)));  // a leading marker is fine
}

TEST(AirframeFile, InertiaNotPositive) {
  ScratchDir dir;
  const std::string text = Replace(kValid, "  y: 0.01", "  y: 0");
  EXPECT_EQ(LoadError(dir, text),
            At(dir, text, "  y: 0") + "inertia_kg_m2.y: expected a positive principal inertia, found 0");
}

TEST(AirframeFile, SpeedMinAboveSpeedMax) {
  ScratchDir dir;
  const std::string text = Replace(kValid, "speed_min_rad_s: 100", "speed_min_rad_s: 1200");
  EXPECT_EQ(LoadError(dir, text),
            At(dir, text, "speed_max_rad_s") +
                "motor.speed_max_rad_s: expected a value greater than motor.speed_min_rad_s, found 1000");
}

TEST(AirframeFile, WrongType) {
  ScratchDir dir;
  const std::string text = Replace(kValid, "mass_kg: 1.5", "mass_kg: heavy");
  EXPECT_EQ(LoadError(dir, text), At(dir, text, "mass_kg") + "mass_kg: expected a number [kg], found 'heavy'");
  const std::string quoted = Replace(kValid, "mass_kg: 1.5", "mass_kg: \"1.5\"");
  EXPECT_EQ(LoadError(dir, quoted),
            At(dir, quoted, "mass_kg") + "mass_kg: expected a number [kg], found the quoted text '1.5'");
  const std::string map = Replace(kValid, "mass_kg: 1.5", "mass_kg: {value: 1.5}");
  EXPECT_EQ(LoadError(dir, map), At(dir, map, "mass_kg") + "mass_kg: expected a number [kg], found a map");
  const std::string element = Replace(kValid, "[0.15, 0.15, 0]", "[0.15, left, 0]");
  EXPECT_EQ(LoadError(dir, element),
            At(dir, element, "left") + "rotors[1].position_m[1]: expected a number [m], found 'left'");
  const std::string spin = Replace(kValid, "spin: ccw}", "spin: up}");
  EXPECT_EQ(LoadError(dir, spin),
            At(dir, spin, "spin: up") + "rotors[2].spin: expected cw or ccw (seen from above), found 'up'");
}

TEST(AirframeFile, RotorListOfWrongLength) {
  ScratchDir dir;
  const std::string text = Replace(kValid, "  - {name: M4, position_m: [0.15, -0.15, 0], spin: ccw}\n", "");
  EXPECT_EQ(LoadError(dir, text),
            At(dir, text, "rotors:") +
                "rotors: expected a list of exactly 4 rotor maps {name, position_m, spin}, found a list of 3");
  const std::string five = Replace(kValid, "motor:", "  - {position_m: [0, 0, 0], spin: cw}\nmotor:");
  EXPECT_NE(LoadError(dir, five).find("found a list of 5"), std::string::npos);
}

TEST(AirframeFile, EmptyFileAndNonMap) {
  ScratchDir dir;
  EXPECT_EQ(LoadError(dir, ""), (dir / "frame.yaml").string() +
                                    ":1: expected a map of airframe file keys, found an empty document");
  EXPECT_NE(LoadError(dir, "- 1\n- 2\n").find("found a list of 2"), std::string::npos);
}

TEST(AirframeFile, NameMustBeUsableInFileNames) {
  ScratchDir dir;
  const std::string text = Replace(kValid, "name: small_x", "name: small x/2");
  EXPECT_NE(LoadError(dir, text).find(":1: name: expected a name of letters, digits"), std::string::npos);
  // Letters in ASCII only, whatever the locale; no bytes that are not UTF-8; not a folder's own names.
  for (const std::string& name : std::vector<std::string>{"caf\xC3\xA9", "x\xFF", "..", "."}) {
    EXPECT_NE(LoadError(dir, Replace(kValid, "name: small_x", "name: " + name))
                  .find(":1: name: expected a name of letters, digits, '.', '_' or '-' in ASCII"),
              std::string::npos)
        << name;
  }
}

TEST(AirframeFile, PaperTable1IsDclipidSection12) {
  const Airframe a = LoadAirframe(quadtune::test::SourceDir() / "configs/airframes/paper_table1.yaml");
  EXPECT_EQ(a.name, "paper_table1");
  EXPECT_EQ(a.mass_kg, 2.0);
  EXPECT_EQ(a.gravity_m_s2, 9.8);
  EXPECT_EQ(a.inertia_kg_m2, Eigen::Vector3d(0.0108634, 0.0108634, 0.0124605));
  EXPECT_EQ(a.thrust_coefficient_N_per_rad2_s2, 3.13e-5);
  EXPECT_EQ(a.torque_coefficient_Nm_per_rad2_s2, 7.5e-7);
  EXPECT_EQ(a.rotor_inertia_kg_m2, 6e-5);
  const std::array<Rotor, 4> expected = SquareXRotors(0.2);  // M1 RR cw, M2 FL cw, M3 RL ccw, M4 FR ccw
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(a.rotors[i].position_B_m, expected[i].position_B_m) << "rotor " << i + 1;
    EXPECT_EQ(a.rotors[i].spin_direction, expected[i].spin_direction) << "rotor " << i + 1;
  }
  EXPECT_EQ(a.motor.time_constant_s, 0.0);
  EXPECT_EQ(a.motor.time_constant_fall_s, 0.0);
  EXPECT_EQ(a.motor.delay_s, 0.0);
  EXPECT_EQ(a.motor.speed_min_rad_s, 0.0);
  EXPECT_EQ(a.motor.speed_max_rad_s, 800.0);
}

void ExpectSameInterval(const std::optional<Interval>& a, const std::optional<Interval>& b, const char* what) {
  ASSERT_EQ(a.has_value(), b.has_value()) << what;
  if (a) {
    EXPECT_EQ(a->lo, b->lo) << what;
    EXPECT_EQ(a->hi, b->hi) << what;
  }
}

void ExpectSame(const AirframeFile& x, const AirframeFile& y) {
  const Airframe& a = x.airframe;
  const Airframe& b = y.airframe;
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.mass_kg, b.mass_kg);
  EXPECT_EQ(a.gravity_m_s2, b.gravity_m_s2);
  EXPECT_EQ(a.inertia_kg_m2, b.inertia_kg_m2);
  EXPECT_EQ(a.thrust_coefficient_N_per_rad2_s2, b.thrust_coefficient_N_per_rad2_s2);
  EXPECT_EQ(a.torque_coefficient_Nm_per_rad2_s2, b.torque_coefficient_Nm_per_rad2_s2);
  EXPECT_EQ(a.rotor_inertia_kg_m2, b.rotor_inertia_kg_m2);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(a.rotors[i].position_B_m, b.rotors[i].position_B_m);
    EXPECT_EQ(a.rotors[i].spin_direction, b.rotors[i].spin_direction);
  }
  EXPECT_EQ(a.motor.time_constant_s, b.motor.time_constant_s);
  EXPECT_EQ(a.motor.time_constant_fall_s, b.motor.time_constant_fall_s);
  ExpectSameInterval(a.motor.time_constant_ci95_s, b.motor.time_constant_ci95_s, "motor.time_constant_ci95_s");
  ExpectSameInterval(a.motor.delay_ci95_s, b.motor.delay_ci95_s, "motor.delay_ci95_s");
  ASSERT_EQ(a.inertia_ci95_kg_m2.has_value(), b.inertia_ci95_kg_m2.has_value());
  if (a.inertia_ci95_kg_m2) {
    for (std::size_t i = 0; i < 3; ++i) {
      ExpectSameInterval((*a.inertia_ci95_kg_m2)[i], (*b.inertia_ci95_kg_m2)[i], "inertia_ci95_kg_m2");
    }
  }
  ExpectSameInterval(a.thrust_coefficient_ci95_N_per_rad2_s2, b.thrust_coefficient_ci95_N_per_rad2_s2,
                     "thrust_coefficient_ci95_N_per_rad2_s2");
  ExpectSameInterval(a.torque_coefficient_ci95_Nm_per_rad2_s2, b.torque_coefficient_ci95_Nm_per_rad2_s2,
                     "torque_coefficient_ci95_Nm_per_rad2_s2");
  EXPECT_EQ(a.aero.linear_drag_xy_1_s, b.aero.linear_drag_xy_1_s);
  EXPECT_EQ(a.aero.linear_drag_z_1_s, b.aero.linear_drag_z_1_s);
  EXPECT_EQ(a.aero.quadratic_drag_N_per_m2_s2, b.aero.quadratic_drag_N_per_m2_s2);
  EXPECT_EQ(a.aero.centre_offset_m, b.aero.centre_offset_m);
  EXPECT_EQ(a.motor.delay_s, b.motor.delay_s);
  EXPECT_EQ(a.motor.speed_min_rad_s, b.motor.speed_min_rad_s);
  EXPECT_EQ(a.motor.speed_max_rad_s, b.motor.speed_max_rad_s);
  EXPECT_EQ(a.motor.throttle_slope_rad_s, b.motor.throttle_slope_rad_s);
  EXPECT_EQ(a.motor.throttle_offset_rad_s, b.motor.throttle_offset_rad_s);
  EXPECT_EQ(x.description, y.description);
  EXPECT_EQ(x.rotor_names, y.rotor_names);
  EXPECT_EQ(x.sources, y.sources);
}

TEST(AirframeFile, EveryBundledAirframeRoundTrips) {
  ScratchDir dir;
  int count = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(quadtune::test::SourceDir() / "configs/airframes")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const AirframeFile loaded = ReadAirframeFile(entry.path());
    const auto copy = dir / entry.path().filename().string();
    SaveAirframe(copy, loaded);
    ExpectSame(loaded, ReadAirframeFile(copy));
    ++count;
  }
  EXPECT_GE(count, 4);  // paper_table1(_lag) and the real airframes
}

TEST(AirframeFile, DragAndMotorIntervalsRoundTrip) {
  ScratchDir dir;
  const std::string text = Replace(kValid, "  speed_max_rad_s: 1000\n",
                                   "  speed_max_rad_s: 1000\n  time_constant_ci95_s: [0.018, 0.023]\n"
                                   "  delay_ci95_s: [0.002, 0.004]\naero:\n  linear_drag_xy_1_s: 0.37\n"
                                   "  quadratic_drag_N_per_m2_s2: 0.055\n");
  const AirframeFile file = ReadAirframeFile(WriteFile(dir / "frame.yaml", text));
  ASSERT_TRUE(file.airframe.motor.time_constant_ci95_s.has_value());
  EXPECT_EQ(file.airframe.motor.time_constant_ci95_s->hi, 0.023);
  EXPECT_EQ(file.airframe.motor.delay_ci95_s->lo, 0.002);
  EXPECT_EQ(file.airframe.aero.linear_drag_xy_1_s, 0.37);
  EXPECT_EQ(file.airframe.aero.linear_drag_z_1_s, 0.0);  // left out: no drag on that axis
  SaveAirframe(dir / "copy.yaml", file);
  const AirframeFile again = ReadAirframeFile(dir / "copy.yaml");
  ExpectSame(file, again);
  EXPECT_EQ(again.airframe.motor.time_constant_ci95_s->lo, 0.018);
  EXPECT_EQ(again.airframe.motor.delay_ci95_s->hi, 0.004);
  EXPECT_EQ(again.airframe.aero.quadratic_drag_N_per_m2_s2, 0.055);
  const std::string reversed = Replace(text, "[0.018, 0.023]", "[0.023, 0.018]");
  EXPECT_EQ(LoadError(dir, reversed), At(dir, reversed, "time_constant_ci95_s") +
                                          "motor.time_constant_ci95_s: expected an interval [lo, hi] with 0 <= lo "
                                          "<= hi, found [0.023, 0.018]");
  const std::string negative = Replace(text, "linear_drag_xy_1_s: 0.37", "linear_drag_xy_1_s: -0.37");
  EXPECT_EQ(LoadError(dir, negative),
            At(dir, negative, "linear_drag_xy_1_s") + "aero.linear_drag_xy_1_s: expected a value >= 0, found -0.37");
}

TEST(AirframeFile, VehicleIntervalsRoundTripAndAreChecked) {
  ScratchDir dir;
  std::string text = Replace(kValid, "  z: 0.018\n",
                             "  z: 0.018\ninertia_ci95_kg_m2:\n  x: [0.009, 0.011]\n  y: [0.0095, 0.0105]\n"
                             "  z: [0.017, 0.019]\n");
  text = Replace(text, "thrust_coefficient_N_per_rad2_s2: 6e-6\n",
                 "thrust_coefficient_N_per_rad2_s2: 6e-6\nthrust_coefficient_ci95_N_per_rad2_s2: [5.8e-6, 6.2e-6]\n");
  text = Replace(text, "torque_coefficient_Nm_per_rad2_s2: 1e-7\n",
                 "torque_coefficient_Nm_per_rad2_s2: 1e-7\ntorque_coefficient_ci95_Nm_per_rad2_s2: [9e-8, 1.1e-7]\n");
  const AirframeFile file = ReadAirframeFile(WriteFile(dir / "frame.yaml", text));
  const Airframe& a = file.airframe;
  ASSERT_TRUE(a.inertia_ci95_kg_m2.has_value());
  EXPECT_EQ((*a.inertia_ci95_kg_m2)[0].lo, 0.009);
  EXPECT_EQ((*a.inertia_ci95_kg_m2)[1].hi, 0.0105);
  EXPECT_EQ((*a.inertia_ci95_kg_m2)[2].lo, 0.017);
  ASSERT_TRUE(a.thrust_coefficient_ci95_N_per_rad2_s2.has_value());
  EXPECT_EQ(a.thrust_coefficient_ci95_N_per_rad2_s2->lo, 5.8e-6);
  ASSERT_TRUE(a.torque_coefficient_ci95_Nm_per_rad2_s2.has_value());
  EXPECT_EQ(a.torque_coefficient_ci95_Nm_per_rad2_s2->hi, 1.1e-7);
  EXPECT_FALSE(a.motor.delay_ci95_s.has_value());

  // Written with the interval comment, each right after the key it belongs to; read back the same.
  const std::string yaml = AirframeYaml(file);
  const int inertia_z = LineContaining(yaml, "  z: 0.018"), ci_x = LineContaining(yaml, "x: [0.009, 0.011]");
  EXPECT_EQ(LineContaining(yaml, "inertia_ci95_kg_m2:"), inertia_z + 1) << yaml;
  EXPECT_EQ(ci_x, inertia_z + 2) << yaml;
  EXPECT_EQ(LineContaining(yaml,
                           "thrust_coefficient_ci95_N_per_rad2_s2: [5.8e-06, 6.2e-06]  # identified 95 % "
                           "interval [N/(rad/s)^2]"),
            LineContaining(yaml, "thrust_coefficient_N_per_rad2_s2:") + 1)
      << yaml;
  EXPECT_EQ(LineContaining(yaml, "torque_coefficient_ci95_Nm_per_rad2_s2: [9e-08, 1.1e-07]"),
            LineContaining(yaml, "torque_coefficient_Nm_per_rad2_s2:") + 1)
      << yaml;
  SaveAirframe(dir / "copy.yaml", file);
  ExpectSame(file, ReadAirframeFile(dir / "copy.yaml"));
  // Without intervals nothing is written.
  EXPECT_EQ(AirframeYaml(ReadAirframeFile(WriteFile(dir / "plain.yaml", kValid))).find("ci95"), std::string::npos);

  const std::string reversed = Replace(text, "[5.8e-6, 6.2e-6]", "[2, 1]");
  EXPECT_EQ(LoadError(dir, reversed), At(dir, reversed, "thrust_coefficient_ci95") +
                                          "thrust_coefficient_ci95_N_per_rad2_s2: expected an interval [lo, hi] "
                                          "with 0 < lo <= hi, found [2, 1]");
  const std::string zero = Replace(text, "[9e-8, 1.1e-7]", "[0, 1.1e-7]");
  EXPECT_EQ(LoadError(dir, zero), At(dir, zero, "torque_coefficient_ci95") +
                                      "torque_coefficient_ci95_Nm_per_rad2_s2: expected an interval [lo, hi] "
                                      "with 0 < lo <= hi, found [0, 1.1e-07]");
  const std::string no_y = Replace(text, "  y: [0.0095, 0.0105]\n", "");
  const std::string no_y_error = LoadError(dir, no_y);
  EXPECT_TRUE(StartsWith(no_y_error, At(dir, no_y, "inertia_ci95_kg_m2:") +
                                         "inertia_ci95_kg_m2.y: expected a list of 2 numbers [kg m^2], found no "
                                         "such key"))
      << no_y_error;
  const std::string one_number = Replace(text, "x: [0.009, 0.011]", "x: 0.009");
  const std::string one_error = LoadError(dir, one_number);
  EXPECT_TRUE(StartsWith(one_error, At(dir, one_number, "x: 0.009") + "inertia_ci95_kg_m2.x: expected a list of 2 "
                                                                      "numbers [kg m^2], found"))
      << one_error;

  // Airframe::Validate checks intervals built in code the same way.
  Airframe built = a;
  (*built.inertia_ci95_kg_m2)[1] = Interval{0.0, 0.01};
  try {
    built.Validate();
    ADD_FAILURE() << "Validate() accepted an inertia interval with lo = 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(StartsWith(e.what(), "inertia_ci95_kg_m2.y: expected an interval [lo, hi] with 0 < lo <= hi"))
        << e.what();
  }
  built = a;
  built.thrust_coefficient_ci95_N_per_rad2_s2 = Interval{6e-6, std::numeric_limits<double>::infinity()};
  EXPECT_THROW(built.Validate(), std::invalid_argument);
}

TEST(AirframeFile, SaveRefusesToOverwrite) {
  ScratchDir dir;
  const auto path = WriteFile(dir / "frame.yaml", kValid);
  const AirframeFile file = ReadAirframeFile(path);
  EXPECT_THROW(SaveAirframe(path, file), InputError);
  EXPECT_EQ(test::ReadFile(path), kValid);
  SaveAirframe(path, file, /*overwrite=*/true);
  ExpectSame(file, ReadAirframeFile(path));
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"frame.yaml"});
}

}  // namespace
}  // namespace quadtune::app
