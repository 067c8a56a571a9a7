// `quadtune --version`: the version of the root CMakeLists.txt's project() and, when the build was
// configured in a git checkout, its git describe.
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "io/manifest.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/test_data.hpp"

namespace quadtune::app {
namespace {

using test::Cli;

// Read from the source rather than from the build, so the test checks what the build passed on.
std::string ProjectVersionInCMakeLists() {
  std::ifstream in(quadtune::test::SourceDir() / "CMakeLists.txt");
  std::stringstream text;
  text << in.rdbuf();
  const std::string cmake = text.str();
  // No std::regex: GCC 12 warns falsely inside <regex> under the sanitizers (-Wmaybe-uninitialized).
  const std::string key = "project(quadtune VERSION ";
  const std::size_t at = cmake.find(key);
  if (at == std::string::npos) return "";
  const std::size_t start = at + key.size();
  const std::size_t end = cmake.find_first_not_of("0123456789.", start);
  return cmake.substr(start, end - start);
}

TEST(Version, PrintsTheProjectVersion) {
  const std::string version = ProjectVersionInCMakeLists();
  ASSERT_FALSE(version.empty()) << "no project(quadtune VERSION …) in the root CMakeLists.txt";
  EXPECT_EQ(QuadtuneVersion(), version);
  const auto run = Cli({"--version"});
  EXPECT_EQ(run.code, kExitOk);
  EXPECT_EQ(run.err, "");
  EXPECT_EQ(test::CountLines(run.out), 1) << run.out;
  EXPECT_TRUE(run.out.starts_with("quadtune " + version + "\n") || run.out.starts_with("quadtune " + version + " "))
      << run.out;
}

TEST(Version, NamesTheGitDescribeWhenKnown) {
  const std::string expected = "quadtune " + QuadtuneVersion() +
                               (GitDescribe() == "unknown" ? std::string() : " (git " + GitDescribe() + ")") + "\n";
  EXPECT_EQ(Cli({"--version"}).out, expected);
}

}  // namespace
}  // namespace quadtune::app
