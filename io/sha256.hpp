// SHA-256 (FIPS 180-4) of bytes and files: the run manifest records the hash of every input so that a
// run can be checked and repeated exactly. Small and self-contained (no crypto library needed).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace quadtune {

class Sha256 {
 public:
  Sha256();
  void Update(std::string_view bytes);
  /// The digest; the object must not be updated afterwards.
  [[nodiscard]] std::array<std::uint8_t, 32> Finish();

 private:
  void Block(const std::uint8_t* block);
  std::array<std::uint32_t, 8> state_;
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;
  std::uint64_t length_ = 0;  // bytes
};

/// Lower-case hex digest of `bytes`.
std::string Sha256Hex(std::string_view bytes);
/// Lower-case hex digest of the file's bytes. Throws InputError if it cannot be read.
std::string FileSha256Hex(const std::filesystem::path& path);

}  // namespace quadtune
