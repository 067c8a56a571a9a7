// Gains YAML: bad inputs give one located line; every bundled gains file round-trips exactly and the
// paper_table1 files are the C++ defaults.
#include "io/gains_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "io/airframe_file.hpp"
#include "io/input_error.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/test_data.hpp"

namespace quadtune::app {
namespace {

using test::LineContaining;
using test::Replace;
using test::ScratchDir;
using test::WriteFile;

std::filesystem::path Bundled(const std::string& name) {
  return quadtune::test::SourceDir() / "configs/gains" / name;
}

// Every field as (key, value), plus the thrust form and the HSIC preset: the whole struct, for exact comparison.
std::vector<std::pair<std::string, double>> Fields(const ControllerParams& params) {
  std::vector<std::pair<std::string, double>> fields;
  std::visit(
      [&](const auto& p) {
        using P = std::decay_t<decltype(p)>;
        P::VisitFields(p, [&](const std::string& key, const double& value, const FieldInfo&) {
          fields.emplace_back(key, value);
        });
        if constexpr (!std::is_same_v<P, PidControllerParams>) {
          fields.emplace_back("velocity_pid.thrust_form", static_cast<double>(p.velocity.thrust_form));
        }
        if constexpr (std::is_same_v<P, DclipidParams>) {
          fields.emplace_back("hsic.preset", static_cast<double>(p.preset));
        }
      },
      params);
  return fields;
}

void ExpectSameParams(const ControllerParams& a, const ControllerParams& b) {
  ASSERT_EQ(FamilyName(a), FamilyName(b));
  const auto fa = Fields(a), fb = Fields(b);
  ASSERT_EQ(fa.size(), fb.size());
  for (std::size_t i = 0; i < fa.size(); ++i) {
    EXPECT_EQ(fa[i].first, fb[i].first);
    EXPECT_EQ(fa[i].second, fb[i].second) << fa[i].first;  // bit-exact
  }
}

std::string GainsError(const ScratchDir& dir, const std::string& text, std::string_view family = "any") {
  const auto path = WriteFile(dir / "gains.yaml", text);
  try {
    (void)LoadGains(path, family);
  } catch (const InputError& e) {
    EXPECT_ONE_LINE(std::string(e.what()));
    return e.what();
  }
  ADD_FAILURE() << "loaded without error";
  return "";
}

std::string At(const ScratchDir& dir, const std::string& text, const std::string& needle) {
  return (dir / "gains.yaml").string() + ":" + std::to_string(LineContaining(text, needle)) + ": ";
}

std::string CascadeText() { return GainsYaml(GainsFile{.params = CascadeParams{}, .airframe = "", .description = ""}); }

TEST(GainsFile, PaperTable1FilesAreTheCppDefaults) {
  for (const std::string family : {"pid", "cascade", "dclipid"}) {
    SCOPED_TRACE(family);
    const GainsFile file = ReadGainsFile(Bundled(family + "_paper_table1.yaml"), family);
    EXPECT_EQ(file.airframe, "paper_table1");
    ExpectSameParams(file.params, DefaultParams(family));
  }
}

TEST(GainsFile, EveryBundledGainsFileRoundTrips) {
  ScratchDir dir;
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(quadtune::test::SourceDir() / "configs/gains")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const GainsFile loaded = ReadGainsFile(entry.path(), "any");
    const auto copy = dir / entry.path().filename().string();
    SaveGains(copy, loaded);
    const GainsFile again = ReadGainsFile(copy, "any");
    ExpectSameParams(loaded.params, again.params);
    EXPECT_EQ(loaded.airframe, again.airframe);
    EXPECT_EQ(loaded.description, again.description);
    ++count;
  }
  EXPECT_GE(count, 12);  // three families for each of the four bundled airframes
}

TEST(GainsFile, EveryBundledAirframeHasAllThreeFamilies) {
  for (const auto& entry :
       std::filesystem::directory_iterator(quadtune::test::SourceDir() / "configs/airframes")) {
    if (entry.path().extension() != ".yaml") continue;
    const AirframeFile airframe = ReadAirframeFile(entry.path());
    for (const std::string family : {"pid", "cascade", "dclipid"}) {
      const auto path = Bundled(family + "_" + airframe.airframe.name + ".yaml");
      SCOPED_TRACE(path.string());
      ASSERT_TRUE(std::filesystem::exists(path));
      const GainsFile gains = ReadGainsFile(path, family, &airframe.airframe);
      EXPECT_EQ(gains.airframe, airframe.airframe.name);
      EXPECT_FALSE(gains.description.empty());
    }
  }
}

TEST(GainsFile, DegreesAreWrittenAsTheDefaultsWereTyped) {
  const std::string text = CascadeText();
  EXPECT_NE(text.find("tilt_limit_deg: 35  # deg"), std::string::npos) << text;
  EXPECT_NE(text.find("velocity_pid:\n  x:\n    kp: 2"), std::string::npos) << text;
  EXPECT_EQ(FromFileUnits(35.0, "velocity_pid.tilt_limit_deg", FieldInfo{.file_scale = 180.0 / M_PI}),
            35.0 * M_PI / 180.0);
}

TEST(GainsFile, PresetRoundTrips) {
  ScratchDir dir;
  DclipidParams p;
  p.preset = HsicPreset::kPaperLiteral;
  p.velocity.tilt_limit_rad = 0.4;  // not a whole number of degrees
  SaveGains(dir / "d.yaml", p);
  ExpectSameParams(LoadGains(dir / "d.yaml", "dclipid"), p);
}

// velocity_pid.thrust_form: optional (paper_eq20 when absent, so older files keep their meaning),
// written only when it is another form, and any other text refused with the file and line.
TEST(GainsFile, ThrustFormIsOptionalAndRoundTrips) {
  ScratchDir dir;
  const std::string text = CascadeText();
  EXPECT_EQ(text.find("thrust_form"), std::string::npos) << text;
  CascadeParams px4;
  px4.velocity.thrust_form = ThrustForm::kPx4;
  const std::string written = GainsYaml(GainsFile{.params = px4, .airframe = "", .description = ""});
  EXPECT_NE(written.find("  tilt_limit_deg: 35  # deg\n  thrust_form: px4  #"), std::string::npos) << written;
  SaveGains(dir / "c.yaml", px4);
  ExpectSameParams(LoadGains(dir / "c.yaml", "cascade"), px4);
  DclipidParams ardupilot;
  ardupilot.velocity.thrust_form = ThrustForm::kArduPilot;
  SaveGains(dir / "d.yaml", ardupilot);
  ExpectSameParams(LoadGains(dir / "d.yaml", "dclipid"), ardupilot);
  const std::string bad = Replace(written, "thrust_form: px4", "thrust_form: betaflight");
  EXPECT_EQ(GainsError(dir, bad),
            At(dir, bad, "thrust_form:") + "velocity_pid.thrust_form: expected paper_eq20, px4 or ardupilot, found 'betaflight'");
}

TEST(GainsFile, WrongController) {
  ScratchDir dir;
  const std::string text = CascadeText();
  EXPECT_EQ(GainsError(dir, text, "dclipid"),
            At(dir, text, "controller:") + "controller: expected a gains file for dclipid, found one for cascade");
  EXPECT_EQ(GainsError(dir, Replace(text, "controller: cascade", "controller: lqr")),
            At(dir, text, "controller:") + "controller: expected pid, cascade or dclipid, found 'lqr'");
}

TEST(GainsFile, AirframeNameIsPlainAscii) {
  ScratchDir dir;
  // The name of the airframe the gains were made for goes into notes and firmware file headers.
  const std::string text =
      Replace(CascadeText(), "controller: cascade\n", "controller: cascade\nairframe: caf\xC3\xA9\n");
  EXPECT_EQ(GainsError(dir, text),
            At(dir, text, "airframe:") + "airframe: expected a name of letters, digits, '.', '_' or '-' in ASCII (the "
                                         "name of the airframe the gains were made for), found 'caf\xC3\xA9'");
  EXPECT_NE(GainsError(dir, Replace(text, "caf\xC3\xA9", "\"\"")).find("airframe: expected a name of letters"),
            std::string::npos);
  const GainsFile named =
      ReadGainsFile(WriteFile(dir / "named.yaml", Replace(text, "caf\xC3\xA9", "x500_v2")), "cascade");
  EXPECT_EQ(named.airframe, "x500_v2");
}

TEST(GainsFile, MissingFile) {
  ScratchDir dir;
  try {
    (void)LoadGains(dir / "none.yaml", "cascade");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "none.yaml").string() + ": expected an existing gains file, found no such file");
  }
}

