// Lines with a cap (io/line_reader.hpp): std::getline's results on ordinary text, and a clear InputError
// from every reader built on it when a stream of zeros (as /dev/zero gives, but of bounded size) has no
// line break: they used to read on until std::bad_alloc.
#include "io/line_reader.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <fcntl.h>
#include <functional>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "firmware/ardupilot_file.hpp"
#include "firmware/betaflight_file.hpp"
#include "firmware/c_file.hpp"
#include "firmware/px4_file.hpp"
#include "io/input_error.hpp"
#include "io/trajectory_csv.hpp"
#include "tests/app/app_test_util.hpp"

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

// `bytes` zero bytes through a FIFO at `path`, written by a thread, for the reader `read` (which may
// stop early: the writer then gets EPIPE and stops).
std::string ErrorOnZeros(const std::filesystem::path& path, std::size_t bytes, const std::function<void()>& read) {
  std::signal(SIGPIPE, SIG_IGN);
  EXPECT_EQ(::mkfifo(path.c_str(), 0600), 0);
  std::thread writer([&] {
    const int fd = ::open(path.c_str(), O_WRONLY);
    if (fd < 0) return;
    const std::string block(std::size_t{1} << 16, '\0');
    for (std::size_t sent = 0; sent < bytes;) {
      const ssize_t n = ::write(fd, block.data(), std::min(block.size(), bytes - sent));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      sent += static_cast<std::size_t>(n);
    }
    ::close(fd);
  });
  std::string error = "no error";
  try {
    read();
  } catch (const InputError& e) {
    error = e.what();
  }
  writer.join();
  std::filesystem::remove(path);
  return error;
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
