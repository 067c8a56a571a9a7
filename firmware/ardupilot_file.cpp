#include "firmware/ardupilot_file.hpp"

#include <cctype>
#include <fstream>
#include <sstream>
#include <vector>

#include "io/input_error.hpp"
#include "io/line_reader.hpp"
#include "io/number_text.hpp"

namespace quadtune {
namespace {

bool IsParameterName(const std::string& name) {
  if (name.empty() || name.size() > 16) return false;
  for (char c : name) {
    if (!(std::isupper(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c)) || c == '_')) {
      return false;
    }
  }
  return true;
}

std::vector<std::string> Tokens(const std::string& line, const std::string& separators) {
  std::vector<std::string> tokens;
  std::string token;
  for (char c : line) {
    if (separators.find(c) != std::string::npos) {
      if (!token.empty()) tokens.push_back(token);
      token.clear();
    } else {
      token += c;
    }
  }
  if (!token.empty()) tokens.push_back(token);
  return tokens;
}

}  // namespace

std::string ArduPilotFileText(const ExportPlan& plan, const ExportSource& source) {
  std::ostringstream out;
  const std::string what =
      "ArduPilot Copter parameters (NAME,VALUE: Mission Planner 'Load from file', MAVProxy 'param load')";
  for (const std::string& line : HeaderLines(plan, source, what)) out << "# " << line << "\n";
  for (const FirmwareParameter& p : plan.parameters) {
    out << p.name << ','
        << (p.type == ParameterType::kInt ? std::to_string(static_cast<long>(p.value)) : Float32Text(p.value)) << '\n';
  }
  return out.str();
}

CurrentFile ReadArduPilotCurrent(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MakeInputError(path, 0, "", "a readable ArduPilot parameter file (--current)", "no such file");
  CurrentFile file;
  file.path = path;
  std::string line;
  for (int n = 1; GetLine(in, line, path, n); ++n) {
    if (const std::size_t hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::vector<std::string> t = Tokens(line, ", =\t\r");
    if (t.empty()) continue;
    std::string name, value;
    if (line.find('\t') != std::string::npos && t.size() == 5) {  // a QGC .params row
      name = t[2];
      value = t[3];
    } else if (t.size() == 2 || (t.size() == 3 && t[2] == "@READONLY")) {
      name = t[0];
      value = t[1];
    } else {
      throw MakeInputError(path, n, "", "'NAME,VALUE' or 'NAME VALUE' (or a QGC .params row)",
                           Quoted(line) + " (" + std::to_string(t.size()) + " fields)");
    }
    if (!IsParameterName(name)) {
      throw MakeInputError(path, n, "", "an ArduPilot parameter name (A-Z, 0-9, _; at most 16)", Quoted(name));
    }
    const std::optional<double> v = ParseNumber(value);
    if (!v) throw MakeInputError(path, n, name, "a number", Quoted(value));
    file.Add(name, *v, n);
  }
  if (file.parameters.empty()) {
    throw MakeInputError(path, 0, "", "an ArduPilot parameter file saved from the vehicle (NAME,VALUE lines)",
                         "no parameters");
  }
  return file;
}

}  // namespace quadtune