TEST(GainsFile, SyntaxError) {
  ScratchDir dir;
  const std::string error = GainsError(dir, Replace(CascadeText(), "position_p:", "position_p: [\n"));
  EXPECT_NE(error.find("expected valid YAML, found a syntax error"), std::string::npos) << error;
}

TEST(GainsFile, MissingKey) {
  ScratchDir dir;
  const std::string text = Replace(CascadeText(), "  x:\n    kp: 2  # 1/s\n", "  x:\n");
  const std::string error = GainsError(dir, text);
  EXPECT_NE(error.find(": velocity_pid.x.kp: expected a number [1/s], found no such key"), std::string::npos) << error;
  const std::string dclipid = Replace(GainsYaml(GainsFile{.params = DclipidParams{}, .airframe = "", .description = ""}),
                                      "  preset: canonical", "");
  EXPECT_NE(GainsError(dir, dclipid).find("hsic.preset: expected canonical or paper_literal, found no such key"),
            std::string::npos);
}

TEST(GainsFile, UnknownKey) {
  ScratchDir dir;
  const std::string text = Replace(CascadeText(), "position_p:\n", "position_p:\n  w: 3\n");
  const std::string error = GainsError(dir, text);
  EXPECT_EQ(error.rfind(At(dir, text, "  w: 3") + "position_p.w: expected one of x, y, z, found an unknown key", 0), 0u)
      << error;
}

