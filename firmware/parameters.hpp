// What every `quadtune export` format shares: a list of firmware parameters with their documented ranges
// and the derivation of each value, the range policy (refuse, or clamp with --clamp), the parameters read
// back from a file saved on the vehicle (--current), the diff against them and the rollback values.
#pragma once

#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace quadtune {

enum class ParameterType { kFloat, kInt };

/// One parameter as the firmware stores it.
struct FirmwareParameter {
  std::string name{};
  double value = 0.0;  ///< in the firmware's units, as written (integers already rounded)
  ParameterType type = ParameterType::kFloat;
  double min = -INFINITY;  ///< documented range (inclusive)
  double max = INFINITY;
  std::string unit{};        ///< the firmware's unit, for comments ("" if none)
  std::string derivation{};  ///< how the value follows from the gains and the airframe (one line)
  double unrounded = NAN;    ///< the value before the firmware's integer rounding (NaN: not rounded)
};

/// The result of a conversion: the parameters in write order, and the notes every output file carries
/// in its header (the conversion with the airframe's numbers, and what the firmware cannot represent).
struct ExportPlan {
  std::string firmware;  ///< "PX4", "ArduPilot", "Betaflight", "DCLIPID C"
  std::vector<FirmwareParameter> parameters;
  std::vector<std::string> notes;
  std::vector<std::string> warnings;  ///< also printed on stderr (rounding, clamping)
};

/// Where the exported values came from, for the output file's header.
struct ExportSource {
  std::string gains_file;      ///< file name only (headers must not depend on the machine's folders)
  std::string family;          ///< "cascade", "dclipid"
  std::string gains_airframe;  ///< the airframe the gains were made for ("" if the file does not say)
  std::string airframe_file;
  std::string airframe_name;
};

/// The comment lines every output file starts with (without the comment marker): what wrote it, from
/// which files, the plan's notes, every parameter with its derivation, and the warnings.
std::vector<std::string> HeaderLines(const ExportPlan& plan, const ExportSource& source, const std::string& what,
                                     bool list_parameters = true);

/// Gains a firmware cannot hold, from the conversions and EnforceRanges, which know no file: the gains-file
/// key ("" for several), what was expected and what was found. The caller names the file (`quadtune export`
/// turns it into "GAINS.yaml: KEY: expected …, found …").
class UnrepresentableGains : public std::invalid_argument {
 public:
  UnrepresentableGains(std::string key, std::string expected, std::string found);
  [[nodiscard]] const std::string& key() const { return key_; }
  [[nodiscard]] const std::string& expected() const { return expected_; }
  [[nodiscard]] const std::string& found() const { return found_; }

 private:
  std::string key_, expected_, found_;
};

/// Applies the documented ranges: without `clamp`, throws UnrepresentableGains listing every parameter out
/// of range (name, value, range) on one line; with `clamp`, clamps them and adds a warning per parameter to
/// plan.warnings.
void EnforceRanges(ExportPlan& plan, bool clamp);

/// Parameters read from a file saved on the vehicle (--current), in file order.
struct CurrentParameter {
  std::string name;
  double value = 0.0;
  int line = 0;
};
struct CurrentFile {
  std::filesystem::path path;
  std::vector<CurrentParameter> parameters;
  std::map<std::string, std::size_t, std::less<>> index;  ///< name → position (the last one wins)
  std::optional<int> vehicle_id, component_id;            ///< PX4/QGC .params only
  int skipped_lines = 0;  ///< lines that set no parameter (a PX4 airframe file's shell lines)
  std::vector<std::string> repeated;  ///< one line per parameter set a second time (the last one wins)
  std::string source = "parameter file";  ///< or "ULog", "DataFlash log": where the values come from
  void Add(std::string name, double value, int line);
  [[nodiscard]] const CurrentParameter* Find(const std::string& name) const;
};

/// Throws InputError naming the file, the line and the parameter for the first current value of an
/// exported parameter that the firmware cannot hold (it could not have been saved from a vehicle, and
/// the rollback file would write it back): a float32 parameter's beyond ±3.4e38 or not finite, an
/// integer parameter's not a whole int32.
void CheckCurrentValues(const ExportPlan& plan, const CurrentFile& current);

/// One row of the diff between the current and the new values.
struct DiffRow {
  std::string name;
  std::optional<double> current = std::nullopt;  ///< absent: not in the current file
  double next = 0.0;
  double change_fraction = 0.0;  ///< (new − current)/|current|; ±inf when current = 0 ≠ new; NaN when
                                 ///< it has no percentage (it overflows: "changed")
  bool large = false;            ///< |change| > 30 % (or no percentage): apply in stages
};
inline constexpr double kLargeChange = 0.30;
std::vector<DiffRow> Diff(const ExportPlan& plan, const CurrentFile& current);
/// The diff as a table for people (several lines), ending in a summary line.
std::string DiffText(const std::vector<DiffRow>& rows, const std::filesystem::path& current_path,
                     const std::string& firmware);

/// `plan` with each value replaced by the current one (the parameters the current file lacks are
/// dropped and listed in a note).
ExportPlan RollbackPlan(const ExportPlan& plan, const CurrentFile& current);

/// Where the rollback file goes: beside `out`, "x.params" → "x.rollback.params".
std::filesystem::path RollbackPath(const std::filesystem::path& out);

/// The shortest decimal text (no exponent) that reads back as the same float32.
std::string Float32Text(double value);
/// A number for comments and messages: up to 6 significant digits.
std::string Short(double value);

}  // namespace quadtune

namespace quadtune {

/// The parameters a flight log (PX4 ULog, ArduPilot DataFlash) records, as the vehicle flew them at
/// the end of the log (start values with the changes made during it): what `export --current` diffs
/// against. Throws InputError naming the file when it is not such a log or holds no parameters.
CurrentFile ReadCurrentFromLog(const std::filesystem::path& path);

}  // namespace quadtune
