// quadtune compare end to end (in-process, --quick): the tables with the paper's numbers, the plots and
// CSVs in --out, --json as one object, bad input as one line, no overwriting without --force, and
// --tune writing three loadable gains files.
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/airframe_file.hpp"
#include "io/gains_file.hpp"
#include "study/paper_numbers.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/test_data.hpp"

namespace quadtune::app::test {
namespace {

// One quick comparison, read by every check below (ctest runs each TEST in its own process, so the checks
// share one TEST rather than a fixture that would fly the comparison once per test).
struct QuickRun {
  std::filesystem::path dir;
  CliRun run;
};

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.push_back(field);
      field.clear();
    } else {
      field += c;
    }
  }
  fields.push_back(field);
  return fields;
}

// rows[metric + "/" + axis][column] = cell
std::map<std::string, std::map<std::string, std::string>> ReadTable(const std::filesystem::path& path) {
  std::istringstream in(ReadFile(path));
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = SplitCsvLine(line);
  std::map<std::string, std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = SplitCsvLine(line);
    EXPECT_EQ(f.size(), header.size()) << line;
    auto& row = rows[f[0] + "/" + f[1]];
    for (std::size_t i = 0; i < f.size() && i < header.size(); ++i) row[header[i]] = f[i];
  }
  return rows;
}

// The keys of the top-level JSON object, and whether the text is exactly one object.
std::set<std::string> TopLevelKeys(const std::string& json, bool& one_object) {
  std::set<std::string> keys;
  int depth = 0;
  bool in_string = false, closed = false;
  std::string current;
  one_object = !json.empty() && json.front() == '{';
  for (std::size_t i = 0; i < json.size(); ++i) {
    const char c = json[i];
    if (in_string) {
      if (c == '\\') {
        current += json[++i];
      } else if (c == '"') {
        in_string = false;
        if (depth == 1 && i + 1 < json.size() && json[i + 1] == ':') keys.insert(current);
      } else {
        current += c;
      }
      continue;
    }
    if (closed && c != '\n') one_object = false;
    if (c == '"') {
      in_string = true;
      current.clear();
    } else if (c == '{' || c == '[') {
      ++depth;
    } else if (c == '}' || c == ']') {
      if (--depth == 0) closed = true;
    }
  }
  one_object = one_object && closed && depth == 0;
  return keys;
}

void CheckSucceedsAndSaysItIsQuick(const QuickRun& q) {
  ASSERT_EQ(q.run.code, kExitOk) << q.run.err;
  EXPECT_NE(q.run.err.find("QUICK RUN"), std::string::npos);
  EXPECT_NE(q.run.err.find("calibrated factor"), std::string::npos);
  EXPECT_NE(q.run.err.find("only the ranking and the ratios"), std::string::npos);
  EXPECT_NE(q.run.err.find("DCLIPID sim | DCLIPID paper | cascade sim | cascade paper | PID sim | PID paper"),
            std::string::npos)
      << q.run.err;
}

void CheckWritesPlotsAndCsvs(const QuickRun& q) {
  ASSERT_EQ(q.run.code, kExitOk) << q.run.err;
  for (const char* stem : {"step_responses", "sine_tracking", "wind_hover_error", "waypoint_distance"}) {
    const std::string png = ReadFile(q.dir / (std::string(stem) + ".png"));
    ASSERT_GT(png.size(), 1000u) << stem;
    EXPECT_EQ(png.substr(1, 3), "PNG") << stem;
    const std::string svg = ReadFile(q.dir / (std::string(stem) + ".svg"));
    EXPECT_NE(svg.find("<svg"), std::string::npos) << stem;
    EXPECT_NE(svg.find("time t [s]"), std::string::npos) << stem << ": the time axis is labelled with its unit";
  }
  EXPECT_NE(ReadFile(q.dir / "step_responses.svg").find("setpoint"), std::string::npos);
  EXPECT_NE(ReadFile(q.dir / "wind_hover_error.svg").find("level 2: 2.5 m/s"), std::string::npos);
  for (const char* table : {"fig8_step", "fig8_sine", "table4_wind_hover", "fig11_waypoint"}) {
    const std::string csv = ReadFile(q.dir / (std::string(table) + ".csv"));
    EXPECT_TRUE(csv.starts_with(
        "metric,axis,unit,dclipid_sim,dclipid_paper,cascade_sim,cascade_paper,pid_sim,pid_paper,best\n"))
        << table << ": " << csv.substr(0, 120);
  }
  EXPECT_TRUE(ReadFile(q.dir / "loop_margins.csv").starts_with("metric,axis,unit,dclipid_sim,cascade_sim,pid_sim,best\n"));
  // The sweeps behind the margins table: every loop of every controller, and a Bode and Nyquist figure per loop
  // with the three controllers in it.
  const std::string response = ReadFile(q.dir / "frequency_response.csv");
  EXPECT_TRUE(response.starts_with("controller,loop,frequency_rad_s,")) << response.substr(0, 80);
  for (const char* row : {"\ndclipid,rate_roll,", "\ncascade,position_z,", "\npid,rate_yaw,"}) {
    EXPECT_NE(response.find(row), std::string::npos) << row;
  }
  for (const char* loop : {"rate_roll", "rate_pitch", "rate_yaw", "position_x", "position_y", "position_z"}) {
    const std::string bode = ReadFile(q.dir / ("bode_" + std::string(loop) + ".svg"));
    for (const char* family : {"DCLIPID", "cascade", "PID"}) EXPECT_NE(bode.find(family), std::string::npos) << loop;
    EXPECT_NE(bode.find("PM "), std::string::npos) << loop;
    EXPECT_NE(ReadFile(q.dir / ("nyquist_" + std::string(loop) + ".svg")).find("1/Ms"), std::string::npos) << loop;
  }
  for (const char* name : {"claims.csv", "wind_calibration.csv", "report.txt", "compare.json"}) {
    EXPECT_GT(ReadFile(q.dir / name).size(), 50u) << name;
  }
  for (const auto& e : std::filesystem::directory_iterator(q.dir)) {
    EXPECT_NE(e.path().filename().string().front(), '.') << "temporary file left: " << e.path();
  }
}

