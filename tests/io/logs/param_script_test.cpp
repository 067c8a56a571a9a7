// io/logs/param_script: a PX4 airframe file in the shape of ROMFS/.../airframes/4001_quad_x (shebang,
// `# @name` comments, `. ${R}etc/init.d/rc.mc_defaults`, `param set-default CA_ROTOR...`), an SD card
// etc/config.txt that overrides it, and a QGC .params file give the values PX4 would end up with; shell
// lines are skipped and counted; a param line without a name, a value or a number is one FILE:LINE error.
#include "io/logs/param_script.hpp"

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace quadtune::logs {
namespace {

const char* const kQuadXAirframe =
    "#!/bin/sh\n"
    "#\n"
    "# @name Generic Quadcopter\n"
    "#\n"
    "# @type Quadrotor x\n"
    "# @class Copter\n"
    "#\n"
    "# @output Motor1 motor 1\n"
    "# @output Motor2 motor 2\n"
    "# @output Motor3 motor 3\n"
    "# @output Motor4 motor 4\n"
    "#\n"
    "# @maintainer Lorenz Meier <lorenz@px4.io>\n"
    "#\n"
    "# @board bitcraze_crazyflie exclude\n"
    "#\n"
    "\n"
    ". ${R}etc/init.d/rc.mc_defaults\n"
    "\n"
    "set VEHICLE_TYPE mc\n"
    "\n"
    "param set-default CA_AIRFRAME 0\n"
    "param set-default CA_ROTOR_COUNT 4\n"
    "param set-default CA_ROTOR0_PX 0.15\n"
    "param set-default CA_ROTOR0_PY 0.15\n"
    "param set-default CA_ROTOR1_PX -0.15\n"
    "param set-default CA_ROTOR1_PY -0.15\n"
    "param set-default CA_ROTOR2_PX 0.15\n"
    "param set-default CA_ROTOR2_PY -0.15\n"
    "param set-default CA_ROTOR2_KM -0.05\n"
    "param set-default CA_ROTOR3_PX -0.15\n"
    "param set-default CA_ROTOR3_PY 0.15\n"
    "param set-default CA_ROTOR3_KM -0.05\n"
    "\n"
    "param set-default PWM_MAIN_FUNC1 101\n"
    "param set-default PWM_MAIN_FUNC2 102\n"
    "param set-default PWM_MAIN_FUNC3 103\n"
    "param set-default PWM_MAIN_FUNC4 104\n"
    "\n"
    "param set-default MC_ROLLRATE_P 0.14\n"
    "param set-default MC_PITCHRATE_P 0.14\n";

std::vector<Parameter> Read(const std::string& text, std::vector<std::string>* notes = nullptr) {
  std::istringstream in(text);
  return ReadPx4ParamScript(in, "f.sh", notes);
}

const Parameter* Find(const std::vector<Parameter>& parameters, const std::string& name) {
  const auto it = std::find_if(parameters.begin(), parameters.end(),
                               [&](const Parameter& p) { return p.name == name; });
  return it == parameters.end() ? nullptr : &*it;
}

std::string ErrorOf(const std::string& text) {
  try {
    Read(text);
  } catch (const LogFormatError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    return message;
  }
  return "no error";
}

TEST(Px4ParamScript, ReadsQuadXAirframeSetDefaultsAsValuesAndDefaults) {
  std::vector<std::string> notes;
  const std::vector<Parameter> parameters = Read(kQuadXAirframe, &notes);
  ASSERT_EQ(parameters.size(), 18u);
  EXPECT_TRUE(std::is_sorted(parameters.begin(), parameters.end(),
                             [](const Parameter& a, const Parameter& b) { return a.name < b.name; }));
  const Parameter* count = Find(parameters, "CA_ROTOR_COUNT");
  ASSERT_NE(count, nullptr);
  EXPECT_EQ(count->value, 4.0);
  EXPECT_EQ(count->default_value, 4.0);
  EXPECT_TRUE(count->is_integer);
  const Parameter* px = Find(parameters, "CA_ROTOR0_PX");
  ASSERT_NE(px, nullptr);
  EXPECT_EQ(px->value, 0.15);
  EXPECT_EQ(px->default_value, 0.15);
  EXPECT_FALSE(px->is_integer);
  EXPECT_EQ(Find(parameters, "CA_ROTOR3_KM")->value, -0.05);
  EXPECT_EQ(Find(parameters, "PWM_MAIN_FUNC4")->value, 104.0);
  EXPECT_EQ(Find(parameters, "VEHICLE_TYPE"), nullptr);  // a shell variable, not a parameter
  // 16 comment lines (shebang included), 5 blank, the `. ${R}etc/...` and `set VEHICLE_TYPE mc` lines.
  ASSERT_FALSE(notes.empty());
  EXPECT_EQ(notes[0], "f.sh: read 18 param set line(s); skipped 23 other line(s) (16 comment, 5 blank, 2 shell)");
  EXPECT_EQ(notes.size(), 1u);
}

TEST(Px4ParamScript, ConfigTxtParamSetOverridesTheAirframeValueButNotItsDefault) {
  const std::string config =
      std::string(kQuadXAirframe) +
      "# etc/config.txt on the SD card\r\n"
      "param set MC_ROLLRATE_P 0.16\r\n"
      "\tparam set MC_PITCHRATE_P \"0.18\" fail   # tuned\r\n"
      "param set-default -s MC_ROLLRATE_P 0.15\r\n"
      "param set MPC_XY_VEL_MAX 12\r\n";
  std::vector<std::string> notes;
  const std::vector<Parameter> parameters = Read(config, &notes);
  const Parameter* roll = Find(parameters, "MC_ROLLRATE_P");
  ASSERT_NE(roll, nullptr);
  EXPECT_EQ(roll->value, 0.16);          // the param set stays...
  EXPECT_EQ(roll->default_value, 0.15);  // ...a later set-default changes only the default
  EXPECT_EQ(Find(parameters, "MC_PITCHRATE_P")->value, 0.18);
  EXPECT_EQ(Find(parameters, "MC_PITCHRATE_P")->default_value, 0.14);
  const Parameter* velocity = Find(parameters, "MPC_XY_VEL_MAX");
  ASSERT_NE(velocity, nullptr);
  EXPECT_FALSE(velocity->default_value.has_value());
  EXPECT_TRUE(velocity->is_integer);
  ASSERT_EQ(notes.size(), 4u);
  EXPECT_EQ(notes[1], "f.sh:43: MC_ROLLRATE_P set again (was 0.14 from line 40, now 0.16)");
  EXPECT_EQ(notes[2], "f.sh:44: MC_PITCHRATE_P set again (was 0.14 from line 41, now 0.18)");
  EXPECT_EQ(notes[3],
            "f.sh:45: MC_ROLLRATE_P set again (was 0.16 from line 43, now 0.15) (default only: the value of the "
            "param set stays)");
}

TEST(Px4ParamScript, ParamLinesInsideIfBlocksAreReadAndNoted) {
  const std::string script =
      "if [ $AUTOCNF = yes ]\n"
      "then\n"
      "\tparam set-default MPC_Z_VEL_MAX_UP 3\n"
      "\tif param compare SYS_HAS_BARO 0\n"
      "\tthen\n"
      "\t\tparam set-default EKF2_BARO_CTRL 0\n"
      "\tfi\n"
      "fi\n"
      "param set-default MPC_Z_VEL_MAX_DN 1.5\n";
  std::vector<std::string> notes;
  const std::vector<Parameter> parameters = Read(script, &notes);
  EXPECT_EQ(parameters.size(), 3u);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[1], "f.sh:3: 2 param line(s) inside if ... fi applied as if their condition held");
}

TEST(Px4ParamScript, ReadsQgcParamsWithIntegerTypesFromMavParamType) {
  const std::string params =
      "# Onboard parameters for Vehicle 1\n"
      "#\n"
      "# Stack: PX4 Pro\n"
      "# Vehicle: Multi-Rotor\n"
      "# Version: 1.14.0 \n"
      "#\n"
      "# Vehicle-Id Component-Id Name Value Type\n"
      "1\t1\tCA_ROTOR_COUNT\t4\t6\n"
      "1\t1\tMC_ROLLRATE_P\t0.15000000596046448\t9\n"
      "1\t1\tMPC_THR_HOVER\t0.5\t9\n"
      "1\t1\tSYS_AUTOSTART\t4001\t6\n"
      "1\t100\tCAM_TRIG_MODE\t0\t6\n";
  std::vector<std::string> notes;
  const std::vector<Parameter> parameters = Read(params, &notes);
  ASSERT_EQ(parameters.size(), 5u);
  EXPECT_TRUE(Find(parameters, "CA_ROTOR_COUNT")->is_integer);
  EXPECT_FALSE(Find(parameters, "MPC_THR_HOVER")->is_integer);
  EXPECT_EQ(Find(parameters, "MC_ROLLRATE_P")->value, 0.15000000596046448);
  EXPECT_EQ(Find(parameters, "SYS_AUTOSTART")->value, 4001.0);
  EXPECT_FALSE(Find(parameters, "SYS_AUTOSTART")->default_value.has_value());
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[0], "f.sh: read 0 param set line(s) and 5 .params line(s); skipped 7 other line(s) (7 comment, 0 blank, 0 shell)");
  EXPECT_EQ(notes[1], "f.sh: .params lines of 2 components; a later line for the same name wins");
}

