// What every fuzz target in tests/fuzz/ shares: the entry point's name, the per-input size cap, the
// error types that count as a clear refusal, and the scratch files for readers that take a path.
//
// A target is one small .cpp defining QUADTUNE_FUZZ_ENTRY(data, size) as fuzz::Run(data, size, cap,
// [](std::string_view bytes) { the reader on bytes }). With libFuzzer (QUADTUNE_FUZZ=ON, clang) it is LLVMFuzzerTestOneInput; in the ordinary build
// replay_main.cpp includes every target with QUADTUNE_FUZZ_ENTRY renamed, in one translation unit.
//
// A clear refusal is what the front end prints as one line and exits 1 or 2 on (app/cli.cpp):
// InputError, UsageError (options, not file contents, but motor_log checks a few against the file) and
// logs::LogFormatError. Anything else escaping a reader — std::bad_alloc, std::out_of_range, a
// YAML::Exception, any other exception — is a finding: it leaves the target, and libFuzzer (or the
// replay main) reports it, as it reports crashes, sanitizer errors, leaks and timeouts.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>

#include "io/input_error.hpp"
#include "io/logs/flight_log.hpp"

#ifndef QUADTUNE_FUZZ_ENTRY
#define QUADTUNE_FUZZ_ENTRY LLVMFuzzerTestOneInput
#endif

namespace quadtune::fuzz {

/// Inputs Run skipped for their size (the replay main reports them).
inline std::size_t inputs_over_cap = 0;

/// Calls `read` on the input unless it is longer than `max_bytes` (skipped: the readers' own caps on
/// real files are tested elsewhere; the fuzzer is to spend its time on shapes, not on size), swallowing
/// the clear refusals only.
template <class Read>
int Run(const std::uint8_t* data, std::size_t size, std::size_t max_bytes, Read&& read) {
  if (size > max_bytes) {
    ++inputs_over_cap;
    return 0;
  }
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    read(bytes);
  } catch (const InputError&) {
  } catch (const UsageError&) {
  } catch (const logs::LogFormatError&) {
  }
  return 0;
}

/// A call that may refuse the input clearly (for a target that tries several readings of one input).
template <class Read>
void Refusable(Read&& read) {
  try {
    read();
  } catch (const InputError&) {
  } catch (const UsageError&) {
  } catch (const logs::LogFormatError&) {
  }
}

/// This process's scratch folder (removed at exit): readers that take a path read the input from here.
inline const std::filesystem::path& ScratchDir() {
  struct Dir {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("quadtune-fuzz-" + std::to_string(::getpid()));
    Dir() { std::filesystem::create_directories(path); }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

/// `bytes` written to ScratchDir()/name (replacing the previous input); the path.
inline std::filesystem::path InputFile(std::string_view bytes, const std::string& name) {
  const std::filesystem::path path = ScratchDir() / name;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

/// Run for a flight-log reader, read as the commands read it: the summary (`read_summary(stream, name)`),
/// then up to 3 of the topics it lists with rows, each from a fresh stream (`read_topic(stream, name,
/// topic, instance)`): a topic the summary lists must be readable.
template <class ReadSummary, class ReadTopic>
int RunLog(const std::uint8_t* data, std::size_t size, const std::string& name, ReadSummary&& read_summary,
           ReadTopic&& read_topic) {
  return Run(data, size, 8 << 20, [&](std::string_view bytes) {
    const std::string text(bytes);
    std::istringstream in(text);
    const logs::LogSummary summary = read_summary(in, name);
    int topics_left = 3;
    for (const logs::TopicInfo& topic : summary.topics) {
      if (topics_left == 0) break;
      if (topic.rows == 0) continue;
      --topics_left;
      std::istringstream again(text);
      (void)read_topic(again, name, topic.name, topic.instance);
    }
  });
}

}  // namespace quadtune::fuzz
