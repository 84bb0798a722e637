// What an image file says about itself before it is decoded: format, size and channels from
// the PNG IHDR chunk, the JPEG frame header or the OpenEXR header. Readers check the size
// against what they expect first, so that a file claiming a huge image is refused before a
// decoder allocates for it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace vantage {

enum class ImageFormat { kPng, kJpeg, kOpenExr };

struct ImageHeader {
  ImageFormat format = ImageFormat::kPng;
  int64_t width = 0;
  int64_t height = 0;
  int channels = 0;        // 1 grey, 2 grey + alpha, 3 colour, 4 colour + alpha (PNG palette: 3)
  int bitDepth = 0;        // bits per channel: 1-16 (PNG), 8 or 12 (JPEG), 16 or 32 (OpenEXR)
  int pngColourType = -1;  // PNG: IHDR's colour type (0 grey, 2 RGB, 3 palette, 4, 6); else -1
};

const char* imageFormatName(ImageFormat format);  // "PNG", "JPEG", "OpenEXR"
// "PNG 640x480, 8-bit grey": for messages.
std::string describeImage(const ImageHeader& header);

// How much of a file readImageFileHeader reads: a JPEG's frame header may follow large
// metadata segments (EXIF thumbnails, ICC profiles), an OpenEXR header many attributes.
inline constexpr size_t kImageHeaderPrefixBytes = size_t{4} << 20;

// The header of an image held in `bytes` (the whole file or at least its first
// kImageHeaderPrefixBytes). nullopt when the bytes are not a PNG, JPEG or OpenEXR image or
// their header is cut short or malformed, with the reason in `why`.
std::optional<ImageHeader> readImageHeader(std::string_view bytes, std::string* why = nullptr);

// The header of the image file at `path` (a regular file of at most maxFileBytes): throws
// FileReadError (util/bounded_file.h) when it cannot be read, nullopt as readImageHeader.
std::optional<ImageHeader> readImageFileHeader(const std::string& path, size_t maxFileBytes,
                                               std::string* why = nullptr);

}  // namespace vantage
