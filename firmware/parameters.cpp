#include "firmware/parameters.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <sstream>

#include "io/input_error.hpp"
#include "io/manifest.hpp"
#include "io/number_text.hpp"
#include "io/logs/log_file.hpp"

namespace quadtune {

std::string Float32Text(double value) {
  const float f = static_cast<float>(value);
  char buffer[96];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, f, std::chars_format::fixed);
  std::string text(buffer, result.ptr);
  if (text == "-0") text = "0";
  if (text.find('.') == std::string::npos) text += ".0";
  return text;
}

std::string Short(double value) {
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

namespace {

std::string RangeText(const FirmwareParameter& p) {
  if (std::isinf(p.max)) return ">= " + Short(p.min);
  if (std::isinf(p.min)) return "<= " + Short(p.max);
  return "[" + Short(p.min) + ", " + Short(p.max) + "]";
}

}  // namespace

UnrepresentableGains::UnrepresentableGains(std::string key, std::string expected, std::string found)
    : std::invalid_argument((key.empty() ? "" : key + ": ") + "expected " + expected + ", found " + found),
      key_(std::move(key)), expected_(std::move(expected)), found_(std::move(found)) {}

void EnforceRanges(ExportPlan& plan, bool clamp) {
  std::vector<std::string> outside;
  for (FirmwareParameter& p : plan.parameters) {
    if (p.value >= p.min && p.value <= p.max) continue;
    const std::string what = p.name + " = " + Short(p.value) + " (range " + RangeText(p) + ")";
    if (!clamp) {
      outside.push_back(what);
      continue;
    }
    const double clamped = std::clamp(p.value, p.min, p.max);
    plan.warnings.push_back("warning: " + what + " clamped to " + Short(clamped) +
                            "; the firmware will not behave as the simulated gains did");
    p.derivation += "; clamped from " + Short(p.value) + " by --clamp";
    p.value = clamped;
  }
  if (outside.empty()) return;
  std::string list;
  for (const std::string& o : outside) list += (list.empty() ? "" : "; ") + o;
  throw UnrepresentableGains("", "values inside the " + plan.firmware + " documented ranges (pass --clamp to clamp them)",
                             std::to_string(outside.size()) + " outside: " + list);
}

std::vector<std::string> HeaderLines(const ExportPlan& plan, const ExportSource& source, const std::string& what,
                                     bool list_parameters) {
  std::vector<std::string> lines;
  lines.push_back(what + ", written by quadtune " + QuadtuneVersion() + " (quadtune export).");
  std::string gains = "Gains: " + source.gains_file + " (" + source.family;
  if (!source.gains_airframe.empty()) gains += ", made for airframe '" + source.gains_airframe + "'";
  lines.push_back(gains + "); airframe: " + source.airframe_file + " ('" + source.airframe_name + "').");
  lines.insert(lines.end(), plan.notes.begin(), plan.notes.end());
  if (list_parameters) lines.push_back("Parameters (value unit: where it comes from):");
  for (const FirmwareParameter& p : plan.parameters) {
    if (!list_parameters) break;
    std::string row = "  " + p.name + " = " + (p.type == ParameterType::kInt ? Short(p.value) : Float32Text(p.value));
    if (!p.unit.empty()) row += " " + p.unit;
    if (!p.derivation.empty()) row += ": " + p.derivation;
    lines.push_back(row);
  }
  for (const std::string& w : plan.warnings) lines.push_back(w);
  return lines;
}

void CurrentFile::Add(std::string name, double value, int line) {
  if (const auto it = index.find(name); it != index.end()) {
    const CurrentParameter& first = parameters[it->second];
    repeated.push_back(path.string() + ":" + std::to_string(line) + ": " + name + " set again (before at line " +
                       std::to_string(first.line) + ", " + Short(first.value) + "): the last value, " + Short(value) +
                       ", is the one compared, as the firmware keeps it");
  }
  index[name] = parameters.size();
  parameters.push_back({std::move(name), value, line});
}

const CurrentParameter* CurrentFile::Find(const std::string& name) const {
  const auto it = index.find(name);
  return it == index.end() ? nullptr : &parameters[it->second];
}

void CheckCurrentValues(const ExportPlan& plan, const CurrentFile& current) {
  constexpr double kFloat32Max = std::numeric_limits<float>::max();
  constexpr double kInt32Min = std::numeric_limits<std::int32_t>::min();
  constexpr double kInt32Max = std::numeric_limits<std::int32_t>::max();
  for (const FirmwareParameter& p : plan.parameters) {
    const CurrentParameter* c = current.Find(p.name);
    if (c == nullptr) continue;
    const bool is_int = p.type == ParameterType::kInt;
    const bool held = is_int ? c->value >= kInt32Min && c->value <= kInt32Max && c->value == std::round(c->value)
                             : std::abs(c->value) <= kFloat32Max;
    if (held) continue;
    throw MakeInputError(current.path, c->line, p.name,
                         is_int
                             ? "a current value an int32 parameter holds (a whole number from " +
                                   ShortestText(kInt32Min) + " to " + ShortestText(kInt32Max) + ")"
                             : "a current value a float32 parameter holds (|x| <= " + ShortestText(kFloat32Max) + ")",
                         ShortestText(c->value));
  }
}

std::vector<DiffRow> Diff(const ExportPlan& plan, const CurrentFile& current) {
  std::vector<DiffRow> rows;
  for (const FirmwareParameter& p : plan.parameters) {
    DiffRow row{.name = p.name, .next = p.value};
    if (const CurrentParameter* c = current.Find(p.name)) {
      row.current = c->value;
      // Compare as the firmware stores the values (float32), so that a value read back from its own
      // shortest text is "same".
      const bool is_float = p.type == ParameterType::kFloat;
      const double stored = is_float ? static_cast<double>(static_cast<float>(c->value)) : c->value;
      const double next = is_float ? static_cast<double>(static_cast<float>(p.value)) : p.value;
      const double delta = next - stored;
      if (stored != 0.0) {
        row.change_fraction = delta / std::abs(stored);
        // No percentage for a change from a value the float32 cannot hold (inf/inf) or one that overflows.
        if (!std::isfinite(100.0 * row.change_fraction)) row.change_fraction = NAN;
      } else {
        row.change_fraction = delta == 0.0 ? 0.0 : (delta > 0 ? INFINITY : -INFINITY);
      }
      row.large = !(std::abs(row.change_fraction) <= kLargeChange);
    }
    rows.push_back(row);
  }
  return rows;
}

std::string DiffText(const std::vector<DiffRow>& rows, const std::filesystem::path& current_path,
                     const std::string& firmware) {
  std::ostringstream out;
  out << "diff against " << current_path.string() << " (" << firmware << "):\n";
  std::size_t width = 4;
  for (const DiffRow& r : rows) width = std::max(width, r.name.size());
  auto pad = [](std::string s, std::size_t n) {
    if (s.size() < n) s.resize(n, ' ');
    return s;
  };
  out << "  " << pad("name", width) << "  " << pad("current", 12) << "  " << pad("new", 12) << "  change\n";
  int large = 0, missing = 0, changed = 0;
  for (const DiffRow& r : rows) {
    out << "  " << pad(r.name, width) << "  " << pad(r.current ? Short(*r.current) : "(absent)", 12) << "  "
        << pad(Short(r.next), 12) << "  ";
    if (!r.current) {
      out << "not in the current file";
      ++missing;
    } else if (r.change_fraction == 0.0) {
      out << "same";
    } else {
      ++changed;
      if (std::isinf(r.change_fraction)) {
        out << "from 0";
      } else if (std::isnan(r.change_fraction)) {
        out << "changed";
      } else {
        char buffer[32];
        std::snprintf(buffer, sizeof buffer, "%+.1f %%", 100.0 * r.change_fraction);
        out << buffer;
      }
      if (r.large) {
        out << "  > 30 %: apply in stages";
        ++large;
      }
    }
    out << "\n";
  }
  out << changed << " of " << rows.size() << " parameters change, " << large
      << " by more than 30 % (apply those in stages: e.g. half-way first, fly, then the rest)";
  if (missing > 0) out << ", " << missing << " not in the current file";
  out << "\n";
  return out.str();
}

ExportPlan RollbackPlan(const ExportPlan& plan, const CurrentFile& current) {
  ExportPlan rollback;
  rollback.firmware = plan.firmware;
  rollback.notes.push_back("Rollback: the values of " + current.path.string() +
                           " for the parameters the export changes; load this file to undo it.");
  std::string absent;
  for (const FirmwareParameter& p : plan.parameters) {
    if (const CurrentParameter* c = current.Find(p.name)) {
      FirmwareParameter r = p;
      r.value = c->value;
      r.derivation = "current value (" + current.path.filename().string() + ":" + std::to_string(c->line) + ")";
      rollback.parameters.push_back(r);
    } else {
      absent += (absent.empty() ? "" : ", ") + p.name;
    }
  }
  if (!absent.empty()) {
    rollback.notes.push_back("Not in the current file, so not restored by this file: " + absent + ".");
  }
  return rollback;
}

std::filesystem::path RollbackPath(const std::filesystem::path& out) {
  std::filesystem::path p = out;
  p.replace_filename(out.stem().string() + ".rollback" + out.extension().string());
  return p;
}

}  // namespace quadtune

namespace quadtune {

CurrentFile ReadCurrentFromLog(const std::filesystem::path& path) {
  const logs::LogSummary summary = logs::ReadLogSummary(path);
  CurrentFile file;
  file.path = path;
  file.source = summary.format == "ulog" ? "ULog" : summary.format == "dataflash" ? "DataFlash log" : summary.format;
  for (const logs::Parameter& p : summary.parameters) file.Add(p.name, p.value, 0);
  for (const logs::ParameterChange& c : summary.parameter_changes) file.Add(c.name, c.value, 0);
  file.repeated.clear();  // a change during the flight is the log's record, not a file set twice
  if (file.parameters.empty()) {
    throw MakeInputError(path, 0, "", "a flight log that records the vehicle's parameters", "no parameters in it");
  }
  return file;
}

}  // namespace quadtune
