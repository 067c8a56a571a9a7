// `quadtune identify --vehicle` through RunCli on the shared throws of one 5-inch quad: an airframe file the
// loader accepts with the identified intervals and every assumption named, the replay on both logs, --json,
// the normalised form without a mass, and the usage and input errors.
#include <cstdlib>

#include <gtest/gtest.h>

#include "app/cli.hpp"
#include "io/airframe_file.hpp"
#include "io/config_paths.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/test_data.hpp"

namespace quadtune::app {
namespace {

using test::Cli;
using test::ReadFile;
using test::ScratchDir;
using test::WriteFile;

const char* kLog258 = "data/flight-logs/LOG00258_flight.csv";
const char* kLog262 = "data/flight-logs/LOG00262_flight.csv";

bool HaveGnuplot() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

std::vector<std::string> ThrowArgs() {
  return {"identify", "--vehicle", "--log", quadtune::test::SharedPath(kLog258).string(), "--gyro-lowpass-hz", "100",
          "--start", "1.1", "--end", "1.95", "--motor-end", "2.1"};
}

TEST(IdentifyVehicleCli, HelpTeachesWhatTheLogGivesAndTheExample) {
  const auto run = Cli({"identify", "--vehicle", "--help"});
  EXPECT_EQ(run.code, kExitOk);
  for (const char* option : {"--log", "--check", "--mass", "--arm-length", "--rotor-offsets", "--start", "--end",
                             "--thrust-start", "--thrust-end", "--motor-start",
                             "--replay-start", "--horizon", "--gyro-lowpass-hz", "--poles", "--per-rotor-thrust", "--out",
                             "--json", "--force", "--no-plots"}) {
    EXPECT_NE(run.out.find(option), std::string::npos) << option;
  }
  EXPECT_NE(run.out.find("normalised"), std::string::npos);
  EXPECT_NE(run.out.find("airframe_from_identified_intervals"), std::string::npos);
  EXPECT_NE(run.out.find("quadtune identify --vehicle --log ../shared/data/flight-logs/LOG00258_flight.csv"),
            std::string::npos);
}

TEST(IdentifyVehicleCli, TheThrowGivesAnAirframeWithIntervalsAndTheReplayOfBothLogs) {
  QUADTUNE_REQUIRE_SHARED_FILE(quadtune::test::SharedPath(kLog258));
  QUADTUNE_REQUIRE_SHARED_FILE(quadtune::test::SharedPath(kLog262));
  ScratchDir dir;
  std::vector<std::string> args = ThrowArgs();
  args.insert(args.end(), {"--check", quadtune::test::SharedPath(kLog262).string(), "--thrust-end", "8.25", "--mass",
                           "0.42", "--arm-length", "0.11", "--out", (dir / "id").string(), "--json"});
  if (!HaveGnuplot()) args.push_back("--no-plots");
  const auto run = Cli(args);
  ASSERT_EQ(run.code, kExitOk) << run.err;

  const AirframeFile file = ReadAirframeFile(dir / "id" / "airframe.yaml");
  const Airframe& a = file.airframe;
  EXPECT_EQ(a.mass_kg, 0.42);
  ASSERT_TRUE(a.inertia_ci95_kg_m2 && a.thrust_coefficient_ci95_N_per_rad2_s2 && a.torque_coefficient_ci95_Nm_per_rad2_s2);
  ASSERT_TRUE(a.motor.time_constant_ci95_s && a.motor.delay_ci95_s);
  // The motor lag of the flight log's motor pulses: its interval meets the 24-28 ms that the motor-only fit of
  // LOG00258_motors_extract.csv gives (../shared/data/motor-logs/PROVENANCE.md); and a racing quad's inertia,
  // ~1e-3 kg m^2 at 0.42 kg and 0.11 m arms.
  EXPECT_LT(a.motor.time_constant_ci95_s->lo, 0.028);
  EXPECT_GT(a.motor.time_constant_ci95_s->hi, 0.024);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(a.inertia_kg_m2[k], 2e-4) << k;
    EXPECT_LT(a.inertia_kg_m2[k], 5e-3) << k;
  }
  // c_T/m with the hover in its window: in the hover of 3-8 s the thrust balances the weight, and the mean
  // accelerometer z over the mean of the rotors' mean-square speed gives 6.29e-7 m/s^2 per (rad/s)^2 on both
  // logs (9.733 m/s^2 over 1967^2 (rad/s)^2 on LOG00258; 9.773 over 1970^2 on LOG00262).
  EXPECT_NEAR(a.thrust_coefficient_N_per_rad2_s2 / a.mass_kg, 6.29e-7, 0.05 * 6.29e-7);
  // The motors reach the whole log's fastest speed, not only the motor window's.
  EXPECT_GT(a.motor.speed_max_rad_s, 3500.0);
  // QUAD-X in Betaflight's order, positions from the identified effectiveness.
  EXPECT_EQ(file.rotor_names, (std::array<std::string, 4>{"rear-right", "front-right", "rear-left", "front-left"}));
  bool mass_given = false;
  for (const auto& [key, how] : file.sources) mass_given |= key == "mass_kg" && how.find("given") != std::string::npos;
  EXPECT_TRUE(mass_given);

