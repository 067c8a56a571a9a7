// The paper's reported numbers as data (study/paper_numbers): exactly the table of docs/experiments.md §4.3, checked
// against a list written out here and, when the shared design folder is present, against the document
// itself (every number of its table, no more, no less).
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "study/paper_numbers.hpp"
#include "tests/test_data.hpp"

namespace quadtune::app {
namespace {

struct Expected {
  const char* experiment;
  const char* metric;
  const char* axis;
  const char* family;
  double low, high;  // NaN, NaN: reported as diverged
};

const double kDiverged = NAN;

// docs/experiments.md §4.3, row by row.
const std::vector<Expected> kTable = {
    {"step", "rise_time_s", "x", "dclipid", 0.75, 0.75}, {"step", "rise_time_s", "x", "cascade", 0.95, 0.95},
    {"step", "rise_time_s", "y", "dclipid", 0.70, 0.70}, {"step", "rise_time_s", "y", "cascade", 1.5, 1.5},
    {"step", "rise_time_s", "z", "dclipid", 0.8, 0.8},   {"step", "rise_time_s", "z", "cascade", 1.3, 1.3},
    {"step", "overshoot_percent", "x", "dclipid", 20, 20}, {"step", "overshoot_percent", "x", "cascade", 23, 23},
    {"step", "overshoot_percent", "y", "dclipid", 20, 20}, {"step", "overshoot_percent", "y", "cascade", 5, 5},
    {"step", "overshoot_percent", "z", "dclipid", 20, 20}, {"step", "overshoot_percent", "z", "cascade", 18, 18},
    {"step", "oscillation_count", "x", "dclipid", 1, 1},   {"step", "oscillation_count", "x", "cascade", 3, 3},
    {"step", "oscillation_count", "y", "dclipid", 1, 1},   {"step", "oscillation_count", "y", "cascade", 1, 1},
    {"step", "oscillation_count", "z", "dclipid", 1, 1},   {"step", "oscillation_count", "z", "cascade", 1, 1},
    {"sine", "delay_s", "x", "dclipid", 0.30, 0.30},       {"sine", "delay_s", "x", "cascade", 1.0, 1.0},
    {"sine", "delay_s", "y", "dclipid", 0.10, 0.10},       {"sine", "delay_s", "y", "cascade", 1.2, 1.2},
    {"sine", "delay_s", "z", "dclipid", 0.30, 0.30},       {"sine", "delay_s", "z", "cascade", 1.3, 1.3},
    {"sine", "max_error_m", "x", "dclipid", 0.08, 0.08},   {"sine", "max_error_m", "x", "cascade", 0.10, 0.10},
    {"sine", "max_error_m", "y", "dclipid", 0.03, 0.03},   {"sine", "max_error_m", "y", "cascade", 0.1, 0.1},
    {"sine", "max_error_m", "z", "dclipid", 0.04, 0.04},   {"sine", "max_error_m", "z", "cascade", 0.12, 0.12},
    {"waypoint", "arrival_time_s", "", "dclipid", 15.5, 15.5},
    {"waypoint", "arrival_time_s", "", "cascade", 22.3, 22.3},
    {"waypoint", "arrival_time_s", "", "pid", 39, 39},
    {"waypoint", "error_band_m", "", "dclipid", 0.1, 0.3},
    {"waypoint", "error_band_m", "", "cascade", 0.2, 0.4},
    {"waypoint", "error_band_m", "", "pid", 0.6, 1.0},
    {"waypoint", "error_reduction_m", "x", "dclipid", 0.22, 0.22},
    {"waypoint", "error_reduction_m", "y", "dclipid", 0.21, 0.21},
    {"waypoint", "error_reduction_m", "z", "dclipid", 0.31, 0.31},
    {"hover", "max_error_level1_m", "x", "dclipid", 0.05, 0.05}, {"hover", "max_error_level1_m", "y", "dclipid", 0.08, 0.08},
    {"hover", "max_error_level1_m", "z", "dclipid", 0.08, 0.08}, {"hover", "max_error_level1_m", "x", "cascade", 0.12, 0.12},
    {"hover", "max_error_level1_m", "y", "cascade", 0.14, 0.14}, {"hover", "max_error_level1_m", "z", "cascade", 0.17, 0.17},
    {"hover", "max_error_level1_m", "x", "pid", 0.26, 0.26},     {"hover", "max_error_level1_m", "y", "pid", 0.23, 0.23},
    {"hover", "max_error_level1_m", "z", "pid", 0.29, 0.29},
    {"hover", "max_error_level2_m", "x", "dclipid", 0.14, 0.14}, {"hover", "max_error_level2_m", "y", "dclipid", 0.13, 0.13},
    {"hover", "max_error_level2_m", "z", "dclipid", 0.22, 0.22}, {"hover", "max_error_level2_m", "x", "cascade", 0.26, 0.26},
    {"hover", "max_error_level2_m", "y", "cascade", 0.24, 0.24}, {"hover", "max_error_level2_m", "z", "cascade", 0.35, 0.35},
    {"hover", "max_error_level2_m", "x", "pid", kDiverged, kDiverged},
    {"hover", "max_error_level2_m", "y", "pid", kDiverged, kDiverged},
    {"hover", "max_error_level2_m", "z", "pid", kDiverged, kDiverged},
    {"hover", "max_error_level3_m", "x", "dclipid", 0.24, 0.24}, {"hover", "max_error_level3_m", "y", "dclipid", 0.42, 0.42},
    {"hover", "max_error_level3_m", "z", "dclipid", 0.27, 0.27},
    {"hover", "max_error_level3_m", "x", "cascade", kDiverged, kDiverged},
    {"hover", "max_error_level3_m", "y", "cascade", kDiverged, kDiverged},
    {"hover", "max_error_level3_m", "z", "cascade", kDiverged, kDiverged},
    {"hover", "oscillation_amplitude_level1_m", "", "dclipid", 0.05, 0.05},
    {"hover", "oscillation_amplitude_level1_m", "", "cascade", 0.2, 0.2},
    {"hover", "oscillation_amplitude_level1_m", "", "pid", 0.2, 0.2},
    {"hover", "oscillation_amplitude_level2_m", "", "dclipid", 0.1, 0.1},
    {"hover", "oscillation_amplitude_level2_m", "", "cascade", 0.3, 0.3},
    {"hover", "oscillation_amplitude_level2_m", "", "pid", kDiverged, kDiverged},
};

TEST(ComparePaperNumbers, AreExactlyTheTableOfTheDesignDocument) {
  EXPECT_EQ(PaperNumbers().size(), kTable.size());
  for (const Expected& e : kTable) {
    const PaperNumber* n = FindPaperNumber(e.experiment, e.metric, e.axis, e.family);
    ASSERT_NE(n, nullptr) << e.experiment << " " << e.metric << " " << e.axis << " " << e.family;
    EXPECT_FALSE(n->source.empty());
    EXPECT_FALSE(n->text.empty());
    if (std::isnan(e.low)) {
      EXPECT_TRUE(n->diverged) << e.metric << " " << e.family;
      EXPECT_FALSE(n->low.has_value());
    } else {
      EXPECT_FALSE(n->diverged);
      ASSERT_TRUE(n->low && n->high) << e.metric;
      EXPECT_EQ(*n->low, e.low) << e.experiment << " " << e.metric << " " << e.axis << " " << e.family;
      EXPECT_EQ(*n->high, e.high) << e.experiment << " " << e.metric << " " << e.axis << " " << e.family;
    }
  }
  // Nothing for the conventional PID where the paper shows none (Fig. 8).
  EXPECT_EQ(FindPaperNumber("step", "rise_time_s", "x", "pid"), nullptr);
  EXPECT_EQ(FindPaperNumber("hover", "max_error_level3_m", "x", "pid"), nullptr);
}

TEST(ComparePaperNumbers, TextIsTheNumberAsPrinted) {
  for (const PaperNumber& n : PaperNumbers()) {
    if (!n.low) continue;
    const std::string expected(n.text.substr(0, n.text.find('-')));
    EXPECT_EQ(std::stod(expected), *n.low) << n.text;
  }
  EXPECT_EQ(FindPaperNumber("step", "rise_time_s", "y", "dclipid")->text, "0.70");
  EXPECT_EQ(FindPaperNumber("sine", "max_error_m", "y", "cascade")->text, "0.1");
  EXPECT_EQ(FindPaperNumber("hover", "max_error_level3_m", "y", "dclipid")->remark, "Y starts to diverge");
}

// ---- the document itself ----

std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = line.find('|');
  while (start != std::string::npos) {
    const std::size_t end = line.find('|', start + 1);
    if (end == std::string::npos) break;
    std::string cell = line.substr(start + 1, end - start - 1);
    const std::size_t a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
    cells.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
    start = end;
  }
  return cells;
}

// The decimal numbers in a cell, in order ("0.1–0.3 m" → 0.1, 0.3).
std::vector<double> Numbers(const std::string& cell) {
  std::vector<double> numbers;
  for (std::size_t i = 0; i < cell.size();) {
    if (std::isdigit(static_cast<unsigned char>(cell[i]))) {
      std::size_t j = i;
      while (j < cell.size() && (std::isdigit(static_cast<unsigned char>(cell[j])) || cell[j] == '.')) ++j;
      numbers.push_back(std::stod(cell.substr(i, j - i)));
      i = j;
    } else {
      ++i;
    }
  }
  return numbers;
}

struct Key {
  std::string experiment, metric;
};

TEST(ComparePaperNumbers, MatchEveryNumberOfDclipidMdSection4_3) {
  const std::filesystem::path doc = test::SharedPath("design/DCLIPID.md");
  QUADTUNE_REQUIRE_SHARED_FILE(doc);
  std::ifstream in(doc);
  std::string line;
  bool inside = false;
  const std::map<std::string, Key> metrics = {
      {"rise time", {"step", "rise_time_s"}},
      {"overshoot", {"step", "overshoot_percent"}},
      {"number of oscillations", {"step", "oscillation_count"}},
      {"time delay", {"sine", "delay_s"}},
      {"max error", {"sine", "max_error_m"}},
      {"time to reach target", {"waypoint", "arrival_time_s"}},
      {"error fluctuation after arrival", {"waypoint", "error_band_m"}},
      {"error reduction DCLIPID vs cascade (Conclusion)", {"waypoint", "error_reduction_m"}},
      {"max error, level 1 (1 m/s)", {"hover", "max_error_level1_m"}},
      {"max error, level 2 (2.5 m/s, from 40 s)", {"hover", "max_error_level2_m"}},
      {"max error, level 3 (3.6 m/s, from 90 s)", {"hover", "max_error_level3_m"}},
      {"typical oscillation amplitude (text), level 1 / level 2", {"hover", "oscillation_amplitude_level"}},
  };
  const char* families[] = {"dclipid", "cascade", "pid"};
  std::string metric_label;
  std::set<std::string> seen;
  int checked = 0;
  while (std::getline(in, line)) {
    if (line.starts_with("### 4.3")) inside = true;
    if (!inside) continue;
    if (line.starts_with("Internal consistency")) break;
    if (!line.starts_with("|") || line.find("---") != std::string::npos || line.find("| Test |") == 0) continue;
    const std::vector<std::string> c = Cells(line);
    ASSERT_EQ(c.size(), 6u) << line;
    if (!c[1].empty()) metric_label = c[1];
    const auto m = metrics.find(metric_label);
    ASSERT_NE(m, metrics.end()) << "unknown metric row in DCLIPID.md: " << metric_label;
    std::vector<std::string> axes = {c[2] == "—" ? "" : c[2]};
    if (c[2] == "X, Y, Z") axes = {"x", "y", "z"};
    for (int f = 0; f < 3; ++f) {
      const std::string& cell = c[3 + f];
      std::vector<double> v = Numbers(cell);
      if (m->second.metric == "oscillation_amplitude_level") {
        // "≈ 0.05 m / ≈ 0.1 m", "≈ 0.2 m / diverging": level 1, then level 2.
        const std::string level2 = cell.substr(cell.find('/') + 1);
        for (int level = 1; level <= 2; ++level) {
          const std::string key = m->second.metric + std::to_string(level) + "_m";
          const PaperNumber* n = FindPaperNumber("hover", key, "", families[f]);
          ASSERT_NE(n, nullptr) << key << " " << families[f];
          seen.insert("hover/" + key + "//" + families[f]);
          const std::vector<double> here = Numbers(level == 1 ? cell.substr(0, cell.find('/')) : level2);
          if (here.empty()) {
            EXPECT_TRUE(n->diverged) << key << " " << families[f];
          } else {
            EXPECT_EQ(*n->low, here.front()) << key << " " << families[f];
          }
          ++checked;
        }
        continue;
      }
      for (std::size_t a = 0; a < axes.size(); ++a) {
        const PaperNumber* n = FindPaperNumber(m->second.experiment, m->second.metric, axes[a], families[f]);
        const std::string id = m->second.experiment + "/" + m->second.metric + "/" + axes[a] + "/" + families[f];
        if (cell == "—" || (cell.empty())) {
          EXPECT_EQ(n, nullptr) << id << " is not in the document";
          continue;
        }
        ASSERT_NE(n, nullptr) << id << " (document: " << cell << ")";
        seen.insert(id);
        ++checked;
        if (v.empty()) {
          EXPECT_TRUE(n->diverged) << id << " (document: " << cell << ")";
        } else if (m->second.metric == "error_band_m") {
          ASSERT_EQ(v.size(), 2u) << cell;
          EXPECT_EQ(*n->low, v[0]) << id;
          EXPECT_EQ(*n->high, v[1]) << id;
        } else {
          ASSERT_EQ(v.size(), axes.size() == 3 ? 3u : 1u) << cell;
          EXPECT_EQ(*n->low, v[axes.size() == 3 ? a : 0]) << id << " (document: " << cell << ")";
        }
      }
    }
  }
  EXPECT_EQ(checked, static_cast<int>(PaperNumbers().size()));
  EXPECT_EQ(seen.size(), PaperNumbers().size()) << "entries of study/paper_numbers that the document does not have";
}

}  // namespace
}  // namespace quadtune::app
