// A FIFO fed a bounded number of bytes by a thread, for readers that must refuse an endless stream
// (/dev/zero, a pipe) without reading it to the end: like /dev/zero, but a test that always ends.
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <filesystem>
#include <string>
#include <thread>

#include <gtest/gtest.h>

namespace quadtune::test {

/// Makes a FIFO at `path` and writes `bytes` bytes of `fill` into it from a thread (then closes it). The
/// reader may stop early: the writer then gets EPIPE (SIGPIPE is ignored) and stops. The destructor waits
/// for the writer and removes the FIFO.
class FedFifo {
 public:
  FedFifo(std::filesystem::path path, char fill, std::size_t bytes) : path_(std::move(path)) {
    std::signal(SIGPIPE, SIG_IGN);
    EXPECT_EQ(::mkfifo(path_.c_str(), 0600), 0);
    writer_ = std::thread([this, fill, bytes] {
      const int fd = ::open(path_.c_str(), O_WRONLY);
      if (fd < 0) return;
      const std::string block(std::size_t{1} << 16, fill);
      for (std::size_t sent = 0; sent < bytes;) {
        const ssize_t n = ::write(fd, block.data(), std::min(block.size(), bytes - sent));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        sent += static_cast<std::size_t>(n);
      }
      ::close(fd);
    });
  }
  FedFifo(const FedFifo&) = delete;
  FedFifo& operator=(const FedFifo&) = delete;
  ~FedFifo() {
    writer_.join();
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }

 private:
  std::filesystem::path path_;
  std::thread writer_;
};

}  // namespace quadtune::test
