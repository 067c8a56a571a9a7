// checkpoint.csv of `quadtune tune`: a resumed run reads back exactly what was recorded, and refuses a
// row that no evaluation can have written (a parameter or a cost that is not finite; a constraint of
// NaN or +inf), naming the file, the line and the column, since the search would trust it.
#include "io/checkpoint.hpp"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "io/input_error.hpp"
#include "tests/app/app_test_util.hpp"

namespace quadtune::app {
namespace {

using test::ReadFile;
using test::Replace;
using test::ScratchDir;
using test::WriteFile;

const std::vector<std::string> kNames = {"a", "b"};

// A checkpoint of two evaluations: a met limit that is off (-inf) and a violated one.
std::filesystem::path Recorded(const ScratchDir& dir) {
  const std::filesystem::path path = dir / "checkpoint.csv";
  Checkpoint checkpoint(path, Checkpoint::Mode::kCreate, "f00d", kNames);
  checkpoint.Record(Eigen::Vector2d(0.5, 2.0), {1.25, {-INFINITY, -0.5}});
  checkpoint.Record(Eigen::Vector2d(0.75, 3.0), {2e12, {4.0, 0.125}});
  return path;
}

TEST(Checkpoint, ResumeReadsBackEveryRecordedEvaluation) {
  ScratchDir dir;
  const std::filesystem::path path = Recorded(dir);
  EXPECT_EQ(ReadFile(path), "# quadtune tune checkpoint v1 fingerprint=f00d\na,b,cost,g\n0.5,2,1.25,-inf,-0.5\n"
                            "0.75,3,2e+12,4,0.125\n");
  const Checkpoint resumed(path, Checkpoint::Mode::kResume, "f00d", kNames);
  EXPECT_EQ(resumed.resumed(), 2);
  const std::optional<StoredEvaluation> first = resumed.Find(Eigen::Vector2d(0.5, 2.0));
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->cost, 1.25);
  EXPECT_EQ(first->constraints, (std::vector<double>{-INFINITY, -0.5}));
  EXPECT_EQ(resumed.Find(Eigen::Vector2d(0.75, 3.0))->cost, 2e12);
  EXPECT_FALSE(resumed.Find(Eigen::Vector2d(0.5, 3.0)).has_value());
}

// The ranks but 0 of an MPI tune: they read the file rank 0 writes, never touch it, and keep what they
// record in memory, so that every rank answers the same points from the checkpoint.
TEST(Checkpoint, OneThatDoesNotWriteReadsTheRowsLeavesTheFileAndKeepsRecordsInMemory) {
  ScratchDir dir;
  const std::filesystem::path path = Recorded(dir);
  WriteFile(path, ReadFile(path) + "0.9,4,7");  // a row cut short by a kill: not read, and left in place
  const std::string before = ReadFile(path);
  Checkpoint mirror(path, Checkpoint::Mode::kResume, "f00d", kNames, false);
  EXPECT_EQ(mirror.resumed(), 2);
  mirror.Record(Eigen::Vector2d(0.1, 0.2), {3.0, {}});
  EXPECT_EQ(mirror.Find(Eigen::Vector2d(0.1, 0.2))->cost, 3.0);
  EXPECT_EQ(ReadFile(path), before);
  // The writer reads the same rows (the same digest), then cuts the partial row off.
  const Checkpoint writer(path, Checkpoint::Mode::kResume, "f00d", kNames);
  EXPECT_EQ(writer.resumed_sha256(), mirror.resumed_sha256());
  EXPECT_EQ(writer.resumed_sha256().size(), 64u);
  EXPECT_NE(ReadFile(path), before);
  // A fresh run's mirror creates nothing.
  Checkpoint fresh(dir / "none.csv", Checkpoint::Mode::kCreate, "f00d", kNames, false);
  fresh.Record(Eigen::Vector2d(0.5, 2.0), {1.0, {}});
  EXPECT_TRUE(fresh.Find(Eigen::Vector2d(0.5, 2.0)).has_value());
  EXPECT_FALSE(std::filesystem::exists(dir / "none.csv"));
}

TEST(Checkpoint, ResumeRefusesCellsNoEvaluationWrites) {
  struct Case {
    std::string row;       // replaces the first evaluation "0.5,2,1.25,-inf,-0.5"
    std::string location;  // ":LINE:COLUMN: KEY: expected …"
    std::string found;
  };
  const Case cases[] = {
      {"0.5,2,-inf,-inf,-0.5", ":3:7: cost: expected a finite cost", "found '-inf'"},
      {"0.5,2,inf,-inf,-0.5", ":3:7: cost: expected a finite cost", "found 'inf'"},
      {"0.5,2,nan,-inf,-0.5", ":3:7: cost: expected a finite cost", "found 'nan'"},
      {"nan,2,1.25,-inf,-0.5", ":3:1: a: expected a finite parameter value", "found 'nan'"},
      {"0.5,-inf,1.25,-inf,-0.5", ":3:5: b: expected a finite parameter value", "found '-inf'"},
      {"0.5,2,1.25,nan,-0.5", ":3:12: g: expected a finite constraint value or -inf", "found 'nan'"},
      {"0.5,2,1.25,-inf,inf", ":3:17: g: expected a finite constraint value or -inf", "found 'inf'"},
  };
  for (const Case& c : cases) {
    ScratchDir dir;
    const std::filesystem::path path = Recorded(dir);
    WriteFile(path, Replace(ReadFile(path), "0.5,2,1.25,-inf,-0.5", c.row));
    try {
      const Checkpoint resumed(path, Checkpoint::Mode::kResume, "f00d", kNames);
      ADD_FAILURE() << c.row << ": resumed " << resumed.resumed() << " rows";
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind(path.string() + c.location, 0), 0u) << message;
      EXPECT_NE(message.find(c.found), std::string::npos) << message;
      EXPECT_ONE_LINE(message);
    }
  }
}

TEST(Checkpoint, AnExtraColumnIsNamed) {  // the headers are long: the first differing column is said
  ScratchDir dir;
  const std::filesystem::path path = Recorded(dir);
  WriteFile(path, Replace(ReadFile(path), "a,b,cost,g\n", "a,b,cost,g,extra\n"));
  try {
    const Checkpoint c(path, Checkpoint::Mode::kResume, "f00d", kNames);
    ADD_FAILURE() << "an extra column resumed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":2: column 5: expected no more columns"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("found 'extra'"), std::string::npos) << e.what();
  }
}

// A directory or a file whose line ends an editor changed is said to be that, not "a checkpoint of
// other inputs" or "found ''".
TEST(Checkpoint, ResumeNamesADirectoryAndCrlfLineEnds) {
  ScratchDir dir;
  std::filesystem::create_directories(dir / "folder.csv");
  try {
    const Checkpoint c(dir / "folder.csv", Checkpoint::Mode::kResume, "f00d", kNames);
    ADD_FAILURE() << "a directory resumed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("found a directory"), std::string::npos) << e.what();
  }
  const std::filesystem::path path = Recorded(dir);
  std::string crlf;
  for (const char c : ReadFile(path)) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  WriteFile(path, crlf);
  try {
    const Checkpoint c(path, Checkpoint::Mode::kResume, "f00d", kNames);
    ADD_FAILURE() << "a CRLF checkpoint resumed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":1: expected a checkpoint with the LF line ends tune writes, found CRLF"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace quadtune::app
