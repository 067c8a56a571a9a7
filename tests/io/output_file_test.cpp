// Atomic output files and the JSON writer.
#include "io/output_file.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "io/input_error.hpp"
#include "io/json_writer.hpp"
#include "tests/app/app_test_util.hpp"

namespace quadtune::app {
namespace {

using test::ReadFile;
using test::ScratchDir;
using test::WriteFile;

TEST(OutputFile, AppearsOnlyOnCommit) {
  ScratchDir dir;
  {
    OutputFile file(dir / "out.csv", false);
    file.stream() << "a,b\n";
    EXPECT_FALSE(std::filesystem::exists(dir / "out.csv"));
    EXPECT_EQ(dir.Entries().size(), 1u);  // the hidden temporary file
    file.Commit();
  }
  EXPECT_EQ(ReadFile(dir / "out.csv"), "a,b\n");
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"out.csv"});
}

TEST(OutputFile, AbandonedFileLeavesNothing) {
  ScratchDir dir;
  {
    OutputFile file(dir / "out.csv", false);
    file.stream() << "half a file";
  }
  EXPECT_TRUE(dir.Entries().empty());
}

TEST(OutputFile, NeverOverwritesWithoutForce) {
  ScratchDir dir;
  WriteFile(dir / "out.csv", "old\n");
  try {
    OutputFile file(dir / "out.csv", false);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "out.csv").string() +
                                         ": expected a path that does not exist yet, found an existing file (pass "
                                         "--force to overwrite it)");
  }
  EXPECT_EQ(ReadFile(dir / "out.csv"), "old\n");
  {
    OutputFile file(dir / "out.csv", true);
    file.stream() << "new\n";
    file.Commit();
  }
  EXPECT_EQ(ReadFile(dir / "out.csv"), "new\n");
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"out.csv"});
}

TEST(OutputFile, AFileThatAppearsMeanwhileIsKept) {
  ScratchDir dir;
  OutputFile file(dir / "out.csv", false);
  file.stream() << "mine\n";
  WriteFile(dir / "out.csv", "theirs\n");
  EXPECT_THROW(file.Commit(), InputError);
  EXPECT_EQ(ReadFile(dir / "out.csv"), "theirs\n");
}

TEST(OutputFile, CreatesMissingFoldersAndRemovesThemIfAbandoned) {
  ScratchDir dir;
  {
    OutputFile file(dir / "new/sub/out.csv", false);
    file.stream() << "x\n";
    EXPECT_TRUE(std::filesystem::is_directory(dir / "new/sub"));
  }
  EXPECT_TRUE(dir.Entries().empty());
  {
    OutputFile file(dir / "new/sub/out.csv", false);
    file.stream() << "x\n";
    file.Commit();
  }
  EXPECT_EQ(ReadFile(dir / "new/sub/out.csv"), "x\n");
}

TEST(OutputFile, ImpossibleTargets) {
  ScratchDir dir;
  WriteFile(dir / "plain", "a file\n");
  EXPECT_THROW(OutputFile(dir / "plain/out.csv", true), InputError);  // a file is not a folder
  EXPECT_THROW(OutputFile(dir.path(), true), InputError);             // a folder is not a file
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"plain"});
}

// --force replaces regular files only: a symlink, a FIFO or a device stays what it is (a write "onto" /dev/null
// once turned it into a file).
TEST(OutputFile, ForceReplacesOnlyRegularFiles) {
  ScratchDir dir;
  WriteFile(dir / "real.csv", "kept\n");
  std::filesystem::create_symlink(dir / "real.csv", dir / "link.csv");
  ASSERT_EQ(::mkfifo((dir / "fifo.csv").c_str(), 0600), 0);
  auto message = [](const std::filesystem::path& target) {
    try {
      OutputFile f(target, true);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(dir / "link.csv").find("expected a regular file to replace"), std::string::npos);
  EXPECT_NE(message(dir / "link.csv").find("a symbolic link"), std::string::npos);
  EXPECT_NE(message(dir / "fifo.csv").find("a FIFO"), std::string::npos);
  EXPECT_NE(message("/dev/null").find("a character device"), std::string::npos);
  EXPECT_TRUE(std::filesystem::is_symlink(std::filesystem::symlink_status(dir / "link.csv")));
  EXPECT_TRUE(std::filesystem::is_fifo(dir / "fifo.csv"));
  EXPECT_EQ(ReadFile(dir / "real.csv"), "kept\n");
  EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"fifo.csv", "link.csv", "real.csv"}));  // no temporaries
}

// A run killed before its Commit leaves its hidden temporary; the next run that writes the same target removes
// it, and keeps those of a process that still runs.
TEST(OutputFile, TemporariesOfAKilledRunAreRemovedByTheNext) {
  ScratchDir dir;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(0);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);  // a pid that no longer runs
  const std::string dead = ".out.csv.tmp-" + std::to_string(child) + "-a1b2c3";
  const std::string alive = ".out.csv.tmp-" + std::to_string(::getpid()) + "-d4e5f6";
  WriteFile(dir / dead, "half");
  WriteFile(dir / alive, "in use");
  WriteFile(dir / ".other.csv.tmp-1-zzzzzz", "another target's");
  {
    OutputFile file(dir / "out.csv", false);
    file.stream() << "a\n";
    file.Commit();
  }
  const std::vector<std::string> entries = dir.Entries();
  EXPECT_EQ(std::count(entries.begin(), entries.end(), dead), 0);
  EXPECT_EQ(std::count(entries.begin(), entries.end(), alive), 1);
  EXPECT_EQ(std::count(entries.begin(), entries.end(), ".other.csv.tmp-1-zzzzzz"), 1);
  EXPECT_EQ(ReadFile(dir / "out.csv"), "a\n");
}

TEST(JsonWriter, NestedValuesAndNull) {
  std::ostringstream out;
  JsonWriter j(out);
  j.BeginObject().Field("a", 1.5).Field("nan", NAN).Key("list").BeginArray().Integer(1).Number(INFINITY).String("x\"y\n");
  j.EndArray().Key("o").BeginObject().BoolField("t", true).EndObject().Key("none").Null().EndObject();
  EXPECT_EQ(out.str(), R"({"a":1.5,"nan":null,"list":[1,null,"x\"y\n"],"o":{"t":true},"none":null})");
}

}  // namespace
}  // namespace quadtune::app