TEST(GainsFile, WrongType) {
  ScratchDir dir;
  const std::string text = Replace(CascadeText(), "attitude_p:\n  roll: 6", "attitude_p:\n  roll: six");
  EXPECT_EQ(GainsError(dir, text), At(dir, text, "roll: six") + "attitude_p.roll: expected a number [1/s], found 'six'");
}

TEST(GainsFile, OutOfRangeValueIsLocated) {
  ScratchDir dir;
  const std::string text = Replace(CascadeText(), "attitude_p:\n  roll: 6", "attitude_p:\n  roll: -6");
  EXPECT_EQ(GainsError(dir, text), At(dir, text, "roll: -6") + "attitude_p.roll: expected a value in [0, inf] 1/s, found -6");
  const std::string tilt = Replace(CascadeText(), "tilt_limit_deg: 35", "tilt_limit_deg: 95");
  EXPECT_NE(GainsError(dir, tilt).find(At(dir, tilt, "tilt_limit_deg") + "velocity_pid.tilt_limit_deg: expected a value in [0"),
            std::string::npos);
}

TEST(GainsFile, LoopRatesMustDivide) {
  ScratchDir dir;
  const std::string text = Replace(CascadeText(), "  attitude: 1000", "  attitude: 300");
  const std::string error = GainsError(dir, text);
  EXPECT_TRUE(error.find(": loop_rates_hz.position: expected") != std::string::npos ||
              error.find(": loop_rates_hz.attitude: expected") != std::string::npos)
      << error;
  EXPECT_EQ(error.find((dir / "gains.yaml").string() + ":"), 0u) << error;
  const std::string rate = Replace(Replace(Replace(CascadeText(), "  rate: 1000", "  rate: 300"), "  attitude: 1000",
                                           "  attitude: 300"),
                                   "  position: 1000", "  position: 100");
  EXPECT_NE(GainsError(dir, rate).find("loop_rates_hz.rate: expected 1000"), std::string::npos);
}

}  // namespace
}  // namespace quadtune::app

namespace quadtune {
namespace {

TEST(GainsFile, AFifoIsRefusedWithoutWaitingForAWriter) {
  // A FIFO given as a YAML file blocked the read until someone wrote to it (quadtune analyze --gains FIFO hung).
  app::test::ScratchDir dir;
  const auto fifo = dir / "gains.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    (void)ReadGainsFile(fifo, "any");
    ADD_FAILURE() << "a FIFO was read as a gains file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("found a FIFO"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(fifo.string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace quadtune
