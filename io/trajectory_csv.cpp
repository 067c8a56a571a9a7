#include <algorithm>
#include "io/trajectory_csv.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>

#include "io/logs/csv_cells.hpp"
#include "io/input_error.hpp"
#include "io/line_reader.hpp"
#include "io/number_text.hpp"
#include "core/control_common.hpp"

namespace quadtune {
namespace {

constexpr const char* kHeader =
    "t_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,qw,qx,qy,qz,roll_rad,pitch_rad,yaw_rad,p_rad_s,q_rad_s,r_rad_s,"
    "x_sp_m,y_sp_m,z_sp_m,vx_sp_m_s,vy_sp_m_s,vz_sp_m_s,roll_sp_rad,pitch_sp_rad,yaw_sp_rad,"
    "p_sp_rad_s,q_sp_rad_s,r_sp_rad_s,cmd1_rad_s,cmd2_rad_s,cmd3_rad_s,cmd4_rad_s,"
    "w1_rad_s,w2_rad_s,w3_rad_s,w4_rad_s";

void Append(std::string& line, double value) {
  if (value == 0.0) value = 0.0;  // print -0 as 0
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 17).ptr;
  line.append(buffer, end);
  line.push_back(',');
}

template <class Vector>
void AppendAll(std::string& line, const Vector& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) Append(line, v[i]);
}

void AppendEmpty(std::string& line, int count) { line.append(static_cast<std::size_t>(count), ','); }

struct Cell {
  std::string text;
  int column = 1;  // 1-based character column of the cell's start
};

// The cells of a line with their columns (io/csv_cells); broken quoting is refused at the line.
std::vector<Cell> SplitCells(const std::string& line, const std::filesystem::path& path, int number) {
  std::vector<Cell> cells;
  const CsvLineSplit split = ForEachCsvCell(line, [&](const CsvCell& cell) {
    cells.push_back({CsvCellText(cell), static_cast<int>(cell.start) + 1});
  });
  if (split.bad_quote) {
    throw MakeInputError(path, number, "", "cells with balanced quotes (\"a, b\" is one cell, \"\" a quote)",
                         Quoted(line, 60));
  }
  return cells;
}

}  // namespace

std::string TrajectoryHeader() { return kHeader; }

TrajectoryCsvWriter::TrajectoryCsvWriter(std::ostream& out, SetpointColumns columns)
    : out_(out), columns_(columns) {
  out_ << kHeader << '\n';
  line_.reserve(40 * 24);
}

void TrajectoryCsvWriter::Write(const Sample& s) {
  line_.clear();
  const PlantState& x = s.state;
  Append(line_, s.time_s);
  AppendAll(line_, x.position_W_m);
  AppendAll(line_, x.velocity_W_m_s);
  AppendAll(line_, x.attitude_WB);
  const EulerAngles euler = EulerFromQuaternion(x.attitude_WB);
  Append(line_, euler.roll_rad);
  Append(line_, euler.pitch_rad);
  Append(line_, euler.yaw_rad);
  AppendAll(line_, x.rate_B_rad_s);
  const ControllerTelemetry* t = s.telemetry;
  if (columns_.position && t != nullptr) {
    AppendAll(line_, s.setpoint.position_W_m);
  } else {
    AppendEmpty(line_, 3);
  }
  if (columns_.velocity && t != nullptr) {
    AppendAll(line_, t->velocity_sp_W_m_s);
  } else {
    AppendEmpty(line_, 3);
  }
  if (columns_.attitude && t != nullptr) {
    AppendAll(line_, t->attitude_sp_rad);
  } else {
    AppendEmpty(line_, 3);
  }
  if (columns_.rate && t != nullptr) {
    AppendAll(line_, t->rate_sp_B_rad_s);
  } else {
    AppendEmpty(line_, 3);
  }
  AppendAll(line_, s.command_rad_s);
  AppendAll(line_, x.rotor_speed_rad_s);
  line_.back() = '\n';
  out_.write(line_.data(), static_cast<std::streamsize>(line_.size()));
  ++rows_;
}

