// Atomic output files and the JSON writer.
#include "io/output_file.hpp"

#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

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

TEST(JsonWriter, NestedValuesAndNull) {
  std::ostringstream out;
  JsonWriter j(out);
  j.BeginObject().Field("a", 1.5).Field("nan", NAN).Key("list").BeginArray().Integer(1).Number(INFINITY).String("x\"y\n");
  j.EndArray().Key("o").BeginObject().BoolField("t", true).EndObject().Key("none").Null().EndObject();
  EXPECT_EQ(out.str(), R"({"a":1.5,"nan":null,"list":[1,null,"x\"y\n"],"o":{"t":true},"none":null})");
}

}  // namespace
}  // namespace quadtune::app
