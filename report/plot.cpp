#include "report/plot.hpp"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "io/input_error.hpp"

extern char** environ;

namespace quadtune {
namespace {

std::string Lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}


void WriteData(const PositionSeries& s, const std::filesystem::path& path) {
  std::ofstream out(path);
  const bool setpoint = !s.setpoint_W_m[0].empty();
  std::string line;
  char buffer[32];
  auto write_row = [&](std::size_t k) {
    line.clear();
    auto add = [&](double v) {
      line.append(buffer, std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::general, 10).ptr);
      line.push_back(' ');
    };
    add(s.time_s[k]);
    for (int i = 0; i < 3; ++i) add(s.position_W_m[i][k]);
    if (setpoint) {
      for (int i = 0; i < 3; ++i) add(s.setpoint_W_m[i][k]);
    }
    line.back() = '\n';
    out << line;
  };
  // At most ~5000 points per curve: the figure cannot show more, and SVG files stay small.
  const std::size_t n = s.time_s.size();
  const std::size_t stride = n > 5000 ? (n + 4999) / 5000 : 1;
  for (std::size_t k = 0; k < n; k += stride) write_row(k);
  if (n > 0 && (n - 1) % stride != 0) write_row(n - 1);
  if (!out) throw InputError(path.string() + ": expected a writable temporary file, found a write error");
}

std::string Script(const PositionSeries& s, const std::string& title, const std::filesystem::path& data,
                   const std::filesystem::path& image, bool svg) {
  std::ostringstream g;
  if (svg) {
    g << "set terminal svg size 1000,900 dynamic enhanced font 'Sans,11' background rgb 'white'\n";
  } else {
    g << "set terminal pngcairo size 1000,900 enhanced font 'Sans,10'\n";
  }
  g << "set output " << GnuplotQuoted(image.string()) << "\n"
    << "set grid\nset key top right box opaque\n"
    << "set multiplot layout 3,1 title " << GnuplotQuoted(title) << " noenhanced\n";
  const bool setpoint = !s.setpoint_W_m[0].empty();
  const char* axes[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    g << "set ylabel '" << axes[i] << " [m]'\n";
    g << "set xlabel " << (i == 2 ? "'time t [s]'" : "''") << "\n";
    g << "plot " << GnuplotQuoted(data.string()) << " using 1:" << (2 + i) << " with lines lw 2 lc rgb '#1f77b4' title 'position "
      << axes[i] << "'";
    if (setpoint) {
      g << ", '' using 1:" << (5 + i) << " with lines lw 1.5 dt 2 lc rgb '#d62728' title 'setpoint " << axes[i]
        << "_{sp}'";
    }
    g << "\n";
  }
  g << "unset multiplot\nset output\n";
  return g.str();
}

std::string FirstLine(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t^") != std::string::npos) return line;
  }
  return "no message";
}

}  // namespace

void CheckPlotPath(const std::filesystem::path& path) {
  const std::string ext = Lower(path.extension().string());
  if (ext != ".png" && ext != ".svg") {
    throw UsageError("--plot " + path.string() + ": expected a file name ending in .png or .svg, found " +
                     (ext.empty() ? std::string("no extension") : Quoted(ext)));
  }
}

std::string GnuplotQuoted(const std::string& text) {
  std::string quoted = "'";
  for (const char c : text) {
    quoted += c;
    if (c == '\'') quoted += '\'';
  }
  return quoted + "'";
}

TempFile::TempFile(const char* stem) {
  std::string pattern = (std::filesystem::temp_directory_path() / (std::string(stem) + "-XXXXXX")).string();
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  const int fd = ::mkstemp(buffer.data());
  if (fd < 0) throw InputError(std::string("temporary folder: expected a writable folder, found ") + std::strerror(errno));
  ::close(fd);
  path_ = buffer.data();
}

TempFile::~TempFile() {
  std::error_code ec;
  std::filesystem::remove(path_, ec);
}

std::string SvgOf(const std::function<void(OutputFile&)>& draw) {
  const TempFile scratch("quadtune-figure");
  OutputFile figure(scratch.path().string() + ".svg", true);  // never committed: removed with `figure`
  draw(figure);
  return DrawnText(figure);
}

