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

TEST(JsonWriter, StringsAreValidUtf8WithControlCharactersEscaped) {
  const std::string kReplacement = "\xEF\xBF\xBD";  // U+FFFD
  struct Case {
    std::string text, json;
  };
  const Case cases[] = {
      // Valid UTF-8 of every length stays as it is, up to the last scalar value U+10FFFF.
      {"a\xC3\xA9\xE2\x82\xAC\xF0\x9F\x9A\x81\xF4\x8F\xBF\xBF",
       "a\xC3\xA9\xE2\x82\xAC\xF0\x9F\x9A\x81\xF4\x8F\xBF\xBF"},
      {"\xED\x9F\xBF\xEE\x80\x80", "\xED\x9F\xBF\xEE\x80\x80"},  // U+D7FF and U+E000, either side of the surrogates
      // Lone continuation bytes: one U+FFFD each.
      {"a\x80" "b\xBF\xBF", "a" + kReplacement + "b" + kReplacement + kReplacement},
      // Overlong forms of '/' (C0 AF, E0 80 AF, F0 80 80 AF): C0 and C1 never lead, E0 and F0 refuse a low
      // second byte.
      {"\xC0\xAF", kReplacement + kReplacement},
      {"\xC1\xBF", kReplacement + kReplacement},
      {"\xE0\x80\xAF", kReplacement + kReplacement + kReplacement},
      {"\xF0\x80\x80\xAF", kReplacement + kReplacement + kReplacement + kReplacement},
      // Truncated sequences: the valid start of one becomes one U+FFFD, also at the end of the text.
      {"\xE2\x82x", kReplacement + "x"},
      {"\xF0\x9F\x9A", kReplacement},
      {"\xC3", kReplacement},
      {"\xF0\x9F\xC3\xA9", kReplacement + "\xC3\xA9"},
      // Surrogates encoded in UTF-8 (U+D800, U+DFFF; CESU-8 pairs), above U+10FFFF, and bytes that never occur.
      {"\xED\xA0\x80", kReplacement + kReplacement + kReplacement},
      {"\xED\xBF\xBF", kReplacement + kReplacement + kReplacement},
      {"\xF4\x90\x80\x80", kReplacement + kReplacement + kReplacement + kReplacement},
      {"\xF5\xFE\xFF", kReplacement + kReplacement + kReplacement},
      // Control characters are escaped; quotes and backslashes too.
      {std::string("\x01\x1F\x00\"\\\b", 6), "\\u0001\\u001f\\u0000\\\"\\\\\\u0008"},
  };
  for (const Case& c : cases) {
    std::ostringstream out;
    JsonWriter(out).String(c.text);
    EXPECT_EQ(out.str(), "\"" + c.json + "\"") << JsonQuoted(c.text);
    EXPECT_EQ(JsonQuoted(c.text), out.str());
  }
}

}  // namespace
}  // namespace quadtune::app