CommandLog ReadCommandCsv(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw MakeInputError(path, 0, "", "an existing command CSV file", "no such file");
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw MakeInputError(path, 0, "", "a command CSV file", "a directory");
  }
  std::ifstream in(path);
  if (!in) throw MakeInputError(path, 0, "", "a readable command CSV file", "a file that cannot be opened");
  std::string line;
  if (!GetLine(in, line, path, 1)) {
    throw MakeInputError(path, 1, "", "a header line naming t_s and cmd1_rad_s..cmd4_rad_s", "an empty file");
  }
  const std::vector<Cell> header = SplitCells(line, path, 1);
  const bool throttle =
      std::none_of(header.begin(), header.end(), [](const Cell& c) { return c.text == "cmd1_rad_s"; }) &&
      std::any_of(header.begin(), header.end(), [](const Cell& c) { return c.text == "thr1"; });
  const std::array<const char*, 5> wanted = throttle
      ? std::array<const char*, 5>{"t_s", "thr1", "thr2", "thr3", "thr4"}
      : std::array<const char*, 5>{"t_s", "cmd1_rad_s", "cmd2_rad_s", "cmd3_rad_s", "cmd4_rad_s"};
  std::array<std::size_t, 5> index{};
  for (std::size_t w = 0; w < wanted.size(); ++w) {
    index[w] = header.size();
    for (std::size_t c = 0; c < header.size(); ++c) {
      if (header[c].text == wanted[w]) {
        if (index[w] != header.size()) {
          throw MakeInputError(path, 1, wanted[w], "the column once in the header",
                               "it at columns " + std::to_string(index[w] + 1) + " and " + std::to_string(c + 1));
        }
        index[w] = c;
      }
    }
    if (index[w] == header.size()) {
      throw MakeInputError(path, 1, wanted[w], "a column named " + std::string(wanted[w]) + " in the header",
                           "the header " + Quoted(line, 60));
    }
  }
  CommandLog log;
  log.throttle = throttle;
  std::vector<double> times;
  std::vector<int> lines;
  for (int number = 2; GetLine(in, line, path, number); ++number) {
    if (TrimCsvBlanks(line).empty()) continue;
    const std::vector<Cell> cells = SplitCells(line, path, number);
    if (cells.size() != header.size()) {
      throw MakeInputError(path, number, "", std::to_string(header.size()) + " cells as in the header",
                           std::to_string(cells.size()));
    }
    std::array<double, 5> values{};
    for (std::size_t w = 0; w < wanted.size(); ++w) {
      const Cell& cell = cells[index[w]];
      const std::optional<double> value = ParseNumber(cell.text);
      if (!value) {
        throw MakeCellError(path, number, cell.column, wanted[w], "a number",
                            cell.text.empty() ? std::string("an empty cell") : Quoted(cell.text));
      }
      values[w] = *value;
      if (throttle && w > 0 && !(*value >= 0.0 && *value <= 1.0)) {
        throw MakeCellError(path, number, cell.column, wanted[w], "a normalised throttle in [0, 1]", Quoted(cell.text));
      }
    }
    times.push_back(values[0]);
    lines.push_back(number);
    log.commands_rad_s.emplace_back(values[1], values[2], values[3], values[4]);
  }
  if (times.size() < 2) {
    throw MakeInputError(path, lines.empty() ? 2 : lines[0], "", "at least two rows of commands",
                         std::to_string(times.size()));
  }
  const double step = times[1] - times[0];
  if (!(step >= 1e-6 && step <= 0.1)) {
    throw MakeInputError(path, lines[1], "t_s", "a time step in [1e-06, 0.1] s (the replay's physics step)",
                         ShortestText(step) + " s from the first two rows");
  }
  for (std::size_t k = 1; k < times.size(); ++k) {
    const double dt = times[k] - times[k - 1];
    if (std::abs(dt - step) > 1e-3 * step) {
      throw MakeInputError(path, lines[k], "t_s",
                           "a uniform time step of " + ShortestText(step) + " s (t = " +
                               ShortestText(times[k - 1] + step) + " s; the physics step must be uniform)",
                           "t = " + ShortestText(times[k]) + " s, a step of " + ShortestText(dt) + " s");
    }
  }
  log.start_time_s = times.front();
  log.step_s = (times.back() - times.front()) / static_cast<double>(times.size() - 1);
  return log;
}

}  // namespace quadtune
