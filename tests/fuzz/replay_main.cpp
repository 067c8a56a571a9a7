// The fuzz targets without libFuzzer, for the ordinary build: `quadtune_fuzz_replay TARGET PATH…` runs
// TARGET's entry point on every file given (a folder: every file under it, in name order) and fails on
// the first input that makes something other than a clear refusal escape (fuzz_target.hpp). ctest runs
// it on tests/fuzz/regressions/TARGET and tests/fuzz/seeds/TARGET (tests/fuzz/CMakeLists.txt). Every
// target is included here, its entry point renamed, so that the ordinary build compiles one file.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>
#include <iterator>
#include <map>
#include <vector>

#define QUADTUNE_FUZZ_ENTRY FuzzAirframeFile
#include "tests/fuzz/fuzz_airframe_file.cpp"
#undef QUADTUNE_FUZZ_ENTRY
#define QUADTUNE_FUZZ_ENTRY FuzzGainsFile
#include "tests/fuzz/fuzz_gains_file.cpp"
#undef QUADTUNE_FUZZ_ENTRY
#define QUADTUNE_FUZZ_ENTRY FuzzProblemFile
#include "tests/fuzz/fuzz_problem_file.cpp"
#undef QUADTUNE_FUZZ_ENTRY
#define QUADTUNE_FUZZ_ENTRY FuzzMotorLog
#include "tests/fuzz/fuzz_motor_log.cpp"
#undef QUADTUNE_FUZZ_ENTRY
#define QUADTUNE_FUZZ_ENTRY FuzzTrajectoryCsv
#include "tests/fuzz/fuzz_trajectory_csv.cpp"
#undef QUADTUNE_FUZZ_ENTRY
#define QUADTUNE_FUZZ_ENTRY FuzzCheckpoint
#include "tests/fuzz/fuzz_checkpoint.cpp"
#undef QUADTUNE_FUZZ_ENTRY
#define QUADTUNE_FUZZ_ENTRY FuzzPx4File
#include "tests/fuzz/fuzz_px4_file.cpp"
#undef QUADTUNE_FUZZ_ENTRY
#define QUADTUNE_FUZZ_ENTRY FuzzArdupilotFile
#include "tests/fuzz/fuzz_ardupilot_file.cpp"
#undef QUADTUNE_FUZZ_ENTRY
#define QUADTUNE_FUZZ_ENTRY FuzzBetaflightFile
#include "tests/fuzz/fuzz_betaflight_file.cpp"
#undef QUADTUNE_FUZZ_ENTRY
#define QUADTUNE_FUZZ_ENTRY FuzzCFile
#include "tests/fuzz/fuzz_c_file.cpp"
#undef QUADTUNE_FUZZ_ENTRY
#define QUADTUNE_FUZZ_ENTRY FuzzParamScript
#include "tests/fuzz/fuzz_param_script.cpp"
#undef QUADTUNE_FUZZ_ENTRY
#define QUADTUNE_FUZZ_ENTRY FuzzUlog
#include "tests/fuzz/fuzz_ulog.cpp"
#undef QUADTUNE_FUZZ_ENTRY
#define QUADTUNE_FUZZ_ENTRY FuzzDataflash
#include "tests/fuzz/fuzz_dataflash.cpp"
#undef QUADTUNE_FUZZ_ENTRY
#define QUADTUNE_FUZZ_ENTRY FuzzBlackboxCsv
#include "tests/fuzz/fuzz_blackbox_csv.cpp"
#undef QUADTUNE_FUZZ_ENTRY
#define QUADTUNE_FUZZ_ENTRY FuzzLogFile
#include "tests/fuzz/fuzz_log_file.cpp"
#undef QUADTUNE_FUZZ_ENTRY
#define QUADTUNE_FUZZ_ENTRY FuzzLogVehicle
#include "tests/fuzz/fuzz_log_vehicle.cpp"
#undef QUADTUNE_FUZZ_ENTRY

namespace {

using Entry = int (*)(const std::uint8_t*, std::size_t);

const std::map<std::string, Entry, std::less<>> kTargets = {
    {"airframe_file", FuzzAirframeFile},
    {"gains_file", FuzzGainsFile},
    {"problem_file", FuzzProblemFile},
    {"motor_log", FuzzMotorLog},
    {"trajectory_csv", FuzzTrajectoryCsv},
    {"checkpoint", FuzzCheckpoint},
    {"px4_file", FuzzPx4File},
    {"ardupilot_file", FuzzArdupilotFile},
    {"betaflight_file", FuzzBetaflightFile},
    {"c_file", FuzzCFile},
    {"param_script", FuzzParamScript},
    {"ulog", FuzzUlog},
    {"dataflash", FuzzDataflash},
    {"blackbox_csv", FuzzBlackboxCsv},
    {"log_file", FuzzLogFile},
    {"log_vehicle", FuzzLogVehicle},
};

std::vector<std::filesystem::path> FilesUnder(const std::filesystem::path& given) {
  std::vector<std::filesystem::path> files;
  if (std::filesystem::is_directory(given)) {
    for (const auto& entry : std::filesystem::recursive_directory_iterator(given)) {
      if (entry.is_regular_file()) files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
  } else {
    files.push_back(given);
  }
  return files;
}

}  // namespace

int main(int argc, char** argv) {
  const auto target = argc >= 2 ? kTargets.find(std::string_view(argv[1])) : kTargets.end();
  if (target == kTargets.end()) {
    std::cerr << "usage: quadtune_fuzz_replay TARGET FILE_OR_FOLDER...; TARGET is one of";
    for (const auto& known : kTargets) std::cerr << " " << known.first;
    std::cerr << "\n";
    return 2;
  }
  int inputs = 0;
  for (int a = 2; a < argc; ++a) {
    for (const std::filesystem::path& file : FilesUnder(argv[a])) {
      std::ifstream in(file, std::ios::binary);
      if (!in) {
        std::cerr << file.string() << ": cannot be read\n";
        return 1;
      }
      const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      try {
        target->second(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      } catch (const std::exception& e) {
        std::cerr << file.string() << ": " << target->first << ": an exception that is no clear refusal escaped: "
                  << quadtune::OneLine(e.what()) << "\n";
        return 1;
      } catch (...) {
        std::cerr << file.string() << ": " << target->first << ": a non-std exception escaped\n";
        return 1;
      }
      ++inputs;
    }
  }
  std::cout << target->first << ": " << inputs << " inputs replayed, each read or refused clearly ("
            << quadtune::fuzz::inputs_over_cap << " of them skipped: longer than the target's cap)\n";
  return 0;
}
