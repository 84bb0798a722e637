#include "core/util/image_header.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "core/util/bounded_file.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

// An image encoded by OpenCV, as the bytes of its file.
std::string encoded(const cv::Mat& image, const std::string& ext) {
  std::vector<uint8_t> bytes;
  EXPECT_TRUE(cv::imencode(ext, image, bytes)) << ext;
  return std::string(bytes.begin(), bytes.end());
}

cv::Mat pattern(int width, int height, int type) {
  cv::Mat m(height, width, type);
  cv::randu(m, cv::Scalar::all(0), cv::Scalar::all(type == CV_32FC3 ? 1.0 : 255.0));
  return m;
}

// Encode, read the header back, compare with what was encoded.
TEST(ImageHeader, EncodedImagesGiveTheirSizeAndChannels) {
  struct Case {
    const char* ext;
    int width, height, type;
    ImageFormat format;
    int channels, bitDepth;
  };
  const Case cases[] = {
      {".png", 640, 480, CV_8UC1, ImageFormat::kPng, 1, 8},
      {".png", 37, 5, CV_8UC3, ImageFormat::kPng, 3, 8},
      {".png", 3, 700, CV_16UC1, ImageFormat::kPng, 1, 16},
      {".png", 20, 10, CV_8UC4, ImageFormat::kPng, 4, 8},
      {".jpg", 321, 123, CV_8UC1, ImageFormat::kJpeg, 1, 8},
      {".jpg", 1024, 512, CV_8UC3, ImageFormat::kJpeg, 3, 8},
      {".exr", 64, 32, CV_32FC3, ImageFormat::kOpenExr, 3, 32},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.ext) + " " + std::to_string(c.width) + "x" +
                 std::to_string(c.height));
    const std::string bytes = encoded(pattern(c.width, c.height, c.type), c.ext);
    std::string why;
    const std::optional<ImageHeader> h = readImageHeader(bytes, &why);
    ASSERT_TRUE(h) << why;
    EXPECT_EQ(h->format, c.format);
    EXPECT_EQ(h->width, c.width);
    EXPECT_EQ(h->height, c.height);
    EXPECT_EQ(h->channels, c.channels);
    EXPECT_EQ(h->bitDepth, c.bitDepth);
  }
  const std::optional<ImageHeader> grey = readImageHeader(encoded(pattern(4, 2, CV_8UC1), ".png"));
  ASSERT_TRUE(grey);
  EXPECT_EQ(describeImage(*grey), "PNG 4x2, 8-bit grey");
}

// A header may claim any size: it is read as claimed, for the reader to refuse before decoding.
TEST(ImageHeader, ClaimedHugeSizesAreReportedNotDecoded) {
  std::string png = encoded(pattern(8, 8, CV_8UC1), ".png");
  for (size_t at : {16, 20}) {  // IHDR width, height: 100000
    png[at] = 0, png[at + 1] = 0x01, png[at + 2] = static_cast<char>(0x86);
    png[at + 3] = static_cast<char>(0xA0);
  }
  std::optional<ImageHeader> h = readImageHeader(png);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->width, 100000);
  EXPECT_EQ(h->height, 100000);

  std::string jpeg = encoded(pattern(16, 8, CV_8UC1), ".jpg");
  const size_t sof = jpeg.find("\xFF\xC0");
  ASSERT_NE(sof, std::string::npos);
  jpeg.replace(sof + 5, 4, "\xFF\xFF\xFF\xFF");
  h = readImageHeader(jpeg);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->width, 65535);
  EXPECT_EQ(h->height, 65535);

  std::string exr = encoded(pattern(8, 4, CV_32FC3), ".exr");
  const size_t window = exr.find(std::string("dataWindow\0box2i\0", 17));
  ASSERT_NE(window, std::string::npos);
  const size_t value = window + 17 + 4;
  exr.replace(value + 8, 8, std::string("\xFF\xFF\xFF\x7F\xFF\xFF\xFF\x7F", 8));  // xMax, yMax
  h = readImageHeader(exr);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->width, 2147483648LL);
  EXPECT_EQ(h->height, 2147483648LL);
}

// Cut anywhere, or not an image: nullopt with a reason, never a read past the bytes.
TEST(ImageHeader, CutAndForeignBytesAreRefusedWithAReason) {
  for (const char* ext : {".png", ".jpg", ".exr"}) {
    const std::string bytes = encoded(pattern(16, 16, ext[1] == 'e' ? CV_32FC3 : CV_8UC1), ext);
    const std::optional<ImageHeader> whole = readImageHeader(bytes);
    ASSERT_TRUE(whole) << ext;
    size_t firstGood = bytes.size();
    for (size_t n = 0; n < bytes.size(); ++n) {
      const std::string cut = bytes.substr(0, n);  // its own allocation: ASan sees overreads
      std::string why;
      if (readImageHeader(cut, &why)) {
        firstGood = std::min(firstGood, n);
      } else {
        EXPECT_FALSE(why.empty()) << ext << " cut at " << n;
      }
    }
    EXPECT_LT(firstGood, size_t{4096}) << ext << ": the header is at the start";
  }
  std::string why;
  EXPECT_FALSE(readImageHeader("GIF89a....", &why));
  EXPECT_EQ(why, "not a PNG, JPEG or OpenEXR image (unrecognised signature)");
  EXPECT_FALSE(readImageHeader("", &why));
  EXPECT_FALSE(readImageHeader(std::string("\xFF\xD8\xFF\xD9", 4), &why));
  EXPECT_EQ(why, "JPEG without a frame header");
}

TEST(ImageHeader, FilesAreReadOnlyAsFarAsTheHeader) {
  std::string tmpl = ::testing::TempDir() + "image_header_XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
  const fs::path dir = tmpl;
  const std::string path = (dir / "frame.png").string();
  std::ofstream(path, std::ios::binary) << encoded(pattern(40, 30, CV_8UC1), ".png");
  const std::optional<ImageHeader> h = readImageFileHeader(path, 1 << 20);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->width, 40);
  EXPECT_THROW(readImageFileHeader((dir / "none.png").string(), 1 << 20), FileReadError);
  EXPECT_THROW(readImageFileHeader(dir.string(), 1 << 20), FileReadError);
  EXPECT_THROW(readImageFileHeader(path, 10), FileReadError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vantage
