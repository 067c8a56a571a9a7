#include "firmware/px4_file.hpp"

#include <cctype>
#include <fstream>
#include <sstream>
#include <vector>

#include "io/input_error.hpp"
#include "io/line_reader.hpp"
#include "io/number_text.hpp"

namespace quadtune {
namespace {

std::vector<std::string> Split(const std::string& line, char separator) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (std::size_t at; (at = line.find(separator, start)) != std::string::npos; start = at + 1) {
    fields.push_back(line.substr(start, at - start));
  }
  fields.push_back(line.substr(start));
  return fields;
}

std::vector<std::string> Words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

bool IsParameterName(const std::string& name) {
  if (name.empty() || name.size() > 16) return false;
  for (char c : name) {
    if (!(std::isupper(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c)) || c == '_')) {
      return false;
    }
  }
  return true;
}

int Integer(const std::string& text, const std::filesystem::path& path, int line, const char* what) {
  const std::optional<double> v = ParseNumber(text);
  const std::optional<int> whole = v ? WholeInt(*v) : std::nullopt;
  if (!whole) throw MakeInputError(path, line, what, "an integer", Quoted(text));
  return *whole;
}

}  // namespace

std::string Px4FileText(const ExportPlan& plan, const ExportSource& source, const Px4FileOptions& options) {
  std::ostringstream out;
  const bool params = options.style == Px4Style::kParams;
  if (params) {
    out << "# Onboard parameters for Vehicle " << options.vehicle_id << "\n#\n# Stack: PX4 Pro\n# Vehicle: Multi-Rotor\n"
        << "# Version: written by quadtune, not saved from a vehicle\n# Git Revision: -\n#\n";
  }
  const std::string what = params ? "PX4 parameters for QGroundControl (Parameters > Tools > Load from file)"
                                  : "PX4 parameters as param set lines for the SD card's etc/config.txt";
  for (const std::string& line : HeaderLines(plan, source, what)) out << "# " << line << "\n";
  out << "#\n";
  if (params) out << "# Vehicle-Id Component-Id Name Value Type\n";
  for (const FirmwareParameter& p : plan.parameters) {
    const bool is_int = p.type == ParameterType::kInt;
    const std::string value = is_int ? std::to_string(static_cast<long>(p.value)) : Float32Text(p.value);
    if (params) {
      out << options.vehicle_id << '\t' << options.component_id << '\t' << p.name << '\t' << value << '\t'
          << (is_int ? 6 : 9) << '\n';
    } else {
      out << "param set " << p.name << ' ' << value << '\n';
    }
  }
  return out.str();
}

CurrentFile ReadPx4Current(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MakeInputError(path, 0, "", "a readable PX4 parameter file (--current)", "no such file");
  CurrentFile file;
  file.path = path;
  std::string line;
  for (int n = 1; GetLine(in, line, path, n); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    if (line.find('\t') != std::string::npos && line.compare(first, 5, "param") != 0) {
      const std::vector<std::string> f = Split(line, '\t');
      if (f.size() != 5) {
        throw MakeInputError(path, n, "",
                             "5 TAB-separated fields (vehicle id, component id, name, value, type)",
                             std::to_string(f.size()) + " fields");
      }
      const int vehicle = Integer(f[0], path, n, "vehicle id");
      const int component = Integer(f[1], path, n, "component id");
      if (file.vehicle_id && *file.vehicle_id != vehicle) {
        throw MakeInputError(path, n, "vehicle id", "the vehicle id of the rows above (" +
                             std::to_string(*file.vehicle_id) + ")", std::to_string(vehicle));
      }
      file.vehicle_id = vehicle;
      file.component_id = component;
      if (!IsParameterName(f[2])) throw MakeInputError(path, n, "", "a PX4 parameter name (A-Z, 0-9, _; at most 16)", Quoted(f[2]));
      const int type = Integer(f[4], path, n, f[2].c_str());
      if (type != 6 && type != 9) {
        throw MakeInputError(path, n, f[2], "type 6 (INT32) or 9 (REAL32), the only ones PX4 uses", Quoted(f[4]));
      }
      const std::optional<double> value = ParseNumber(f[3]);
      if (!value) throw MakeInputError(path, n, f[2], "a number", Quoted(f[3]));
      if (type == 6) Integer(f[3], path, n, f[2].c_str());
      file.Add(f[2], *value, n);
      continue;
    }
    std::vector<std::string> w = Words(line);
    if (w.size() >= 2 && w[0] == "param" && (w[1] == "set" || w[1] == "set-default")) {
      if (w.size() == 5 && w[1] == "set-default" && w[2] == "-s") w.erase(w.begin() + 2);  // -s: also the system default
      if (w.size() != 4) {
        throw MakeInputError(path, n, "", "'param set NAME VALUE'", Quoted(line.substr(first)));
      }
      if (!IsParameterName(w[2])) throw MakeInputError(path, n, "", "a PX4 parameter name (A-Z, 0-9, _; at most 16)", Quoted(w[2]));
      const std::optional<double> value = ParseNumber(w[3]);
      if (!value) throw MakeInputError(path, n, w[2], "a number", Quoted(w[3]));
      file.Add(w[2], *value, n);
      continue;
    }
    // A PX4 airframe file or etc/config.txt: its shell lines (". ${R}etc/init.d/rc.mc_defaults",
    // "set VEHICLE_TYPE mc", if/fi) are not parameters and are skipped.
    ++file.skipped_lines;
  }
  if (file.parameters.empty()) {
    throw MakeInputError(path, 0, "", "a PX4 parameter file saved from the vehicle (.params rows or param set lines)",
                         "no parameters");
  }
  return file;
}

}  // namespace quadtune