std::string DrawnText(const OutputFile& output) {
  std::ifstream in(output.temp_path(), std::ios::binary);
  if (!in.is_open()) throw InputError(output.temp_path().string() + ": expected a drawn figure, found none");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void RunGnuplot(const std::string& script_text, const std::vector<const OutputFile*>& outputs,
                const std::string& needed_for) {
  TempFile script("quadtune-plot-script"), log("quadtune-plot-log");
  {
    std::ofstream out(script.path());
    out << script_text;
    if (!out) throw InputError(script.path().string() + ": expected a writable temporary file, found a write error");
  }
  // gnuplot's messages go to the temporary log: the first one is quoted if it fails.
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.path().c_str(), O_WRONLY | O_TRUNC, 0);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::string program = "gnuplot", script_path = script.path().string();
  char* argv[] = {program.data(), script_path.data(), nullptr};
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    throw InputError("gnuplot: expected the gnuplot program on PATH for " + needed_for + ", found " +
                     (spawned == ENOENT ? "none" : std::strerror(spawned)));
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const std::string expected = outputs.size() == 1 ? "a plot written to " + outputs.front()->path().string()
                                                   : std::to_string(outputs.size()) + " plots for " + needed_for;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw InputError("gnuplot: expected " + expected + ", found the error " + Quoted(FirstLine(log.path()), 160));
  }
  for (const OutputFile* output : outputs) {
    std::error_code ec;
    if (std::filesystem::file_size(output->temp_path(), ec) == 0 || ec) {
      throw InputError("gnuplot: expected a plot written to " + output->path().string() + ", found an empty file");
    }
  }
}

namespace {

const char* const kNeededForPlot = "--plot (Debian package gnuplot-nox)";

std::string Terminal(const OutputFile& output) {
  if (Lower(output.path().extension().string()) == ".svg") {
    return "set terminal svg size 1000,900 dynamic enhanced font 'Sans,11' background rgb 'white'\n";
  }
  return "set terminal pngcairo size 1000,900 enhanced font 'Sans,10'\n";
}

}  // namespace

void PlotTrajectory(const PositionSeries& series, const std::string& title, OutputFile& output) {
  const bool svg = Lower(output.path().extension().string()) == ".svg";
  TempFile data("quadtune-plot-data");
  WriteData(series, data.path());
  RunGnuplot(Script(series, title, data.path(), output.temp_path(), svg), {&output}, kNeededForPlot);
}

void PlotRuns(const std::vector<LabelledSeries>& runs, const std::string& title, OutputFile& output) {
  if (runs.empty()) throw std::invalid_argument("PlotRuns: expected at least one run");
  std::vector<std::unique_ptr<TempFile>> data;
  for (const LabelledSeries& run : runs) {
    data.push_back(std::make_unique<TempFile>("quadtune-plot-data"));
    WriteData(run.series, data.back()->path());
  }
  const char* colours[] = {"#7f7f7f", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd"};
  const char* axes[] = {"x", "y", "z"};
  std::ostringstream g;
  g << Terminal(output) << "set output " << GnuplotQuoted(output.temp_path().string()) << "\n"
    << "set grid\nset key top right box opaque\n"
    << "set multiplot layout 3,1 title " << GnuplotQuoted(title) << " noenhanced\n";
  const bool setpoint = !runs.front().series.setpoint_W_m[0].empty();
  for (int i = 0; i < 3; ++i) {
    g << "set ylabel '" << axes[i] << " [m]'\n";
    g << "set xlabel " << (i == 2 ? "'time t [s]'" : "''") << "\n";
    g << "plot ";
    if (setpoint) {
      g << GnuplotQuoted(data.front()->path().string()) << " using 1:" << (5 + i)
        << " with lines lw 1.5 dt 2 lc rgb '#d62728' title 'setpoint " << axes[i] << "_{sp}', ";
    }
    for (std::size_t r = 0; r < runs.size(); ++r) {
      g << (r > 0 ? ", " : "") << GnuplotQuoted(data[r]->path().string()) << " using 1:" << (2 + i)
        << " with lines lw " << (r + 1 == runs.size() ? 2 : 1.5) << " lc rgb '" << colours[r % 5] << "' title "
        << GnuplotQuoted(runs[r].label) << " noenhanced";
    }
    g << "\n";
  }
  g << "unset multiplot\nset output\n";
  RunGnuplot(g.str(), {&output}, kNeededForPlot);
}

namespace {

void WriteCurve(const PlotCurve& c, const std::filesystem::path& path) {
  std::ofstream out(path);
  std::string line;
  char buffer[32];
  auto add = [&](double v) {
    line.append(buffer, std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::general, 10).ptr);
  };
  // At most ~5000 points per curve, as WriteData.
  const std::size_t n = c.x.size();
  const std::size_t stride = n > 5000 ? (n + 4999) / 5000 : 1;
  for (std::size_t k = 0; k < n; k += stride) {
    line.clear();
    add(c.x[k]);
    line.push_back(' ');
    add(c.y[k]);
    line.push_back('\n');
    out << line;
  }
  if (!out) throw InputError(path.string() + ": expected a writable temporary file, found a write error");
}

}  // namespace