TEST(Px4ParamScript, RecognisesAirframesConfigTxtAndParamsButNotLogs) {
  EXPECT_TRUE(LooksLikePx4ParamScript(kQuadXAirframe));
  EXPECT_TRUE(LooksLikePx4ParamScript("#!/bin/sh\n#\n# @name Generic Quadcopter\n"));  // marks only, no param yet
  EXPECT_TRUE(LooksLikePx4ParamScript("param set MC_ROLLRATE_P 0.16\n"));
  EXPECT_TRUE(LooksLikePx4ParamScript("# Onboard parameters for Vehicle 1\n#\n"));
  EXPECT_TRUE(LooksLikePx4ParamScript("1\t1\tCA_ROTOR_COUNT\t4\t6\n"));
  EXPECT_FALSE(LooksLikePx4ParamScript("loopIteration, time (us), motor[0]\n0, 100, 48\n"));
  EXPECT_FALSE(LooksLikePx4ParamScript(std::string_view("ULog\x01\x12\x35\x01\x00\x00", 10)));
  EXPECT_FALSE(LooksLikePx4ParamScript("#!/bin/sh\necho hello\n"));
  EXPECT_FALSE(LooksLikePx4ParamScript(""));
}

TEST(Px4ParamScript, ParamSetWithoutNameOrValueIsOneLineNamingTheLine) {
  EXPECT_EQ(ErrorOf("#!/bin/sh\n\nparam set\n"), "f.sh:3: expected a parameter name after param set, found the end of the line");
  EXPECT_EQ(ErrorOf("param set-default MC_ROLLRATE_P\n"),
            "f.sh:1: expected a value after param set-default MC_ROLLRATE_P, found the end of the line");
  EXPECT_EQ(ErrorOf("param set MC_ROLLRATE_P # no value\n"),
            "f.sh:1: expected a value after param set MC_ROLLRATE_P, found the end of the line");
  EXPECT_EQ(ErrorOf("param set MC-ROLL 1\n"), "f.sh:1: expected a parameter name after param set, found \"MC-ROLL\"");
}

