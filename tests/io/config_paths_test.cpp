// Where the bundled configs are found (io/config_paths.hpp): $QUADTUNE_CONFIG_DIR, else the installed
// share/quadtune/configs beside the executable, else the source tree's configs/.
#include "io/config_paths.hpp"

#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "tests/app/app_test_util.hpp"
#include "tests/test_data.hpp"

namespace quadtune {
namespace {

using std::filesystem::path;

const path kExecutable = "/opt/quadtune/bin/quadtune";
const path kInstalled = "/opt/quadtune/share/quadtune/configs";
const path kCompiledIn = "/home/me/src/quadtune/configs";

// An exists-predicate that knows only `present` and records what it was asked.
struct FakeFolders {
  explicit FakeFolders(std::vector<path> folders) : present(std::move(folders)) {}
  std::vector<path> present;
  std::vector<path> asked;
  std::function<bool(const path&)> Predicate() {
    return [this](const path& folder) {
      asked.push_back(folder);
      for (const path& p : present) {
        if (p == folder) return true;
      }
      return false;
    };
  }
};

// Sets (or unsets, with nullopt) an environment variable for one scope, then restores it.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::optional<std::string>& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value) {
      ::setenv(name, value->c_str(), 1);
    } else {
      ::unsetenv(name);
    }
  }
  ~ScopedEnv() {
    if (old_) {
      ::setenv(name_, old_->c_str(), 1);
    } else {
      ::unsetenv(name_);
    }
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(ConfigPaths, EnvironmentVariableWins) {
  FakeFolders folders({kInstalled, kCompiledIn});
  EXPECT_EQ(ResolveConfigDir("/data/my-configs", kExecutable, kCompiledIn, folders.Predicate()),
            path("/data/my-configs"));
  // Taken as given: not even checked, so a wrong value surfaces as a missing file.
  EXPECT_TRUE(folders.asked.empty());
}

TEST(ConfigPaths, InstalledConfigsBesideTheExecutableComeNext) {
  FakeFolders folders({kInstalled, kCompiledIn});
  EXPECT_EQ(ResolveConfigDir("", kExecutable, kCompiledIn, folders.Predicate()), kInstalled);
  EXPECT_EQ(folders.asked, std::vector<path>{kInstalled});
}

TEST(ConfigPaths, SourceTreeWhenNothingIsInstalled) {
  FakeFolders folders({kCompiledIn});
  EXPECT_EQ(ResolveConfigDir("", kExecutable, kCompiledIn, folders.Predicate()), kCompiledIn);
  // A build-folder binary (build/quadtune): build/../share/quadtune/configs is looked for, then the source tree.
  FakeFolders build_tree({kCompiledIn});
  EXPECT_EQ(ResolveConfigDir("", "/home/me/src/quadtune/build/quadtune", kCompiledIn, build_tree.Predicate()),
            kCompiledIn);
  EXPECT_EQ(build_tree.asked, std::vector<path>{"/home/me/src/quadtune/share/quadtune/configs"});
}

TEST(ConfigPaths, UnknownExecutableSkipsTheInstalledStep) {
  FakeFolders folders({kInstalled});
  EXPECT_EQ(ResolveConfigDir("", path(), kCompiledIn, folders.Predicate()), kCompiledIn);
  EXPECT_TRUE(folders.asked.empty());
}

TEST(ConfigPaths, MovedPrefixOnTheRealFileSystem) {
  app::test::ScratchDir dir;
  const path prefix = dir / "moved" / "prefix";
  std::filesystem::create_directories(prefix / "bin");
  const auto is_directory = [](const path& folder) { return std::filesystem::is_directory(folder); };
  EXPECT_EQ(ResolveConfigDir("", prefix / "bin" / "quadtune", kCompiledIn, is_directory), kCompiledIn);
  std::filesystem::create_directories(prefix / "share" / "quadtune" / "configs");
  EXPECT_EQ(ResolveConfigDir("", prefix / "bin" / "quadtune", kCompiledIn, is_directory),
            prefix / "share" / "quadtune" / "configs");
}

TEST(ConfigPaths, RunningExecutableIsThisTestProgram) {
  const path executable = RunningExecutablePath();
  ASSERT_FALSE(executable.empty()) << "/proc/self/exe unreadable";
  EXPECT_TRUE(executable.is_absolute()) << executable;
  EXPECT_EQ(executable.filename(), "quadtune_tests");
}

TEST(ConfigPaths, ThisBuildFindsTheSourceTreeOrTheEnvironment) {
  {
    const ScopedEnv unset("QUADTUNE_CONFIG_DIR", std::nullopt);
    EXPECT_EQ(BundledConfigDir(), test::SourceDir() / "configs");
    EXPECT_TRUE(std::filesystem::exists(DefaultAirframePath())) << DefaultAirframePath();
  }
  {
    const ScopedEnv empty("QUADTUNE_CONFIG_DIR", "");  // empty counts as unset
    EXPECT_EQ(BundledConfigDir(), test::SourceDir() / "configs");
  }
  const ScopedEnv set("QUADTUNE_CONFIG_DIR", "/data/my-configs");
  EXPECT_EQ(BundledConfigDir(), path("/data/my-configs"));
  EXPECT_EQ(BundledGainsPath("cascade", "x500"), path("/data/my-configs/gains/cascade_x500.yaml"));
}

}  // namespace
}  // namespace quadtune