void CheckTablesCarryThePaperNumbersExactly(const QuickRun& q) {
  ASSERT_EQ(q.run.code, kExitOk) << q.run.err;
  const std::map<std::string, std::string> files = {
      {"step", "fig8_step.csv"}, {"sine", "fig8_sine.csv"}, {"hover", "table4_wind_hover.csv"},
      {"waypoint", "fig11_waypoint.csv"}};
  std::map<std::string, std::map<std::string, std::map<std::string, std::string>>> tables;
  for (const auto& [experiment, file] : files) tables[experiment] = ReadTable(q.dir / file);
  for (const PaperNumber& n : PaperNumbers()) {
    const auto& table = tables[std::string(n.experiment)];
    const auto row = table.find(std::string(n.metric) + "/" + std::string(n.axis));
    ASSERT_NE(row, table.end()) << n.experiment << " " << n.metric << " " << n.axis;
    const std::string cell = row->second.at(std::string(n.family) + "_paper");
    if (n.diverged) {
      EXPECT_EQ(cell, "diverged*") << n.metric << " " << n.family;
    } else {
      EXPECT_EQ(cell, n.text) << n.metric << " " << n.axis << " " << n.family;
    }
  }
  // The printed table too.
  for (const char* figure : {"0.75", "0.95", "1.5", "0.30", "0.12", "0.26", "15.5", "22.3", "0.6-1"}) {
    EXPECT_NE(q.run.err.find(figure), std::string::npos) << figure;
  }
}

void CheckCalibrationMeetsTheCascadeLevel1Error(const QuickRun& q) {
  ASSERT_EQ(q.run.code, kExitOk) << q.run.err;
  const auto table = ReadTable(q.dir / "table4_wind_hover.csv");
  EXPECT_NEAR(std::stod(table.at("max_error_level1_m/x").at("cascade_sim")), 0.12, 0.12 * 0.005);
}

void CheckJsonIsOneObjectWithEveryPart(const QuickRun& q) {
  ASSERT_EQ(q.run.code, kExitOk) << q.run.err;
  bool one_object = false;
  const std::set<std::string> keys = TopLevelKeys(q.run.out, one_object);
  EXPECT_TRUE(one_object) << q.run.out.substr(0, 200);
  EXPECT_EQ(CountLines(q.run.out), 1);
  for (const char* key : {"command", "quick", "problem", "airframe", "controllers", "wind_calibration", "results",
                          "tables", "wins", "claims", "paper", "outputs"}) {
    EXPECT_EQ(keys.count(key), 1u) << key;
  }
  EXPECT_EQ(keys.count("tuning"), 0u);
  EXPECT_NE(q.run.out.find("\"command\":\"compare\""), std::string::npos);
  EXPECT_NE(q.run.out.find("\"quick\":true"), std::string::npos);
  for (const char* part : {"\"rate_roll\"", "\"position_z\"", "\"gain_margin_db\"", "\"levels\"",
                           "\"band_after_arrival_m\"", "\"drag_scale\"", "\"source\":\"Table 4 (Sec. 6.3)\""}) {
    EXPECT_NE(q.run.out.find(part), std::string::npos) << part;
  }
  EXPECT_EQ(ReadFile(q.dir / "compare.json"), q.run.out);
}

