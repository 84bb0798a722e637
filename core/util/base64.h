// Base64 (RFC 4648 section 4, the standard alphabet with '=' padding), for the template
// PNGs embedded in site files (docs/site-format.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vantage {

std::string base64Encode(const void* data, size_t size);
std::string base64Encode(const std::vector<uint8_t>& bytes);

// Strict decoding: the length must be a multiple of 4, only the standard alphabet, '='
// only as the final one or two characters, no whitespace or line breaks, and the unused
// bits of the last group zero (so every byte string has exactly one encoding). On failure
// returns nullopt and, with `why`, what is wrong and at which character offset.
std::optional<std::vector<uint8_t>> base64Decode(std::string_view text, std::string* why = nullptr);

// The number of bytes a valid encoding of this many characters decodes to, at most.
constexpr size_t base64MaxDecodedSize(size_t encodedChars) { return encodedChars / 4 * 3; }
// The number of characters base64Encode makes of this many bytes.
constexpr size_t base64EncodedSize(size_t bytes) { return (bytes + 2) / 3 * 4; }

}  // namespace vantage
