#include "io/gains_file.hpp"

#include <cmath>
#include <charconv>
#include <memory>
#include <optional>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "io/input_error.hpp"
#include "io/number_text.hpp"
#include "io/output_file.hpp"
#include "io/yaml_writing.hpp"
#include "io/yaml_reader.hpp"
#include "core/simulator.hpp"
#include "core/velocity_loop.hpp"

namespace quadtune {
namespace {

constexpr const char* kFamilies = "pid, cascade or dclipid";
constexpr const char* kThrustFormKey = "velocity_pid.thrust_form";

bool EndsWith(std::string_view text, std::string_view suffix) {
  return text.size() >= suffix.size() && text.substr(text.size() - suffix.size()) == suffix;
}

std::vector<std::string> Split(std::string_view key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t dot; (dot = key.find('.', start)) != std::string_view::npos; start = dot + 1) {
    parts.emplace_back(key.substr(start, dot - start));
  }
  parts.emplace_back(key.substr(start));
  return parts;
}

// The map holding the last part of a dotted key, and that last part.
std::pair<YamlMap*, std::string> Parent(YamlMap& root, std::string_view key) {
  std::vector<std::string> parts = Split(key);
  YamlMap* map = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) map = &map->Map(parts[i]);
  return {map, parts.back()};
}

const char* PresetName(HsicPreset preset) {
  return preset == HsicPreset::kPaperLiteral ? "paper_literal" : "canonical";
}

// Builds the controller once so that its own checks (loop-rate ratios) run at load time.
void CheckByConstruction(const ControllerParams& params, const Airframe& airframe) {
  std::visit(
      [&](const auto& p) {
        using P = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<P, CascadeParams>) {
          const CascadeController controller(airframe, p);
          WholeRatio(SimulationOptions{}.physics_rate_hz, controller.update_rate_hz(), "loop_rates_hz.rate");
        } else if constexpr (std::is_same_v<P, DclipidParams>) {
          const DclipidController controller(airframe, p);
          WholeRatio(SimulationOptions{}.physics_rate_hz, controller.update_rate_hz(), "loop_rates_hz.rate");
        } else {
          const PidController controller(airframe, p);
          WholeRatio(SimulationOptions{}.physics_rate_hz, controller.update_rate_hz(), "loop_rates_hz.attitude");
        }
      },
      params);
}

Airframe PlaceholderAirframe() {
  Airframe a;
  a.rotors = SquareXRotors(0.2);
  return a;
}

// ---- writing: the dotted keys as a tree of nested maps, in VisitFields order ----
struct TreeNode {
  std::string name;
  std::string text;     // leaf value
  std::string comment;  // leaf unit
  std::vector<std::unique_ptr<TreeNode>> children;
  bool leaf = false;
};

void Insert(TreeNode& root, std::string_view key, std::string text, std::string comment) {
  TreeNode* node = &root;
  for (const std::string& part : Split(key)) {
    TreeNode* next = nullptr;
    for (auto& child : node->children) {
      if (child->name == part) next = child.get();
    }
    if (next == nullptr) {
      node->children.push_back(std::make_unique<TreeNode>());
      next = node->children.back().get();
      next->name = part;
    }
    node = next;
  }
  node->leaf = true;
  node->text = std::move(text);
  node->comment = std::move(comment);
}

void Emit(YAML::Emitter& out, const TreeNode& node) {
  out << YAML::Key << node.name << YAML::Value;
  if (node.leaf) {
    out << node.text;
    if (!node.comment.empty()) out << YAML::Comment(node.comment);
    return;
  }
  out << YAML::BeginMap;
  for (const auto& child : node.children) Emit(out, *child);
  out << YAML::EndMap;
}

// The shortest decimal text whose FromFileUnits is exactly `value`.
std::string FileText(double value, std::string_view key, const FieldInfo& info) {
  if (info.file_scale == 1.0) return ShortestText(value);
  const double scaled = value * info.file_scale;
  for (int precision = 1; precision <= 17; ++precision) {
    char buffer[64];
    const auto end = std::to_chars(buffer, buffer + sizeof buffer, scaled, std::chars_format::general, precision).ptr;
    const std::string text(buffer, end);
    const std::optional<double> parsed = ParseNumber(text);
    if (parsed && FromFileUnits(*parsed, key, info) == value) return text;
  }
  double candidate = scaled;  // neighbours of the scaled value
  for (int step = 0; step < 4; ++step) candidate = std::nextafter(candidate, -INFINITY);
  for (int step = 0; step < 8; ++step, candidate = std::nextafter(candidate, INFINITY)) {
    if (FromFileUnits(candidate, key, info) == value) return Text17(candidate);
  }
  return Text17(scaled);
}

}  // namespace

double FromFileUnits(double file_value, std::string_view key, const FieldInfo& info) {
  if (info.file_scale == 1.0) return file_value;
  if (EndsWith(key, "_deg") && info.file_scale == 180.0 / M_PI) return file_value * M_PI / 180.0;
  return file_value / info.file_scale;
}

std::string FileUnit(std::string_view key, const FieldInfo& info) {
  if (EndsWith(key, "_deg")) return "deg";
  return info.unit;
}