TEST(Px4ParamScript, NonNumberValueIsOneLineNamingTheLine) {
  EXPECT_EQ(ErrorOf("param set-default MPC_XY_P abc\n"),
            "f.sh:1: expected a number as the value of MPC_XY_P, found \"abc\"");
  EXPECT_EQ(ErrorOf("set ID 3\nparam set MAV_SYS_ID $ID\n"),
            "f.sh:2: expected a number as the value of MAV_SYS_ID, found \"$ID\"");
  EXPECT_EQ(ErrorOf("param set MPC_XY_P 0.5 extra\n"),
            "f.sh:1: expected the end of the line or `fail` after param set MPC_XY_P 0.5, found \"extra\"");
  EXPECT_EQ(ErrorOf("1\t1\tMPC_XY_P\tx\t9\n"), "f.sh:1: expected a number as the value of MPC_XY_P, found \"x\"");
  EXPECT_EQ(ErrorOf("1\t1\tMPC_XY_P\t0.5\t11\n"), "f.sh:1: expected a MAV_PARAM_TYPE 1..10 for MPC_XY_P, found \"11\"");
}

TEST(Px4ParamScript, RefusesAFileLargerThanTheCap) {
  const std::string big(17u << 20, '\n');
  EXPECT_EQ(ErrorOf(big).rfind("f.sh:", 0), 0u);
  EXPECT_NE(ErrorOf(big).find("expected a parameter file of at most 16777216 bytes"), std::string::npos);
}

}  // namespace
}  // namespace quadtune::logs