  const std::string report = ReadFile(dir / "id" / "report.txt");
  EXPECT_NE(report.find("LOG00258_flight.csv, rotor speeds as logged"), std::string::npos) << report;
  EXPECT_NE(report.find("LOG00262_flight.csv, rotor speeds as logged"), std::string::npos) << report;
  EXPECT_NE(report.find("rotor speeds from commands via motors"), std::string::npos) << report;
  EXPECT_NE(report.find("each motor alone:"), std::string::npos) << report;  // and jointly, above it
  EXPECT_EQ(ReadFile(dir / "id" / "replay.csv").rfind("replay,time_s,axis,logged_rad_s,predicted_rad_s\n", 0), 0u);
  if (HaveGnuplot()) {
    EXPECT_TRUE(std::filesystem::exists(dir / "id" / "replay_fit.png"));
    EXPECT_TRUE(std::filesystem::exists(dir / "id" / "replay_check.png"));
    EXPECT_TRUE(std::filesystem::exists(dir / "id" / "pulse_01.png"));  // one per motor pulse the motor fit used
  }
  // --json: one object on stdout, with the replays and what was written.
  EXPECT_EQ(run.out.rfind("{\"command\":\"identify --vehicle\"", 0), 0u) << run.out.substr(0, 200);
  EXPECT_NE(run.out.find("\"replays\":[{"), std::string::npos);
  EXPECT_NE(run.out.find("airframe.yaml"), std::string::npos);
  EXPECT_EQ(test::CountLines(run.out), 1);

