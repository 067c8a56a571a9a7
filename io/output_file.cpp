#include "io/output_file.hpp"

#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/input_error.hpp"

namespace quadtune {
namespace {

// Files get the usual 0666 & ~umask (mkstemp creates them 0600).
mode_t DefaultFileMode() {
  const mode_t mask = ::umask(0);
  ::umask(mask);
  return 0666 & ~mask;
}

// A normal form without a trailing separator, so that folders compare equal.
std::filesystem::path Clean(const std::filesystem::path& folder) {
  std::filesystem::path clean = folder.lexically_normal();
  if (!clean.has_filename() && clean.has_parent_path()) clean = clean.parent_path();
  return clean;
}

// What --force may replace: a regular file. A symlink, FIFO, device or socket at the target is refused (writing
// "onto" /dev/something must not turn it into a file, nor a symlink be swapped for a copy).
void RequireReplaceable(const std::filesystem::path& target) {
  std::error_code ec;
  const auto status = std::filesystem::symlink_status(target, ec);
  if (!std::filesystem::exists(status) || std::filesystem::is_regular_file(status)) return;
  const char* kind = std::filesystem::is_symlink(status)     ? "a symbolic link"
                     : std::filesystem::is_fifo(status)       ? "a FIFO"
                     : std::filesystem::is_character_file(status) ? "a character device"
                     : std::filesystem::is_block_file(status) ? "a block device"
                     : std::filesystem::is_socket(status)     ? "a socket"
                                                              : "not a regular file";
  throw MakeInputError(target, 0, "", "a regular file to replace (--force replaces files only)", kind);
}

constexpr const char* kTempMark = ".tmp-";

// The hidden temporary of `target` for this process: .NAME.tmp-PID-XXXXXX (mkstemp fills the X).
std::string TempPattern(const std::filesystem::path& folder, const std::filesystem::path& target) {
  return (folder / ("." + target.filename().string() + kTempMark + std::to_string(::getpid()) + "-XXXXXX")).string();
}

// Temporaries of `target` left by a process that no longer runs (killed before its Commit): removed, so that a
// kill -9 leaves nothing behind after the next run. A live process's temporaries are kept.
void RemoveAbandonedTemporaries(const std::filesystem::path& folder, const std::filesystem::path& target) {
  const std::string prefix = "." + target.filename().string() + kTempMark;
  std::error_code ec;
  for (auto it = std::filesystem::directory_iterator(folder, ec); !ec && it != std::filesystem::directory_iterator();
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = name.substr(prefix.size());  // PID-XXXXXX
    const std::size_t dash = rest.find('-');
    if (dash == std::string::npos || dash == 0 || rest.size() != dash + 7) continue;
    if (rest.find_first_not_of("0123456789") != dash) continue;
    const auto pid = static_cast<pid_t>(std::stol(rest.substr(0, dash)));
    if (::kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to judge)
    std::error_code ignored;
    if (std::filesystem::is_regular_file(std::filesystem::symlink_status(it->path(), ignored))) {
      std::filesystem::remove(it->path(), ignored);
    }
  }
}

// The bytes on disk before the rename makes them visible (a power loss must not leave an empty named file).
void SyncFile(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void ThrowExists(const std::filesystem::path& target) {
  throw MakeInputError(target, 0, "", "a path that does not exist yet",
                       "an existing file (pass --force to overwrite it)");
}

OutputFile::OutputFile(std::filesystem::path target, bool overwrite)
    : target_(std::move(target)), overwrite_(overwrite) {
  std::error_code ec;
  const auto status = std::filesystem::status(target_, ec);
  if (std::filesystem::is_directory(status)) {
    throw MakeInputError(target_, 0, "", "a file name", "a folder");
  }
  if (std::filesystem::exists(std::filesystem::symlink_status(target_, ec)) && !overwrite_) ThrowExists(target_);
  RequireReplaceable(target_);
  std::filesystem::path folder = target_.parent_path();
  if (folder.empty()) folder = ".";
  if (!std::filesystem::is_directory(folder, ec)) {
    std::filesystem::path outermost = folder;  // remembered so that an abandoned output removes it
    while (outermost.has_parent_path() && !std::filesystem::exists(outermost.parent_path(), ec)) {
      outermost = outermost.parent_path();
    }
    if (!std::filesystem::create_directories(folder, ec) || ec) {
      throw MakeInputError(target_, 0, "", "a file in a folder we can create",
                           "that " + folder.string() + " cannot be created (" + ec.message() + ")");
    }
    created_folder_ = Clean(outermost);
  }
  RemoveAbandonedTemporaries(folder, target_);
  std::string pattern = TempPattern(folder, target_);
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  const int fd = ::mkstemp(buffer.data());
  if (fd < 0) {
    throw MakeInputError(target_, 0, "", "a folder we can write to", std::strerror(errno));
  }
  ::fchmod(fd, DefaultFileMode());
  ::close(fd);
  temp_ = buffer.data();
}

OutputFile::~OutputFile() {
  if (committed_) return;
  if (stream_.is_open()) stream_.close();
  std::error_code ec;
  std::filesystem::remove(temp_, ec);
  if (!created_folder_.empty()) {
    // The folders this object created, innermost first, while empty (remove() refuses the others).
    for (std::filesystem::path f = Clean(temp_.parent_path());
         f.native().size() >= created_folder_.native().size(); f = f.parent_path()) {
      if (!std::filesystem::remove(f, ec) || f == created_folder_) break;
    }
  }
}

std::ofstream& OutputFile::stream() {
  if (!stream_.is_open()) {
    stream_.open(temp_, std::ios::binary | std::ios::trunc);
    if (!stream_) throw MakeInputError(temp_, 0, "", "a writable temporary file", std::strerror(errno));
  }
  return stream_;
}

void OutputFile::Commit() {
  if (stream_.is_open()) {
    stream_.flush();
    const bool ok = static_cast<bool>(stream_);
    stream_.close();
    if (!ok || stream_.fail()) {
      throw MakeInputError(target_, 0, "", "a complete write", "a write error (disk full?)");
    }
  }
  SyncFile(temp_);
  if (overwrite_) {
    RequireReplaceable(target_);  // again: something else may have appeared there meanwhile
    if (::rename(temp_.c_str(), target_.c_str()) != 0) {
      throw MakeInputError(target_, 0, "", "a file we can write", std::strerror(errno));
    }
  } else {
    // link() fails with EEXIST instead of replacing a file that appeared since the constructor.
    if (::link(temp_.c_str(), target_.c_str()) == 0) {
      ::unlink(temp_.c_str());
    } else if (errno == EEXIST) {
      ThrowExists(target_);
    } else if (std::filesystem::exists(target_)) {
      ThrowExists(target_);
    } else if (::rename(temp_.c_str(), target_.c_str()) != 0) {  // file systems without hard links
      throw MakeInputError(target_, 0, "", "a file we can write", std::strerror(errno));
    }
  }
  committed_ = true;
  std::filesystem::path folder = target_.parent_path();
  SyncFile(folder.empty() ? std::filesystem::path(".") : folder);  // the new name itself
}

void RequireOutputFolder(const std::filesystem::path& dir) {
  std::error_code ec;
  const auto status = std::filesystem::status(dir, ec);
  if (std::filesystem::exists(status) && !std::filesystem::is_directory(status)) {
    throw MakeInputError(dir, 0, "", "a folder for the outputs (--out)", "a file");
  }
}

void RequireEmptyOutputFolder(const std::filesystem::path& dir) {
  RequireOutputFolder(dir);
  std::error_code ec;
  int entries = 0;
  for (auto it = std::filesystem::directory_iterator(dir, ec); !ec && it != std::filesystem::directory_iterator();
       it.increment(ec)) {
    ++entries;
  }
  if (entries > 0) {
    throw MakeInputError(dir, 0, "", "an empty or new folder for the outputs (--out)",
                         "one with " + std::to_string(entries) + " entries (pass --force to write into it)");
  }
}

}  // namespace quadtune
