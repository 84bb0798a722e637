// SHA-256 (FIPS 180-4), for the integrity fields of site files (docs/site-format.md):
// template PNGs and model files are named by the lower-case hex of their hash.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace vantage {

using Sha256Digest = std::array<uint8_t, 32>;

// Incremental SHA-256: update() any number of times, then digest() once.
class Sha256 {
 public:
  Sha256();
  void update(const void* data, size_t size);
  void update(std::string_view bytes) { update(bytes.data(), bytes.size()); }
  // Finishes the hash. The object is spent afterwards: construct a new one for more.
  Sha256Digest digest();

 private:
  void compress(const uint8_t* block);

  std::array<uint32_t, 8> h_;
  std::array<uint8_t, 64> buffer_{};
  size_t buffered_ = 0;
  uint64_t totalBytes_ = 0;
};

Sha256Digest sha256(const void* data, size_t size);
// Lower-case hex (64 digits) of the SHA-256 of the bytes.
std::string sha256Hex(const void* data, size_t size);
std::string sha256Hex(std::string_view bytes);
std::string toHex(const Sha256Digest& digest);
// True for exactly 64 lower-case hex digits, the form site files use.
bool isSha256Hex(std::string_view text);

// Lower-case hex SHA-256 of a file's bytes, read in chunks; nullopt (and why) when it cannot
// be read.
std::optional<std::string> sha256FileHex(const std::string& path, std::string* why = nullptr);

}  // namespace vantage