TEST(CompareCli, QuickRunWritesEverything) {
  ScratchDir scratch;
  QuickRun q{scratch / "out", {}};
  q.run = Cli({"compare", "--quick", "--json", "--out", q.dir.string()});
  ASSERT_EQ(q.run.code, kExitOk) << q.run.err;
  {
    SCOPED_TRACE("text");
    CheckSucceedsAndSaysItIsQuick(q);
  }
  {
    SCOPED_TRACE("plots and CSVs");
    CheckWritesPlotsAndCsvs(q);
  }
  {
    SCOPED_TRACE("paper numbers in the tables");
    CheckTablesCarryThePaperNumbersExactly(q);
  }
  {
    SCOPED_TRACE("calibration");
    CheckCalibrationMeetsTheCascadeLevel1Error(q);
  }
  {
    SCOPED_TRACE("json");
    CheckJsonIsOneObjectWithEveryPart(q);
  }
}

TEST(CompareCli, BadProblemIsOneLine) {
  ScratchDir dir;
  auto missing = Cli({"compare", "--problem", (dir / "none.yaml").string(), "--out", (dir / "out").string()});
  EXPECT_EQ(missing.code, kExitBadInput);
  EXPECT_EQ(CountLines(missing.err), 1) << missing.err;
  EXPECT_NE(missing.err.find("none.yaml"), std::string::npos) << missing.err;
  const std::filesystem::path bad = WriteFile(dir / "bad.yaml",
                                              "name: bad\n"
                                              "airframe: " + (quadtune::test::SourceDir() / "configs/airframes/paper_table1.yaml").string() +
                                                  "\ngains: " + (quadtune::test::SourceDir() / "configs/gains/cascade_paper_table1.yaml").string() +
                                                  "\nscenarios:\n  - {name: hover}\n");
  auto wrong = Cli({"compare", "--problem", bad.string(), "--out", (dir / "out").string()});
  EXPECT_EQ(wrong.code, kExitBadInput);
  EXPECT_EQ(CountLines(wrong.err), 1) << wrong.err;
  EXPECT_NE(wrong.err.find("bad.yaml:"), std::string::npos) << wrong.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(CompareCli, RefusesANonEmptyOutFolderWithoutForce) {
  ScratchDir dir;
  WriteFile(dir / "keep.txt", "mine\n");
  auto run = Cli({"compare", "--quick", "--out", dir.path().string()});
  EXPECT_EQ(run.code, kExitBadInput);
  EXPECT_EQ(CountLines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find("--force"), std::string::npos) << run.err;
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"keep.txt"});
  EXPECT_EQ(ReadFile(dir / "keep.txt"), "mine\n");
}

TEST(CompareCli, UsageErrors) {
  EXPECT_EQ(Cli({"compare", "--budget", "10"}).code, kExitUsage);  // --budget needs --tune
  EXPECT_EQ(Cli({"compare", "--position-noise", "-1"}).code, kExitUsage);
  EXPECT_EQ(Cli({"compare", "--all-parameters"}).code, kExitUsage);  // needs --tune
  EXPECT_EQ(Cli({"compare", "--bogus"}).code, kExitUsage);
  const auto help = Cli({"compare", "--help"});
  EXPECT_EQ(help.code, kExitOk);
  for (const char* option : {"--problem", "--tune", "--all-parameters", "--budget", "--out", "--json", "--force", "--quick"}) {
    EXPECT_NE(help.out.find(option), std::string::npos) << option;
  }
}

TEST(CompareCli, TuneQuickWritesThreeGainsFilesThatLoad) {
  ScratchDir dir;
  const std::filesystem::path out = dir / "tuned";
  auto run = Cli({"compare", "--tune", "--quick", "--budget", "6", "--out", out.string()});
  ASSERT_EQ(run.code, kExitOk) << run.err;
  EXPECT_NE(run.out.find("DCLIPID tuned | DCLIPID bundled | DCLIPID paper"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("the problem's tune list (12 parameters)"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("tied by the problem's symmetry"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("The paper's claims against the tuned gains"), std::string::npos);
  const Airframe airframe = LoadAirframe(quadtune::test::SourceDir() / "configs/airframes/paper_table1.yaml");
  for (const char* family : {"pid", "cascade", "dclipid"}) {
    const std::filesystem::path gains = out / (std::string(family) + "_tuned.yaml");
    ASSERT_TRUE(std::filesystem::exists(gains)) << gains;
    EXPECT_NO_THROW(LoadGains(gains, family, &airframe)) << gains;
  }
  const std::string tuning = ReadFile(out / "tuning.csv");
  EXPECT_EQ(CountLines(tuning), 4) << tuning;
  EXPECT_TRUE(std::filesystem::exists(out / "step_responses_tuned.png"));
  const std::string csv = ReadFile(out / "fig8_step.csv");
  EXPECT_TRUE(csv.starts_with("metric,axis,unit,dclipid_tuned,dclipid_bundled,dclipid_paper,")) << csv.substr(0, 100);
}

}  // namespace
}  // namespace quadtune::app::test