  // Outputs are never replaced without --force: the second run fails before any work and leaves them.
  const std::string before = ReadFile(dir / "id" / "airframe.yaml");
  const auto again = Cli(args);
  EXPECT_EQ(again.code, kExitBadInput);
  EXPECT_NE(again.err.find("airframe.yaml"), std::string::npos) << again.err;
  EXPECT_EQ(ReadFile(dir / "id" / "airframe.yaml"), before);
}

TEST(IdentifyVehicleCli, WithoutAMassTheAirframeIsNormalisedAndSaysSo) {
  QUADTUNE_REQUIRE_SHARED_FILE(quadtune::test::SharedPath(kLog258));
  ScratchDir dir;
  std::vector<std::string> args = ThrowArgs();
  args.insert(args.end(), {"--out", (dir / "n").string(), "--no-plots"});
  const auto run = Cli(args);
  ASSERT_EQ(run.code, kExitOk) << run.err;
  const AirframeFile file = ReadAirframeFile(dir / "n" / "airframe.yaml");
  EXPECT_EQ(file.airframe.mass_kg, 1.0);
  EXPECT_NE(file.description.find("NORMALISED"), std::string::npos) << file.description;
  int assumed = 0;
  for (const auto& [key, how] : file.sources) assumed += how.find("ASSUMED") != std::string::npos;
  EXPECT_GE(assumed, 2);  // the mass and the arm length
}

// The README's way from a log to firmware: identify LOG00258 -> tune on its airframe with the spread drawn from
// its intervals -> export for PX4 without --clamp -> the tuned gains flown on the model identified from LOG00262.
// (A small budget: this checks that the tools work together, not the tuning.)
TEST(IdentifyVehicleCli, FromTheLogToAPx4ParameterFileAndTheOtherThrowsModel) {
  QUADTUNE_REQUIRE_SHARED_FILE(quadtune::test::SharedPath(kLog258));
  QUADTUNE_REQUIRE_SHARED_FILE(quadtune::test::SharedPath(kLog262));
  ScratchDir dir;
  for (const char* log : {"258", "262"}) {
    std::vector<std::string> args = {"identify", "--vehicle", "--log",
                                     quadtune::test::SharedPath(std::string("data/flight-logs/LOG00") + log + "_flight.csv").string(),
                                     "--gyro-lowpass-hz", "100", "--start", "1.1", "--end", "1.95", "--motor-end", "2.1",
                                     "--thrust-end", "8.25", "--mass", "0.6", "--arm-length", "0.11", "--name",
                                     std::string("quad_") + log, "--out", (dir / (std::string("id-") + log)).string(), "--no-plots"};
    ASSERT_EQ(Cli(args).code, kExitOk) << log;
  }
  const std::string gains = (BundledConfigDir() / "gains" / "cascade_px4_x500.yaml").string();
  WriteFile(dir / "id-258" / "tune.yaml",
            "name: quad_258\nairframe: airframe.yaml\ngains: " + gains +
                "\ntune: [attitude_p.roll, rate_pid.roll.kp, rate_pid.roll.kd]\n"
                "tie: {attitude_p.pitch: attitude_p.roll, rate_pid.pitch.kp: rate_pid.roll.kp, rate_pid.pitch.kd: "
                "rate_pid.roll.kd}\n"
                "bounds: {attitude_p.roll: [1, 12], rate_pid.roll.kp: [10, 80]}\n"
                "scenarios: [{name: step}]\n"
                "spread: {samples: 2, airframe_from_identified_intervals: true, motor_from_identified_intervals: true}\n"
                "optimizer: {threads: 1}\n");
  const auto tune = Cli({"tune", "--problem", (dir / "id-258" / "tune.yaml").string(), "--budget", "12", "--out",
                         (dir / "tune").string(), "--quiet"});
  ASSERT_EQ(tune.code, kExitOk) << tune.err;
  const auto exported = Cli({"export", "--gains", (dir / "tune" / "gains.yaml").string(), "--airframe",
                             (dir / "id-258" / "airframe.yaml").string(), "--format", "px4", "--out",
                             (dir / "quad.params").string()});
  ASSERT_EQ(exported.code, kExitOk) << exported.err;
  EXPECT_NE(ReadFile(dir / "quad.params").find("MC_ROLLRATE_P"), std::string::npos);
  const auto flown = Cli({"simulate", "--airframe", (dir / "id-262" / "airframe.yaml").string(), "--controller",
                          (dir / "tune" / "gains.yaml").string(), "--scenario", "step"});
  EXPECT_EQ(flown.code, kExitOk) << flown.err;
  EXPECT_NE(flown.out.find("status:     completed"), std::string::npos) << flown.out;
}

TEST(IdentifyVehicleCli, UsageAndInputErrorsAreOneLineWithTheirExitCode) {
  ScratchDir dir;
  EXPECT_EQ(Cli({"identify", "--vehicle"}).code, kExitUsage);
  const auto mass = Cli({"identify", "--vehicle", "--log", "x.csv", "--mass", "-1"});
  EXPECT_EQ(mass.code, kExitUsage);
  EXPECT_NE(mass.err.find("--mass: expected a positive number"), std::string::npos) << mass.err;
  EXPECT_EQ(Cli({"identify", "--vehicle", "--log", "x.csv", "--horizon", "0"}).code, kExitUsage);
  // The airframe's name must be one its file can be read back with (io/yaml_reader.hpp IsPlainName).
  for (const char* name : {"my frame", "caf\xC3\xA9", "bad\xFF", ".."}) {
    const auto named = Cli({"identify", "--vehicle", "--log", "x.csv", "--name", name});
    EXPECT_EQ(named.code, kExitUsage) << name;
    EXPECT_NE(named.err.find("--name: expected a name of letters, digits, '.', '_' or '-' in ASCII"), std::string::npos)
        << named.err;
    EXPECT_EQ(test::CountLines(named.err), 1) << named.err;
  }
  const auto absent = Cli({"identify", "--vehicle", "--log", (dir / "absent.csv").string()});
  EXPECT_EQ(absent.code, kExitBadInput);
  EXPECT_NE(absent.err.find("absent.csv"), std::string::npos) << absent.err;
  EXPECT_EQ(test::CountLines(absent.err), 1) << absent.err;
}

TEST(IdentifyVehicleCli, NonFiniteNumbersInOptionsAreUsageErrorsNamingTheOption) {
  for (const char* option : {"--start", "--end", "--thrust-start", "--thrust-end", "--motor-start", "--motor-end",
                             "--replay-start", "--replay-end", "--gyro-lowpass-hz", "--horizon", "--mass", "--arm-length"}) {
    for (const char* value : {"nan", "inf"}) {
      const auto run = Cli({"identify", "--vehicle", "--log", "x.csv", option, value});
      EXPECT_EQ(run.code, kExitUsage) << option << " " << value;
      EXPECT_EQ(run.err, std::string("quadtune identify usage: ") + option + ": expected a finite number, found " + value +
                             " (see quadtune identify --help)\n");
    }
  }
}

}  // namespace
}  // namespace quadtune::app