void PlotPanels(const PlotFigure& figure, OutputFile& output) {
  if (figure.panels.empty()) throw std::invalid_argument("PlotPanels: expected at least one panel");
  if (figure.columns < 1) {
    throw std::invalid_argument("PlotPanels: expected at least one column, found " + std::to_string(figure.columns));
  }
  const std::size_t columns = static_cast<std::size_t>(figure.columns);
  std::vector<std::unique_ptr<TempFile>> data;
  std::ostringstream g;
  const bool svg = Lower(output.path().extension().string()) == ".svg";
  if (svg) {
    g << "set terminal svg size " << figure.width_px << "," << figure.height_px
      << " dynamic enhanced font 'Sans,11' background rgb 'white'\n";
  } else {
    g << "set terminal pngcairo size " << figure.width_px << "," << figure.height_px << " enhanced font 'Sans,10'\n";
  }
  g << "set output " << GnuplotQuoted(output.temp_path().string()) << "\n"
    << "set grid\nset key box opaque\n"
    << "set lmargin 11\n"  // the same left margin in every panel: their x axes line up
    << "set multiplot layout " << (figure.panels.size() + columns - 1) / columns << "," << columns << " title "
    << GnuplotQuoted(figure.title) << " noenhanced\n";
  for (const PlotPanel& panel : figure.panels) {
    g << "set key " << panel.key_position << "\n";
    g << "set xlabel " << GnuplotQuoted(panel.x_label) << " noenhanced\n";
    g << "set ylabel " << GnuplotQuoted(panel.y_label) << " noenhanced\n";
    if (panel.y_range) {
      g << "set yrange [" << panel.y_range->first << ":" << panel.y_range->second << "]\n";
    } else {
      g << "set autoscale y\n";
    }
    if (panel.x_range) {
      g << "set xrange [" << panel.x_range->first << ":" << panel.x_range->second << "]\n";
    } else {
      g << "set autoscale x\n";
    }
    g << (panel.log_x ? "set logscale x\n" : "unset logscale x\n");
    if (panel.equal_axes) g << "set size ratio -1\n";
    int tag = 1;
    for (const PlotMarker& m : panel.markers) {
      g << "set arrow " << tag << " from " << m.x << ", graph 0 to " << m.x
        << ", graph 1 nohead dt 3 lw 1.2 lc rgb '#555555' front\n";
      g << "set label " << tag << " " << GnuplotQuoted(m.label) << " at " << m.x
        << ", graph " << m.label_height
        << (m.label_left ? " offset -0.5,0 right" : " offset 0.5,0 left")
        << " front noenhanced textcolor rgb '#333333'\n";
      ++tag;
    }
    std::vector<std::string> terms;
    for (const PlotCurve& c : panel.curves) {
      if (c.x.size() != c.y.size()) throw std::invalid_argument("PlotPanels: curve '" + c.label + "' has x and y of different lengths");
      data.push_back(std::make_unique<TempFile>("quadtune-plot-data"));
      WriteCurve(c, data.back()->path());
      std::string term = GnuplotQuoted(data.back()->path().string()) + " using 1:2" +
                         (c.points ? " with points pt 2 ps " : " with lines lw ") + std::to_string(c.width);
      if (c.dashed) term += " dt 2";
      if (!c.colour.empty()) term += " lc rgb '" + c.colour + "'";
      term += c.label.empty() ? std::string(" notitle") : " title " + GnuplotQuoted(c.label) + " noenhanced";
      terms.push_back(term);
    }
    if (terms.empty()) terms.push_back("NaN notitle");
    g << "plot ";
    for (std::size_t i = 0; i < terms.size(); ++i) g << (i > 0 ? ", " : "") << terms[i];
    g << "\n";
    if (!panel.markers.empty()) g << "unset arrow\nunset label\n";
    if (panel.equal_axes) g << "set size noratio\n";
  }
  g << "unset multiplot\nset output\n";
  RunGnuplot(g.str(), {&output}, kNeededForPlot);
}

}  // namespace quadtune
