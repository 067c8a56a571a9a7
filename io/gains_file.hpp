// Gains YAML files (configs/gains/<family>_<airframe>.yaml):
//   controller: pid|cascade|dclipid, airframe?: <name: letters, digits, . _ ->, description?: <text>,
//   then every field of that family's parameter struct, as its VisitFields lists them, with dotted keys
//   as nested maps ("velocity_pid.x.kp" → velocity_pid: {x: {kp: …}}) and values in file units
//   (value · FieldInfo::file_scale: degrees for keys ending in _deg). DCLIPID adds
//   hsic.preset: canonical|paper_literal. Every field is required; unknown keys are errors. One
//   exception: cascade and DCLIPID files may name velocity_pid.thrust_form: paper_eq20|px4|ardupilot
//   (core/velocity_loop.hpp; absent = paper_eq20, and written only when it is another form).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "core/airframe.hpp"
#include "core/parameter_space.hpp"
#include "cost/run.hpp"

namespace quadtune {

struct GainsFile {
  ControllerParams params;
  std::string airframe;     ///< name of the airframe the gains were made for; "" if not stated
  std::string description;  ///< how the gains were found
};

/// Reads and checks `path`: the fields, their ranges, and a controller built on `airframe` (loop-rate
/// ratios included; a placeholder square X when null). `expected_family` is "pid", "cascade",
/// "dclipid" or "any"; a file for another family is an error. Throws InputError.
GainsFile ReadGainsFile(const std::filesystem::path& path, std::string_view expected_family,
                        const Airframe* airframe = nullptr);
ControllerParams LoadGains(const std::filesystem::path& path, std::string_view expected_family,
                           const Airframe* airframe = nullptr);

/// The YAML text Save writes. Each number is the shortest text that loads back to the same double.
std::string GainsYaml(const GainsFile& file);
/// Writes atomically; an existing `path` is replaced only with `overwrite`. Throws InputError.
void SaveGains(const std::filesystem::path& path, const GainsFile& file, bool overwrite = false);
void SaveGains(const std::filesystem::path& path, const ControllerParams& params, bool overwrite = false);

/// File value → SI value of a field (degrees → radians as `deg * M_PI / 180.0`, the way the C++
/// defaults are written, so that "35" loads to exactly the default 35° tilt).
double FromFileUnits(double file_value, std::string_view key, const FieldInfo& info);
/// The unit a field has in the file ("deg" for _deg keys).
std::string FileUnit(std::string_view key, const FieldInfo& info);

}  // namespace quadtune
