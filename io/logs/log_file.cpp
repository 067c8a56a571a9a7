#include "io/logs/log_file.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "io/logs/blackbox_csv.hpp"
#include "io/logs/dataflash.hpp"
#include "io/logs/ulog.hpp"

namespace quadtune::logs {
namespace {

constexpr std::size_t kSniffBytes = 4096;  // enough for a CSV header line of ~100 columns

/// The first bytes of `in` (consumed: the readers then read through a stream that puts them back
/// first, so that pipes work as well as files).
std::string Sniff(std::istream& in) {
  std::string bytes(kSniffBytes, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  return bytes;
}

/// A stream over `head` followed by the rest of `tail` (stdin after its first bytes were sniffed).
class PrefixedStreambuf : public std::streambuf {
 public:
  PrefixedStreambuf(std::string head, std::istream& tail) : head_(std::move(head)), tail_(tail) {
    setg(head_.data(), head_.data(), head_.data() + head_.size());
  }

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    tail_.read(buffer_, sizeof buffer_);
    const std::streamsize n = tail_.gcount();
    if (n <= 0) return traits_type::eof();
    setg(buffer_, buffer_, buffer_ + n);
    return traits_type::to_int_type(*gptr());
  }

 private:
  std::string head_;
  std::istream& tail_;
  char buffer_[1 << 16];
};

template <class Read>
auto WithLog(std::istream& raw, const std::string& name, Read&& read) {
  std::string head = Sniff(raw);
  const LogFormat format = DetectLogFormat(head);
  PrefixedStreambuf buffer(std::move(head), raw);
  std::istream in(&buffer);
  return read(format, in, name);
}

std::ifstream Open(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LogFormatError(path.string() + ": expected a readable log file, found none (cannot open it)");
  return in;
}

[[noreturn]] void Unrecognised(const std::string& name) {
  throw LogFormatError(name +
                       ": byte 0: expected a flight log (PX4 ULog .ulg, ArduPilot DataFlash .bin or a Betaflight "
                       "blackbox CSV), found none of them");
}

}  // namespace

std::string_view LogFormatName(LogFormat format) {
  switch (format) {
    case LogFormat::kUlog: return "ulog";
    case LogFormat::kDataflash: return "dataflash";
    case LogFormat::kBlackboxCsv: return "blackbox-csv";
    case LogFormat::kUnknown: break;
  }
  return "unknown";
}

LogFormat DetectLogFormat(std::string_view first_bytes) {
  if (LooksLikeUlog(first_bytes)) return LogFormat::kUlog;
  if (LooksLikeDataflash(first_bytes)) return LogFormat::kDataflash;
  // A CSV's header line may follow preamble lines (blackbox explorer's "key","value" lines): try each
  // line of what was read. Text only: a raw blackbox log (.BFL) starts with "H Product:Blackbox" lines
  // too, then binary frames; it must be decoded (blackbox_decode) first.
  if (first_bytes.find('\0') != std::string_view::npos) return LogFormat::kUnknown;
  std::size_t start = 0;
  while (start < first_bytes.size()) {
    const std::size_t end = std::min(first_bytes.find('\n', start), first_bytes.size());
    if (LooksLikeBlackboxCsv(first_bytes.substr(start, end - start))) return LogFormat::kBlackboxCsv;
    start = end + 1;
  }
  return LogFormat::kUnknown;
}

LogFormat DetectLogFileFormat(const std::filesystem::path& path) {
  std::ifstream in = Open(path);
  return DetectLogFormat(Sniff(in));
}

LogSummary ReadLogSummary(const std::filesystem::path& path) {
  std::ifstream in = Open(path);
  return ReadLogSummary(in, path.string());
}

Topic ReadLogTopic(const std::filesystem::path& path, std::string_view topic, int instance) {
  std::ifstream in = Open(path);
  return ReadLogTopic(in, path.string(), topic, instance);
}

LogSummary ReadLogSummary(std::istream& log, const std::string& file_name) {
  return WithLog(log, file_name, [](LogFormat format, std::istream& in, const std::string& name) {
    switch (format) {
      case LogFormat::kUlog: return ReadUlogSummary(in, name);
      case LogFormat::kDataflash: return ReadDataflashSummary(in, name);
      case LogFormat::kBlackboxCsv: return ReadBlackboxCsvSummary(in, name);
      case LogFormat::kUnknown: break;
    }
    Unrecognised(name);
  });
}

Topic ReadLogTopic(std::istream& log, const std::string& file_name, std::string_view topic, int instance) {
  return WithLog(log, file_name, [&](LogFormat format, std::istream& in, const std::string& name) {
    switch (format) {
      case LogFormat::kUlog: return ReadUlogTopic(in, name, topic, instance);
      case LogFormat::kDataflash: return ReadDataflashTopic(in, name, topic, instance);
      case LogFormat::kBlackboxCsv:
        if (topic != "blackbox" || instance != 0) {
          throw LogFormatError(name + ": expected topic 'blackbox' (a blackbox CSV has one), found '" +
                               std::string(topic) + ":" + std::to_string(instance) + "'");
        }
        return ReadBlackboxCsvTopic(in, name);
      case LogFormat::kUnknown: break;
    }
    Unrecognised(name);
  });
}

}  // namespace quadtune::logs
