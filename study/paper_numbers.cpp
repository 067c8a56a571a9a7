#include "study/paper_numbers.hpp"

namespace quadtune {
namespace {

PaperNumber Value(std::string_view experiment, std::string_view metric, std::string_view axis,
                  std::string_view family, double value, std::string_view text, std::string_view source) {
  return {.experiment = experiment, .metric = metric, .axis = axis, .family = family, .low = value, .high = value,
          .diverged = false, .text = text, .source = source, .remark = {}};
}

PaperNumber Range(std::string_view experiment, std::string_view metric, std::string_view family, double low,
                  double high, std::string_view text, std::string_view source) {
  return {.experiment = experiment, .metric = metric, .axis = "", .family = family, .low = low, .high = high,
          .diverged = false, .text = text, .source = source, .remark = {}};
}

PaperNumber Diverged(std::string_view experiment, std::string_view metric, std::string_view axis,
                     std::string_view family, std::string_view text, std::string_view source) {
  return {.experiment = experiment, .metric = metric, .axis = axis, .family = family, .low = std::nullopt,
          .high = std::nullopt, .diverged = true, .text = text, .source = source, .remark = {}};
}

// Sources: the paper's Sec. 5 (simulation, Fig. 8 described in the text), Sec. 6.2 (trajectory flight,
// Fig. 11), Sec. 6.3 (fan-wind hover, Table 4 and its text), Abstract and Conclusion (3).
std::vector<PaperNumber> Build() {
  std::vector<PaperNumber> n;
  // Fig. 8a-c: 1 m step, DCLIPID vs cascade ("serial") PID; the paper shows no conventional PID here.
  const char* step_source[] = {"Fig. 8a (Sec. 5 text)", "Fig. 8b (Sec. 5 text)", "Fig. 8c (Sec. 5 text)"};
  const char* axes[] = {"x", "y", "z"};
  const double rise[3][2] = {{0.75, 0.95}, {0.70, 1.5}, {0.8, 1.3}};
  const char* rise_text[3][2] = {{"0.75", "0.95"}, {"0.70", "1.5"}, {"0.8", "1.3"}};
  const double overshoot[3][2] = {{20, 23}, {20, 5}, {20, 18}};
  const char* overshoot_text[3][2] = {{"20", "23"}, {"20", "5"}, {"20", "18"}};
  const double oscillations[3][2] = {{1, 3}, {1, 1}, {1, 1}};
  const char* oscillation_text[3][2] = {{"1", "3"}, {"1", "1"}, {"1", "1"}};
  const char* families[] = {"dclipid", "cascade"};
  for (int a = 0; a < 3; ++a) {
    for (int f = 0; f < 2; ++f) n.push_back(Value("step", "rise_time_s", axes[a], families[f], rise[a][f], rise_text[a][f], step_source[a]));
  }
  for (int a = 0; a < 3; ++a) {
    for (int f = 0; f < 2; ++f) {
      n.push_back(Value("step", "overshoot_percent", axes[a], families[f], overshoot[a][f], overshoot_text[a][f],
                        step_source[a]));
    }
  }
  for (int a = 0; a < 3; ++a) {
    for (int f = 0; f < 2; ++f) {
      n.push_back(Value("step", "oscillation_count", axes[a], families[f], oscillations[a][f], oscillation_text[a][f],
                        step_source[a]));
    }
  }
  // Fig. 8d-f: sine tracking (amplitude and frequency not given; 0.1 sin(t) m as docs/experiments.md §4.1 argues).
  const char* sine_source[] = {"Fig. 8d (Sec. 5 text)", "Fig. 8e (Sec. 5 text)", "Fig. 8f (Sec. 5 text)"};
  const double delay[3][2] = {{0.30, 1.0}, {0.10, 1.2}, {0.30, 1.3}};
  const char* delay_text[3][2] = {{"0.30", "1.0"}, {"0.10", "1.2"}, {"0.30", "1.3"}};
  const double max_error[3][2] = {{0.08, 0.10}, {0.03, 0.1}, {0.04, 0.12}};
  const char* max_error_text[3][2] = {{"0.08", "0.10"}, {"0.03", "0.1"}, {"0.04", "0.12"}};
  for (int a = 0; a < 3; ++a) {
    for (int f = 0; f < 2; ++f) n.push_back(Value("sine", "delay_s", axes[a], families[f], delay[a][f], delay_text[a][f], sine_source[a]));
  }
  for (int a = 0; a < 3; ++a) {
    for (int f = 0; f < 2; ++f) {
      n.push_back(Value("sine", "max_error_m", axes[a], families[f], max_error[a][f], max_error_text[a][f],
                        sine_source[a]));
    }
  }
  // Fig. 11: autonomous flight to (5, 5, 5) m in natural wind level 2, 45 s (a real flight).
  const char* flight = "Fig. 11 (Sec. 6.2 text)";
  n.push_back(Value("waypoint", "arrival_time_s", "", "dclipid", 15.5, "15.5", flight));
  n.push_back(Value("waypoint", "arrival_time_s", "", "cascade", 22.3, "22.3", flight));
  n.push_back(Value("waypoint", "arrival_time_s", "", "pid", 39, "39", flight));
  n.push_back(Range("waypoint", "error_band_m", "dclipid", 0.1, 0.3, "0.1-0.3", flight));
  n.push_back(Range("waypoint", "error_band_m", "cascade", 0.2, 0.4, "0.2-0.4", flight));
  n.push_back(Range("waypoint", "error_band_m", "pid", 0.6, 1.0, "0.6-1", flight));
  const char* conclusion = "Abstract and Conclusion (3)";
  n.push_back(Value("waypoint", "error_reduction_m", "x", "dclipid", 0.22, "0.22", conclusion));
  n.push_back(Value("waypoint", "error_reduction_m", "y", "dclipid", 0.21, "0.21", conclusion));
  n.push_back(Value("waypoint", "error_reduction_m", "z", "dclipid", 0.31, "0.31", conclusion));
  // Table 4: fan-wind hover at (0, 0, 2) m, 100 s; max error per axis per wind level (a real flight).
  const char* table4 = "Table 4 (Sec. 6.3)";
  const double level1[3][3] = {{0.05, 0.08, 0.08}, {0.12, 0.14, 0.17}, {0.26, 0.23, 0.29}};
  const char* level1_text[3][3] = {{"0.05", "0.08", "0.08"}, {"0.12", "0.14", "0.17"},
                                   {"0.26", "0.23", "0.29"}};
  const char* all_families[] = {"dclipid", "cascade", "pid"};
  for (int f = 0; f < 3; ++f) {
    for (int a = 0; a < 3; ++a) {
      n.push_back(Value("hover", "max_error_level1_m", axes[a], all_families[f], level1[f][a], level1_text[f][a], table4));
    }
  }
  const double level2[2][3] = {{0.14, 0.13, 0.22}, {0.26, 0.24, 0.35}};
  const char* level2_text[2][3] = {{"0.14", "0.13", "0.22"}, {"0.26", "0.24", "0.35"}};
  for (int f = 0; f < 2; ++f) {
    for (int a = 0; a < 3; ++a) {
      n.push_back(Value("hover", "max_error_level2_m", axes[a], all_families[f], level2[f][a], level2_text[f][a], table4));
    }
  }
  for (int a = 0; a < 3; ++a) {
    n.push_back(Diverged("hover", "max_error_level2_m", axes[a], "pid", "starting to shake, drone landing", table4));
  }
  n.push_back(Value("hover", "max_error_level3_m", "x", "dclipid", 0.24, "0.24", table4));
  n.push_back(Value("hover", "max_error_level3_m", "y", "dclipid", 0.42, "0.42", table4));
  n.back().remark = "Y starts to diverge";
  n.push_back(Value("hover", "max_error_level3_m", "z", "dclipid", 0.27, "0.27", table4));
  for (int a = 0; a < 3; ++a) {
    n.push_back(Diverged("hover", "max_error_level3_m", axes[a], "cascade", "starting to shake, drone landing", table4));
  }
  // The text around Table 4: typical oscillation amplitude (whole vehicle).
  const char* text63 = "Sec. 6.3 text";
  n.push_back(Value("hover", "oscillation_amplitude_level1_m", "", "dclipid", 0.05, "0.05", text63));
  n.push_back(Value("hover", "oscillation_amplitude_level1_m", "", "cascade", 0.2, "0.2", text63));
  n.push_back(Value("hover", "oscillation_amplitude_level1_m", "", "pid", 0.2, "0.2", text63));
  n.push_back(Value("hover", "oscillation_amplitude_level2_m", "", "dclipid", 0.1, "0.1", text63));
  n.push_back(Value("hover", "oscillation_amplitude_level2_m", "", "cascade", 0.3, "0.3", text63));
  n.push_back(Diverged("hover", "oscillation_amplitude_level2_m", "", "pid", "starts to disperse gradually", text63));
  for (PaperNumber& p : n) {
    if (p.metric == "error_reduction_m") p.remark = "error reduced by this much against the cascade PID";
    if (p.metric.starts_with("oscillation_amplitude")) p.remark = "oscillating at about this amplitude";
  }
  return n;
}

}  // namespace

const std::vector<PaperNumber>& PaperNumbers() {
  static const std::vector<PaperNumber> numbers = Build();
  return numbers;
}

const PaperNumber* FindPaperNumber(std::string_view experiment, std::string_view metric, std::string_view axis,
                                   std::string_view family) {
  for (const PaperNumber& n : PaperNumbers()) {
    if (n.experiment == experiment && n.metric == metric && n.axis == axis && n.family == family) return &n;
  }
  return nullptr;
}

}  // namespace quadtune
