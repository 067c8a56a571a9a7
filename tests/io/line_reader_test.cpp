// Lines with a cap (io/line_reader.hpp): std::getline's results on ordinary text, and a clear InputError
// from every reader built on it when a stream of zeros (as /dev/zero gives, but of bounded size) has no
// line break, instead of reading on until std::bad_alloc.
#include "io/line_reader.hpp"

#include <functional>
#include <sstream>

#include <gtest/gtest.h>

#include "firmware/ardupilot_file.hpp"
#include "firmware/betaflight_file.hpp"
#include "firmware/c_file.hpp"
#include "firmware/px4_file.hpp"
#include "io/input_error.hpp"
#include "io/trajectory_csv.hpp"
#include "tests/app/app_test_util.hpp"
#include "tests/io/fed_fifo.hpp"

namespace quadtune {
namespace {

TEST(LineReader, GivesWhatStdGetlineGives) {
  for (const std::string text : {"", "a", "a\n", "a\nb", "\n\nc\r\n", "x\n\n"}) {
    std::istringstream ours(text), theirs(text);
    std::string line, expected;
    for (int n = 1;; ++n) {
      const bool got = GetLine(ours, line, "f", n);
      const bool want = static_cast<bool>(std::getline(theirs, expected));
      ASSERT_EQ(got, want) << "text '" << text << "', line " << n;
      EXPECT_EQ(ours.eof(), theirs.eof());
      if (!got) break;
      EXPECT_EQ(line, expected);
    }
  }
}

// A UTF-8 byte-order mark (Excel's CSV UTF-8) is dropped: kept, it would become part of the first header or
// parameter name ("expected a column named t_s, found the header '\xEF\xBB\xBFt_s,…'").
TEST(LineReader, TheFirstLineLosesAByteOrderMark) {
  std::istringstream in("\xEF\xBB\xBF" "t_s,x\n\xEF\xBB\xBF" "kept\n");
  std::string line;
  ASSERT_TRUE(GetLine(in, line, "f", 1));
  EXPECT_EQ(line, "t_s,x");
  ASSERT_TRUE(GetLine(in, line, "f", 2));
  EXPECT_EQ(line, "\xEF\xBB\xBF" "kept");  // only the file's first bytes are a mark
  app::test::ScratchDir dir;
  const auto params = app::test::WriteFile(dir / "bom.params", "\xEF\xBB\xBF" "1\t1\tMC_ROLLRATE_P\t0.15\t9\n");
  const CurrentFile current = ReadPx4Current(params);
  ASSERT_EQ(current.parameters.size(), 1u);
  EXPECT_EQ(current.parameters[0].name, "MC_ROLLRATE_P");
}

TEST(LineReader, ALineOverTheCapIsAnInputErrorNamingFileAndLine) {
  std::istringstream in("short\n" + std::string(100, 'x') + "\n");
  std::string line;
  EXPECT_TRUE(GetLine(in, line, "file.txt", 1, 100));
  EXPECT_TRUE(GetLine(in, line, "file.txt", 2, 100));  // exactly the cap
  std::istringstream longer(std::string(101, 'x'));
  try {
    (void)GetLine(longer, line, "file.txt", 7, 100);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "file.txt:7: expected a line of at most 100 bytes, found a longer one (binary data, or a "
                           "file without line breaks?)");
  }
  EXPECT_EQ(kMaxLineBytes, std::size_t{1} << 20);
}

// The InputError of `read` on `bytes` zero bytes through a FIFO at `path`.
std::string ErrorOnZeros(const std::filesystem::path& path, std::size_t bytes, const std::function<void()>& read) {
  const test::FedFifo fifo(path, '\0', bytes);
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(LineReader, ReadersRefuseAStreamOfZeros) {
  app::test::ScratchDir dir;
  const std::filesystem::path zeros = dir / "zeros";
  const std::size_t bytes = std::size_t{8} << 20;  // 8 MiB: past the cap, far from /dev/zero's forever
  const std::string expected = zeros.string() + ":1: expected a line of at most 1 MiB, found a longer one (binary "
                                                 "data, or a file without line breaks?)";
  EXPECT_EQ(ErrorOnZeros(zeros, bytes, [&] { (void)ReadCommandCsv(zeros); }), expected);
  EXPECT_EQ(ErrorOnZeros(zeros, bytes, [&] { (void)ReadPx4Current(zeros); }), expected);
  EXPECT_EQ(ErrorOnZeros(zeros, bytes, [&] { (void)ReadArduPilotCurrent(zeros); }), expected);
  EXPECT_EQ(ErrorOnZeros(zeros, bytes, [&] { (void)ReadBetaflightCurrent(zeros, 0); }), expected);
  EXPECT_EQ(ErrorOnZeros(zeros, bytes, [&] { (void)ReadCCurrent(zeros); }), expected);
}

}  // namespace
}  // namespace quadtune