GainsFile ReadGainsFile(const std::filesystem::path& path, std::string_view expected_family,
                        const Airframe* airframe) {
  YamlMap root = YamlMap::LoadFile(path, "gains file");
  if (root.Mentions("mass_kg") && !root.Mentions("controller")) {
    root.Fail("mass_kg", "a gains file (controller: pid|cascade|dclipid, then its gains)",
              "an airframe file; pass it as --airframe");
  }
  GainsFile file;
  const std::string family = root.Text("controller", kFamilies);
  if (family != "pid" && family != "cascade" && family != "dclipid") {
    root.Fail("controller", kFamilies, Quoted(family));
  }
  if (expected_family != "any" && family != expected_family) {
    root.Fail("controller", "a gains file for " + std::string(expected_family), "one for " + family);
  }
  if (const auto airframe_name = root.OptionalText("airframe", "an airframe name")) {
    if (!IsPlainName(*airframe_name)) {
      root.Fail("airframe", PlainNameExpected("the name of the airframe the gains were made for"),
                Quoted(*airframe_name));
    }
    file.airframe = *airframe_name;
  }
  file.description = root.OptionalText("description", "a text").value_or("");
  file.params = DefaultParams(family);
  std::visit(
      [&](auto& p) {
        using P = std::decay_t<decltype(p)>;
        P::VisitFields(p, [&](const std::string& key, double& value, const FieldInfo& info) {
          auto [map, last] = Parent(root, key);
          const std::string unit = FileUnit(key, info);
          value = FromFileUnits(map->Number(last, unit), key, info);
        });
        if constexpr (!std::is_same_v<P, PidControllerParams>) {  // the cascade's and DCLIPID's velocity loop
          auto [map, last] = Parent(root, kThrustFormKey);
          if (const auto text = map->OptionalText(last, kThrustFormNames)) {
            const std::optional<ThrustForm> form = ThrustFormFromName(*text);
            if (!form) map->Fail(last, kThrustFormNames, Quoted(*text));
            p.velocity.thrust_form = *form;
          }
        }
        if constexpr (std::is_same_v<P, DclipidParams>) {
          auto [map, last] = Parent(root, "hsic.preset");
          const std::string preset = map->Text(last, "canonical or paper_literal");
          if (preset == "canonical") {
            p.preset = HsicPreset::kCanonical;
          } else if (preset == "paper_literal") {
            p.preset = HsicPreset::kPaperLiteral;
          } else {
            map->Fail(last, "canonical or paper_literal", Quoted(preset));
          }
        }
      },
      file.params);
  root.RejectUnknown();
  try {
    std::visit(
        [](const auto& p) {
          using P = std::decay_t<decltype(p)>;
          if constexpr (std::is_same_v<P, DclipidParams>) {
            p.Validate();
          } else {
            ValidateFields(p);
          }
        },
        file.params);
    CheckByConstruction(file.params, airframe != nullptr ? *airframe : PlaceholderAirframe());
  } catch (const std::invalid_argument& e) {
    throw root.lines().Locate(e);
  }
  return file;
}

ControllerParams LoadGains(const std::filesystem::path& path, std::string_view expected_family,
                           const Airframe* airframe) {
  return ReadGainsFile(path, expected_family, airframe).params;
}

std::string GainsYaml(const GainsFile& file) {
  const std::string family = FamilyName(file.params);
  TreeNode root;
  std::visit(
      [&](const auto& p) {
        using P = std::decay_t<decltype(p)>;
        P::VisitFields(p, [&](const std::string& key, const double& value, const FieldInfo& info) {
          Insert(root, key, FileText(value, key, info), FileUnit(key, info));
        });
        if constexpr (!std::is_same_v<P, PidControllerParams>) {  // written only when not the default
          if (p.velocity.thrust_form != ThrustForm::kPaperEq20) {
            Insert(root, kThrustFormKey, ThrustFormName(p.velocity.thrust_form),
                   "thrust and tilt from the acceleration: paper_eq20 | px4 | ardupilot");
          }
        }
        if constexpr (std::is_same_v<P, DclipidParams>) {
          Insert(root, "hsic.preset", PresetName(p.preset), "HSIC rule table: canonical | paper_literal");
        }
      },
      file.params);
  YAML::Emitter out;
  out << YAML::Comment("quadtune gains (SI units; degrees where a key ends in _deg). Written by quadtune.")
      << YAML::Newline;
  out << YAML::BeginMap;
  out << YAML::Key << "controller" << YAML::Value << family;
  if (!file.airframe.empty()) out << YAML::Key << "airframe" << YAML::Value << file.airframe;
  if (!file.description.empty()) EmitText(out, "description", file.description);
  for (const auto& child : root.children) Emit(out, *child);
  out << YAML::EndMap;
  return ReplaceFoldedText(std::string(out.c_str()) + "\n", "description", file.description);
}

void SaveGains(const std::filesystem::path& path, const GainsFile& file, bool overwrite) {
  const std::string text = GainsYaml(file);
  OutputFile output(path, overwrite);
  output.stream() << text;
  output.Commit();
}

void SaveGains(const std::filesystem::path& path, const ControllerParams& params, bool overwrite) {
  GainsFile file;
  file.params = params;
  SaveGains(path, file, overwrite);
}

}  // namespace quadtune
