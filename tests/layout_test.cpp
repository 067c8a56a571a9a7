// The dependency rule of the folders (docs/architecture.md "Folders"), checked on the sources: each
// folder includes only the project folders before it in
//   core → analysis → cost → optimize → io → firmware, study → report → app
// (io/logs/ includes nothing of the project but itself), and only the libraries it is allowed.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/test_data.hpp"

namespace quadtune {
namespace {

struct Violation {
  std::string file, include;
};

std::vector<Violation> IncludesOutside(const std::string& folder, const std::set<std::string>& allowed_folders,
                                       const std::set<std::string>& forbidden_headers) {
  std::vector<Violation> found;
  const std::filesystem::path root = test::SourceDir() / folder;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".hpp" && ext != ".cpp") continue;
    std::ifstream in(entry.path());
    std::string line;
    while (std::getline(in, line)) {
      // `#include "folder/…"` and `#include <header>` (no std::regex: GCC 12 warns falsely inside
      // <regex> under the sanitizers).
      const std::size_t hash = line.find_first_not_of(" \t");
      if (hash == std::string::npos || line[hash] != '#') continue;
      const std::size_t word = line.find_first_not_of(" \t", hash + 1);
      if (word == std::string::npos || line.compare(word, 7, "include") != 0) continue;
      const std::size_t open = line.find_first_not_of(" \t", word + 7);
      if (open == std::string::npos) continue;
      const std::string file = std::filesystem::relative(entry.path(), test::SourceDir()).string();
      if (line[open] == '"') {
        const std::size_t slash = line.find('/', open + 1);
        const std::string included = slash == std::string::npos ? "" : line.substr(open + 1, slash - open - 1);
        if (!included.empty() && !allowed_folders.count(included)) found.push_back({file, line});
      } else if (line[open] == '<') {
        const std::string header = line.substr(open + 1, line.find('>', open) - open - 1);
        for (const auto& prefix : forbidden_headers) {
          if (header.rfind(prefix, 0) == 0) found.push_back({file, line});
        }
      }
    }
  }
  return found;
}

std::string Describe(const std::vector<Violation>& violations) {
  std::string text;
  for (const auto& v : violations) text += v.file + ": " + v.include + "\n";
  return text;
}

// Printing and file formats belong above optimize/; the command line (Boost.Program_options) belongs to
// app/ only. Boost's header-only maths (boost/math: the beta quantiles of optimize/validation) is allowed.
const std::set<std::string> kNoFrontEnd = {"yaml-cpp", "boost/program_options", "iostream", "fstream"};
const std::set<std::string> kNoCommandLine = {"boost/program_options"};

TEST(Layout, EachFolderIncludesOnlyTheFoldersBeforeIt) {
  const std::map<std::string, std::set<std::string>> allowed = {
      {"core", {"core"}},
      {"analysis", {"core", "analysis"}},
      {"cost", {"core", "analysis", "cost"}},
      {"optimize", {"core", "analysis", "cost", "optimize"}},
      {"io", {"core", "analysis", "cost", "optimize", "io"}},
      {"firmware", {"core", "analysis", "cost", "optimize", "io", "firmware"}},
      {"study", {"core", "analysis", "cost", "optimize", "io", "study"}},
      {"report", {"core", "analysis", "cost", "optimize", "io", "study", "report"}},
      {"app", {"core", "analysis", "cost", "optimize", "io", "firmware", "study", "report", "app"}},
  };
  for (const auto& [folder, folders] : allowed) {
    const auto violations =
        IncludesOutside(folder, folders, folder == "app" ? std::set<std::string>{} : kNoCommandLine);
    EXPECT_TRUE(violations.empty()) << folder << "/ includes what it may not:\n" << Describe(violations);
  }
}

TEST(Layout, LayersBelowTheFileFormatsNeitherReadFilesNorPrint) {
  for (const std::string folder : {"core", "analysis", "cost", "optimize"}) {
    const auto violations = IncludesOutside(folder, {"core", "analysis", "cost", "optimize"}, kNoFrontEnd);
    EXPECT_TRUE(violations.empty()) << folder << "/ includes a file-format or printing header:\n"
                                    << Describe(violations);
  }
}

TEST(Layout, FlightLogReadersStandAlone) {
  // They may open files (<fstream>) but print nothing (<iostream>) and know no command line.
  const auto violations = IncludesOutside("io/logs", {"io"}, {"yaml-cpp", "boost", "iostream"});  // no Boost at all
  EXPECT_TRUE(violations.empty()) << Describe(violations);
  for (const auto& entry : std::filesystem::directory_iterator(test::SourceDir() / "io/logs")) {
    std::ifstream in(entry.path());
    std::string line;
    while (std::getline(in, line)) {
      if (line.find("#include \"io/") != std::string::npos) {
        EXPECT_NE(line.find("#include \"io/logs/"), std::string::npos) << entry.path() << ": " << line;
      }
    }
  }
}

// MPI stays in one translation unit (app/mpi_job.cpp; its header is MPI-free), so that everything else builds
// and runs the same with or without it (docs/validation.md §5).
TEST(Layout, OnlyTheMpiJobIncludesMpi) {
  for (const std::string folder :
       {"core", "analysis", "cost", "optimize", "io", "firmware", "study", "report", "app", "bench"}) {
    for (const auto& entry : std::filesystem::recursive_directory_iterator(test::SourceDir() / folder)) {
      const std::string ext = entry.path().extension().string();
      if (ext != ".hpp" && ext != ".cpp" && ext != ".h" && ext != ".c") continue;
      if (entry.path() == test::SourceDir() / "app" / "mpi_job.cpp") continue;
      std::ifstream in(entry.path());
      std::string line;
      while (std::getline(in, line)) {
        EXPECT_EQ(line.find("#include <mpi"), std::string::npos) << entry.path() << ": " << line;
      }
    }
  }
}

// Each folder's README.md names every unit in it (its table of "file | one job"), so a newcomer finds each
// file's job without opening it.
TEST(Layout, EachFoldersReadmeNamesEveryUnitInIt) {
  for (const std::string folder :
       {"core", "analysis", "cost", "optimize", "io", "io/logs", "firmware", "study", "report", "app"}) {
    const std::filesystem::path dir = test::SourceDir() / folder;
    std::ifstream in(dir / "README.md");
    ASSERT_TRUE(in) << folder << "/README.md";
    const std::string readme((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::set<std::string> stems;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      const std::string ext = entry.path().extension().string();
      if (ext == ".hpp" || ext == ".cpp" || ext == ".h" || ext == ".c") stems.insert(entry.path().stem().string());
    }
    for (const std::string& stem : stems) {
      const bool named = readme.find("`" + stem + ".") != std::string::npos ||
                         readme.find("`" + stem + "`") != std::string::npos;
      EXPECT_TRUE(named) << folder << "/README.md does not name " << stem;
    }
  }
}

}  // namespace
}  // namespace quadtune
