#include "firmware/c_file.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <vector>

#include "io/input_error.hpp"
#include "io/line_reader.hpp"
#include "io/number_text.hpp"

namespace quadtune {
namespace {

std::string Literal(const FirmwareParameter& p) {
  return p.type == ParameterType::kInt ? std::to_string(static_cast<long>(p.value)) : Float32Text(p.value) + "f";
}

std::string CommentSafe(std::string text) {
  for (std::size_t at; (at = text.find("*/")) != std::string::npos;) text.replace(at, 2, "* /");
  return text;
}

// The base name and the indices of "name[i][j]".
std::string Base(const std::string& name) { return name.substr(0, name.find('[')); }
int Rank(const std::string& name) { return static_cast<int>(std::count(name.begin(), name.end(), '[')); }

// Parses an initialiser value: a number (optional f suffix) or braces of values; appends the numbers
// with their index suffix.
bool ParseValue(const std::string& text, std::size_t& at, const std::string& name,
                std::vector<std::pair<std::string, double>>& out) {
  while (at < text.size() && text[at] == ' ') ++at;
  if (at < text.size() && text[at] == '{') {
    ++at;
    for (int index = 0;; ++index) {
      if (!ParseValue(text, at, name + "[" + std::to_string(index) + "]", out)) return false;
      while (at < text.size() && text[at] == ' ') ++at;
      if (at < text.size() && text[at] == ',') {
        ++at;
        continue;
      }
      if (at < text.size() && text[at] == '}') {
        ++at;
        return true;
      }
      return false;
    }
  }
  const std::size_t end = text.find_first_of(",} ", at);
  std::string number = text.substr(at, end == std::string::npos ? std::string::npos : end - at);
  at = end == std::string::npos ? text.size() : end;
  if (!number.empty() && (number.back() == 'f' || number.back() == 'F')) number.pop_back();
  const std::optional<double> v = ParseNumber(number);
  if (!v) return false;
  out.emplace_back(name, *v);
  return true;
}

}  // namespace

std::string CHeaderText(const ExportPlan& plan, const ExportSource& source) {
  std::ostringstream out;
  out << "/* dclipid_params.h: ";
  bool first = true;
  for (const std::string& line :
       HeaderLines(plan, source, "DCLIPID parameters for firmware/dclipid/dclipid.h (C99)", false)) {
    out << (first ? "" : " * ") << CommentSafe(line) << "\n";
    first = false;
  }
  out << " */\n#ifndef DCLIPID_PARAMS_H\n#define DCLIPID_PARAMS_H\n\n#include \"dclipid.h\"\n\n"
      << "static const dclipid_params_t DCLIPID_PARAMS = {\n";
  const std::vector<FirmwareParameter>& ps = plan.parameters;
  for (std::size_t i = 0; i < ps.size();) {
    const std::string base = Base(ps[i].name);
    std::size_t end = i;
    while (end < ps.size() && Base(ps[end].name) == base) ++end;
    std::string value;
    if (Rank(ps[i].name) == 0) {
      value = Literal(ps[i]);
    } else if (Rank(ps[i].name) == 1) {
      for (std::size_t k = i; k < end; ++k) value += (k == i ? "{" : ", ") + Literal(ps[k]);
      value += "}";
    } else {  // 2-D: one row per line, a row starts at "[r][0]"
      const std::string indent(4 + 1 + base.size() + 4, ' ');
      value = "{";
      for (std::size_t k = i; k < end; ++k) {
        if (ps[k].name.ends_with("[0]")) {
          value += std::string(k == i ? "" : "},\n" + indent) + "{";
        } else {
          value += ", ";
        }
        value += Literal(ps[k]);
      }
      value += "}}";
    }
    std::string comment = ps[i].unit;
    if (!ps[i].derivation.empty()) comment += (comment.empty() ? "" : ": ") + ps[i].derivation;
    out << "    ." << base << " = " << value << ",";
    if (!comment.empty()) out << " /* " << CommentSafe(comment) << " */";
    out << "\n";
    i = end;
  }
  out << "};\n\n#endif /* DCLIPID_PARAMS_H */\n";
  return out.str();
}

CurrentFile ReadCCurrent(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MakeInputError(path, 0, "", "a readable DCLIPID parameter header (--current)", "no such file");
  CurrentFile file;
  file.path = path;
  std::string line;
  for (int n = 1; GetLine(in, line, path, n); ++n) {
    const std::size_t start = line.find_first_not_of(" \t");
    if (start == std::string::npos || line[start] != '.') continue;
    auto uncommented = [](std::string text) {
      if (const std::size_t c = text.find("/*"); c != std::string::npos) text.erase(c);
      return text;
    };
    std::string body = uncommented(line.substr(start + 1));
    // A value may continue over several lines (the rows of a matrix) until its braces balance.
    const int first_line = n;
    auto balance = [](const std::string& text) {
      return std::count(text.begin(), text.end(), '{') - std::count(text.begin(), text.end(), '}');
    };
    for (std::string more; balance(body) > 0 && GetLine(in, more, path, n + 1); ++n) body += " " + uncommented(more);
    for (char& c : body) {
      if (c == '\r' || c == '\t') c = ' ';
    }
    const std::size_t eq = body.find('=');
    if (eq == std::string::npos) throw MakeInputError(path, first_line, "", "'.field = value,'", Quoted(line));
    std::string name = body.substr(0, eq);
    while (!name.empty() && name.back() == ' ') name.pop_back();
    std::string value = body.substr(eq + 1);
    while (!value.empty() && (value.back() == ' ' || value.back() == ',' || value.back() == '\r')) value.pop_back();
    std::vector<std::pair<std::string, double>> values;
    std::size_t at = 0;
    if (name.empty() || !ParseValue(value, at, name, values) || value.find_first_not_of(' ', at) != std::string::npos) {
      throw MakeInputError(path, first_line, name, "a number or {numbers} (a float literal like 0.5f)", Quoted(value));
    }
    for (auto& [key, v] : values) file.Add(key, v, first_line);
  }
  if (file.parameters.empty()) {
    throw MakeInputError(path, 0, "", "a header written by quadtune export --format c ('.field = value,' lines)",
                         "none");
  }
  return file;
}

}  // namespace quadtune
