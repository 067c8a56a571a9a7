#include "firmware/betaflight_file.hpp"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "io/input_error.hpp"
#include "io/line_reader.hpp"
#include "io/number_text.hpp"

namespace quadtune {
namespace {

// The CLI commands of Betaflight 4.x (src/main/cli/cli.c cmdTable) that a diff or dump can contain.
const std::set<std::string, std::less<>> kCommands = {
    "adjrange", "aux", "batch", "beacon", "beeper", "bind_rx", "bl", "blackbox", "board_name", "bootloader",
    "color", "defaults", "diff", "dma", "dshot_telemetry_info", "dshotprog", "dump", "exit", "feature",
    "flash_erase", "flash_info", "flash_read", "flash_scan", "flash_write", "get", "gpspassthrough",
    "gyroregisters", "help", "led", "manufacturer_id", "map", "mcu_id", "mixer", "mmix", "mode_color", "motor",
    "msc", "name", "profile", "rateprofile", "rc_smoothing_info", "resource", "rxfail", "rxrange", "save",
    "sd_info", "serial", "serialpassthrough", "servo", "set", "signature", "simplified_tuning", "smix",
    "status", "tasks", "timer", "version", "vtx", "vtx_info", "vtxtable"};

std::string Trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

}  // namespace

std::string BetaflightFileText(const ExportPlan& plan, const ExportSource& source, int profile) {
  std::ostringstream out;
  const std::string what = "Betaflight CLI commands (paste into the CLI tab; 'save' stores them and reboots)";
  for (const std::string& line : HeaderLines(plan, source, what)) out << "# " << line << "\n";
  out << "profile " << profile << "\n";
  for (const FirmwareParameter& p : plan.parameters) {
    out << "set " << p.name << " = " << static_cast<long>(p.value) << "\n";
  }
  out << "save\n";
  return out.str();
}

CurrentFile ReadBetaflightCurrent(const std::filesystem::path& path, int profile) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MakeInputError(path, 0, "", "a readable Betaflight diff or dump (--current)", "no such file");
  CurrentFile file;
  file.path = path;
  int current_profile = -1;  // -1: before any `profile` line
  std::string raw;
  bool any_set = false;
  for (int n = 1; GetLine(in, raw, path, n); ++n) {
    const std::string line = Trim(raw);
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string command;
    words >> command;
    if (!kCommands.contains(command)) {
      throw MakeInputError(path, n, "", "a Betaflight CLI command (set, profile, feature, …)", Quoted(line));
    }
    if (command == "profile") {
      std::string index;
      words >> index;
      const std::optional<double> v = ParseNumber(index);
      const std::optional<int> whole = v ? WholeInt(*v) : std::nullopt;
      if (!whole || *whole < 0) throw MakeInputError(path, n, "profile", "a profile index 0..3", Quoted(index));
      current_profile = *whole;
      continue;
    }
    if (command != "set") continue;
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) throw MakeInputError(path, n, "", "'set NAME = VALUE'", Quoted(line));
    const std::string name = Trim(line.substr(3, eq - 3));
    const std::string value = Trim(line.substr(eq + 1));
    if (name.empty() || name.find(' ') != std::string::npos) {
      throw MakeInputError(path, n, "", "'set NAME = VALUE'", Quoted(line));
    }
    any_set = true;
    if (current_profile != -1 && current_profile != profile) continue;
    const std::optional<double> v = ParseNumber(value);
    if (!v) {
      // Non-numeric settings (e.g. gyro_lpf1_type = PT1) are fine unless they are gains we write.
      const bool gain = name.size() > 2 && std::string("pidf").find(name[0]) != std::string::npos && name[1] == '_';
      if (gain) throw MakeInputError(path, n, name, "a number", Quoted(value));
      continue;
    }
    file.Add(name, *v, n);
  }
  if (!any_set) throw MakeInputError(path, 0, "", "a Betaflight diff or dump with 'set NAME = VALUE' lines", "none");
  return file;
}

}  // namespace quadtune
