#include "core/sensor/panorama.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>
#include <vector>

#include "tests/core/test_random.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kCityPath = std::string(VANTAGE_DATA_DIR) + "/city.exr";

// A folder of this test's own for the files it writes, removed afterwards.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name)
      : path_(
            fs::temp_directory_path() /
            ("vantage_panorama_test_" + std::to_string(static_cast<long>(getpid())) + "_" + name)) {
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string path() const { return path_.string(); }

 private:
  fs::path path_;
};

// The message of the PanoramaError that f throws (fails the test if it throws nothing).
template <typename F>
std::string panoramaErrorOf(F f) {
  try {
    f();
  } catch (const PanoramaError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no PanoramaError thrown";
  return "";
}

std::shared_ptr<const Panorama> share(Panorama p) {
  return std::make_shared<const Panorama>(std::move(p));
}

// Smooth texture that is periodic in azimuth: sines with whole numbers of periods across.
cv::Mat periodicTexture(int height, unsigned seed) {
  test::Random rnd(seed);
  const int width = 2 * height;
  cv::Mat img(height, width, CV_8UC1);
  std::vector<std::array<double, 4>> waves;
  for (int k = 0; k < 12; ++k)
    waves.push_back({std::floor(rnd.uniform(1, 40)), rnd.uniform(-20, 20), rnd.uniform(0, 6.3),
                     rnd.uniform(5, 15)});
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      double value = 128;
      for (const auto& w : waves)
        value += w[3] * std::sin(2 * kPi * (w[0] * x / width + w[1] * y / height) + w[2]);
      img.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(value);
    }
  return img;
}

// Camera-frame rays of every pixel of a camera, row-major, from the camera model.
std::vector<Vec3> pixelRays(const CameraIntrinsics& intrinsics) {
  const PinholeCamera pinhole(intrinsics);
  std::vector<Vec3> rays;
  for (int y = 0; y < intrinsics.height; ++y)
    for (int x = 0; x < intrinsics.width; ++x) rays.push_back(pinhole.backProject(Vec2(x, y)));
  return rays;
}

// Largest distance between the map render() samples and the exact map computed here from
// the camera model (`rays`, from pixelRays) and pixelFromDirection, u compared modulo the
// panorama's width.
double worstMapErrorPx(const PanoramaCamera& camera, const std::vector<Vec3>& rays,
                       const Mat3& R_VW) {
  const cv::Mat& level = camera.panorama().level(camera.pyramidLevel());
  const cv::Mat map = camera.sampleMap(R_VW);
  EXPECT_EQ(map.type(), CV_32FC2);
  EXPECT_EQ(map.size(), cv::Size(camera.intrinsics().width, camera.intrinsics().height));
  const Mat3 R_WV = R_VW.transpose();
  double worst = 0, uMin = 0, uMax = 0;
  for (int y = 0; y < map.rows; ++y)
    for (int x = 0; x < map.cols; ++x) {
      const Vec3& ray = rays[static_cast<size_t>(y) * map.cols + x];
      const Vec2 exact = Panorama::pixelFromDirection(R_WV * ray, level.cols, level.rows);
      const cv::Vec2f got = map.at<cv::Vec2f>(y, x);
      uMin = std::min(uMin, static_cast<double>(got[0]));
      uMax = std::max(uMax, static_cast<double>(got[0]));
      double du = got[0] - exact.x();
      du -= level.cols * std::round(du / level.cols);
      worst = std::max({worst, std::abs(du), std::abs(got[1] - exact.y())});
    }
  EXPECT_GE(uMin, -0.5 - 1e-3);  // to float rounding
  EXPECT_LE(uMax, level.cols - 0.5 + 1e-3);
  return worst;
}

// Intensity-weighted centroid of an image (u, v in pixels).
Vec2 centroid(const cv::Mat& img) {
  const cv::Moments m = cv::moments(img);
  return Vec2(m.m10 / m.m00, m.m01 / m.m00);
}

// Declared first so that, run on its own or first, it loads EXR with the variable unset;
// if an EXR was read earlier in this process OpenCV has cached the setting and this
// proves nothing, but cannot fail for that.
TEST(Panorama, LoadsExrWithoutTheEnvironmentVariable) {
  unsetenv("OPENCV_IO_ENABLE_OPENEXR");
  const Panorama city = Panorama::load(kCityPath);
  EXPECT_EQ(city.width(), 1024);
}

TEST(Panorama, PixelFromDirectionKnownAnswers) {
  const int w = 1024, h = 512;
  auto px = [&](double x, double y, double z) {
    return Panorama::pixelFromDirection(Vec3(x, y, z), w, h);
  };
  EXPECT_TRUE(px(0, 0, -1).isApprox(Vec2(511.5, 255.5)));  // azimuth 0 is the centre
  EXPECT_TRUE(px(0, 0, -7).isApprox(Vec2(511.5, 255.5)));  // any length
  EXPECT_TRUE(px(-1, 0, 0).isApprox(Vec2(255.5, 255.5)));  // left: azimuth +90, to the left
  EXPECT_TRUE(px(1, 0, 0).isApprox(Vec2(767.5, 255.5)));   // right: azimuth -90
  EXPECT_NEAR(px(0, 0, 1).x(), -0.5, 1e-12);               // behind: azimuth 180, the seam
  EXPECT_NEAR(px(-0.0, 0, 1).x(), -0.5, 1e-12);            // both zeros: still column -0.5
  EXPECT_NEAR(px(0, 1, 0).y(), -0.5, 1e-12);               // zenith: top edge
  EXPECT_NEAR(px(0, -1, 0).y(), 511.5, 1e-12);             // nadir: bottom edge
  EXPECT_TRUE(px(0, 1, -1).isApprox(Vec2(511.5, 127.5)));  // 45 deg up
  // Just left of straight behind is the left edge, just right of it the right edge.
  EXPECT_NEAR(px(-1e-9, 0, 1).x(), -0.5, 1e-6);
  EXPECT_NEAR(px(1e-9, 0, 1).x(), 1023.5, 1e-6);
}

TEST(Panorama, ViewingDirectionLandsAtTheCameraAzimuthAndPitch) {
  // The column of a camera's optical axis follows its Euler azimuth (conventions.md).
  test::Random rnd(7);
  for (int n = 0; n < 1000; ++n) {
    const EulerZXY e = rnd.euler(85.0);
    const Vec3 axisWorld = fromEuler(e).transpose() * Vec3(0, 0, -1);
    const Vec2 p = Panorama::pixelFromDirection(axisWorld, 3600, 1800);
    EXPECT_NEAR(p.y(), (90 - e.pitchDeg) * 10 - 0.5, 1e-8);
    EXPECT_NEAR(std::remainder(p.x() - ((180 - e.azimuthDeg) * 10 - 0.5), 3600), 0, 1e-8);
  }
}

TEST(Panorama, DirectionPixelRoundTrips) {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  const int w = 4096, h = 2048;
  for (int n = 0; n < 10000; ++n) {
    const Vec3 d(normal(rng), normal(rng), normal(rng));
    const Vec2 p = Panorama::pixelFromDirection(d, w, h);
    ASSERT_GE(p.x(), -0.5);
    ASSERT_LT(p.x(), w - 0.5);
    ASSERT_GE(p.y(), -0.5);
    ASSERT_LE(p.y(), h - 0.5);
    const Vec3 back = Panorama::directionFromPixel(p, w, h);
    EXPECT_NEAR(back.norm(), 1.0, 1e-12);
    EXPECT_LT((back - d.normalized()).norm(), 1e-12) << d.transpose();
  }
  test::Random rnd(12);
  for (int n = 0; n < 10000; ++n) {
    const Vec2 p(rnd.uniform(-0.5, w - 0.5), rnd.uniform(0, h - 1));
    const Vec2 back = Panorama::pixelFromDirection(Panorama::directionFromPixel(p, w, h), w, h);
    EXPECT_NEAR(std::remainder(back.x() - p.x(), w), 0, 1e-8);
    EXPECT_NEAR(back.y(), p.y(), 1e-8);
  }
}

TEST(Panorama, FromImageConvertsEveryInputToGrey) {
  EXPECT_EQ(Panorama::fromImage(cv::Mat(4, 8, CV_8UC3, cv::Scalar(100, 100, 100)))
                .grey()
                .at<uint8_t>(1, 1),
            100);
  EXPECT_EQ(Panorama::fromImage(cv::Mat(4, 8, CV_8UC4, cv::Scalar(50, 50, 50, 0)))
                .grey()
                .at<uint8_t>(1, 1),
            50);
  EXPECT_EQ(
      Panorama::fromImage(cv::Mat(4, 8, CV_16UC1, cv::Scalar(77 * 257))).grey().at<uint8_t>(0, 0),
      77);
  EXPECT_EQ(
      Panorama::fromImage(cv::Mat(4, 8, CV_16UC3, cv::Scalar::all(65535))).grey().at<uint8_t>(0, 0),
      255);
  // The panorama owns its pixels: changing the source afterwards changes nothing.
  cv::Mat source(4, 8, CV_8UC1, cv::Scalar(9));
  const Panorama p = Panorama::fromImage(source, "mine");
  source.setTo(200);
  EXPECT_EQ(p.grey().at<uint8_t>(2, 3), 9);
  EXPECT_EQ(p.name(), "mine");
  EXPECT_EQ(p.grey().type(), CV_8UC1);
  EXPECT_DOUBLE_EQ(p.pixelsPerDegree(), 8 / 360.0);
}

TEST(Panorama, ToneMapsHdrByThe99thPercentile) {
  // 200 pixels: one at 1.0, 198 at 2.0 (the 99th percentile), one at 1000.
  cv::Mat hdr(10, 20, CV_32FC3, cv::Scalar::all(2.0));
  hdr.at<cv::Vec3f>(0, 0) = cv::Vec3f(1, 1, 1);
  hdr.at<cv::Vec3f>(9, 19) = cv::Vec3f(1000, 1000, 1000);
  const cv::Mat grey = Panorama::fromImage(hdr).grey();
  EXPECT_EQ(grey.at<uint8_t>(5, 5), 255);   // the percentile maps to white
  EXPECT_EQ(grey.at<uint8_t>(0, 0), 188);   // half of it: sRGB(0.5) = 0.7354 -> 187.5
  EXPECT_EQ(grey.at<uint8_t>(9, 19), 255);  // brighter: clipped
  // Luminance weights are Rec. 709's, on linear values: pure blue (B, G, R order) is dark.
  cv::Mat blue(10, 20, CV_32FC3, cv::Scalar::all(1.0));
  blue.at<cv::Vec3f>(0, 0) = cv::Vec3f(1, 0, 0);
  EXPECT_EQ(Panorama::fromImage(blue).grey().at<uint8_t>(0, 0), 76);  // sRGB(0.0722) = 0.298

  // Bad floats do no harm: NaN and negatives are black, +inf white.
  cv::Mat odd(10, 20, CV_32FC1, cv::Scalar(0.25));
  odd.at<float>(0, 0) = std::numeric_limits<float>::quiet_NaN();
  odd.at<float>(0, 1) = -3;
  odd.at<float>(0, 2) = std::numeric_limits<float>::infinity();
  const cv::Mat g = Panorama::fromImage(odd).grey();
  EXPECT_EQ(g.at<uint8_t>(0, 0), 0);
  EXPECT_EQ(g.at<uint8_t>(0, 1), 0);
  EXPECT_EQ(g.at<uint8_t>(0, 2), 255);
  EXPECT_EQ(g.at<uint8_t>(5, 5), 255);
  // All black stays black.
  EXPECT_EQ(cv::countNonZero(Panorama::fromImage(cv::Mat::zeros(10, 20, CV_32FC3)).grey()), 0);
}

TEST(Panorama, KeepsTheColourOfAColourImage) {
  // 8- and 16-bit colour: the colour as it was (in 8 bits), the grey its BGR2GRAY.
  cv::Mat bgr(4, 8, CV_8UC3, cv::Scalar(30, 160, 220));
  bgr.at<cv::Vec3b>(1, 2) = cv::Vec3b(255, 0, 0);
  const Panorama p = Panorama::fromImage(bgr);
  ASSERT_TRUE(p.hasColour());
  EXPECT_EQ(p.colour().type(), CV_8UC3);
  EXPECT_EQ(cv::norm(p.colour(), bgr, cv::NORM_INF), 0);
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::norm(p.grey(), grey, cv::NORM_INF), 0);
  EXPECT_NE(p.colour().data, bgr.data);  // its own copy
  const Panorama wide =
      Panorama::fromImage(cv::Mat(4, 8, CV_16UC3, cv::Scalar(30, 160, 220) * 257));
  EXPECT_EQ(wide.colour().at<cv::Vec3b>(2, 5), cv::Vec3b(30, 160, 220));
  EXPECT_EQ(Panorama::fromImage(cv::Mat(4, 8, CV_8UC4, cv::Scalar(1, 2, 3, 4)))
                .colour()
                .at<cv::Vec3b>(0, 0),
            cv::Vec3b(1, 2, 3));
  // Grey images have none.
  EXPECT_FALSE(Panorama::fromImage(cv::Mat(4, 8, CV_8UC1, cv::Scalar(9))).hasColour());
  EXPECT_FALSE(Panorama::fromImage(cv::Mat(4, 8, CV_32FC1, cv::Scalar(1))).hasColour());

  // HDR: each channel scaled as the luminance (its 99th percentile to 1), clipped, sRGB.
  cv::Mat hdr(10, 20, CV_32FC3, cv::Scalar::all(2.0));
  hdr.at<cv::Vec3f>(0, 0) = cv::Vec3f(1, 1, 1);   // half: sRGB(0.5) -> 188
  hdr.at<cv::Vec3f>(0, 1) = cv::Vec3f(0, 1, 4);   // B 0, G half, R clipped
  hdr.at<cv::Vec3f>(0, 2) = cv::Vec3f(-1, 0, 0);  // negative: black
  const Panorama h = Panorama::fromImage(hdr);
  ASSERT_TRUE(h.hasColour());
  EXPECT_EQ(h.colour().at<cv::Vec3b>(5, 5), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(h.colour().at<cv::Vec3b>(0, 0), cv::Vec3b(188, 188, 188));
  EXPECT_EQ(h.grey().at<uint8_t>(0, 0), 188);  // grey pixels: the colour's grey exactly
  EXPECT_EQ(h.colour().at<cv::Vec3b>(0, 1), cv::Vec3b(0, 188, 255));
  EXPECT_EQ(h.colour().at<cv::Vec3b>(0, 2), cv::Vec3b(0, 0, 0));
}

TEST(Panorama, LoadsPngAndJpeg) {
  const ScratchDir dir("formats");
  cv::Mat img8 = periodicTexture(32, 3);
  const std::string png8 = dir.file("grey8.png");
  ASSERT_TRUE(cv::imwrite(png8, img8));
  const Panorama p8 = Panorama::load(png8);
  EXPECT_EQ(cv::norm(p8.grey(), img8, cv::NORM_INF), 0);
  EXPECT_EQ(p8.name(), png8);

  cv::Mat img16;
  img8.convertTo(img16, CV_16U, 257);
  cv::Mat bgr16;
  cv::cvtColor(img16, bgr16, cv::COLOR_GRAY2BGR);
  const std::string png16 = dir.file("colour16.png");
  ASSERT_TRUE(cv::imwrite(png16, bgr16));
  EXPECT_LE(cv::norm(Panorama::load(png16).grey(), img8, cv::NORM_INF), 1);

  const std::string jpg = dir.file("flat.jpg");
  ASSERT_TRUE(cv::imwrite(jpg, cv::Mat(64, 128, CV_8UC3, cv::Scalar::all(90))));
  const Panorama pj = Panorama::load(jpg);
  EXPECT_EQ(pj.width(), 128);
  EXPECT_NEAR(cv::mean(pj.grey())[0], 90, 2);
}

// A file's header is read before it is decoded: a claimed huge image is refused before
// anything is allocated for it, a FIFO without waiting for a writer.
TEST(Panorama, HugeClaimsAndNonFilesAreRefusedBeforeDecoding) {
  const ScratchDir dir("huge");
  std::vector<uint8_t> png;
  ASSERT_TRUE(cv::imencode(".png", cv::Mat(8, 16, CV_8UC1, cv::Scalar(7)), png));
  const uint8_t w[4] = {0x00, 0x01, 0x86, 0xA0}, h[4] = {0x00, 0x00, 0xC3, 0x50};  // 100000x50000
  std::copy(w, w + 4, png.begin() + 16);
  std::copy(h, h + 4, png.begin() + 20);
  const std::string huge = dir.file("huge.png");
  std::ofstream(huge, std::ios::binary)
      .write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  std::string msg = panoramaErrorOf([&] { Panorama::load(huge); });
  EXPECT_NE(msg.find(huge), std::string::npos) << msg;
  EXPECT_NE(msg.find("100000x50000"), std::string::npos) << msg;
  EXPECT_NE(msg.find("largest panorama read (16384x8192)"), std::string::npos) << msg;

  const std::string fifo = dir.file("pano.png");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  msg = panoramaErrorOf([&] { Panorama::load(fifo); });
  EXPECT_NE(msg.find(fifo + ": not a regular file"), std::string::npos) << msg;
}

TEST(Panorama, ErrorsNameTheFile) {
  const ScratchDir dir("errors");
  const std::string missing = dir.file("no_such_panorama.exr");
  std::string msg = panoramaErrorOf([&] { Panorama::load(missing); });
  EXPECT_NE(msg.find(missing), std::string::npos) << msg;
  EXPECT_NE(msg.find("no such file"), std::string::npos) << msg;

  const std::string square = dir.file("not_two_to_one.png");
  ASSERT_TRUE(cv::imwrite(square, cv::Mat(200, 300, CV_8UC1, cv::Scalar(1))));
  msg = panoramaErrorOf([&] { Panorama::load(square); });
  EXPECT_NE(msg.find(square), std::string::npos) << msg;
  EXPECT_NE(msg.find("2:1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("300x200"), std::string::npos) << msg;

  const std::string garbage = dir.file("garbage.png");
  {
    std::ofstream out(garbage, std::ios::binary);
    out << "\x89PNG\r\n\x1a\n this is not really a PNG file, only its first eight bytes";
  }
  msg = panoramaErrorOf([&] { Panorama::load(garbage); });
  EXPECT_NE(msg.find(garbage), std::string::npos) << msg;

  const std::string garbageExr = dir.file("garbage.exr");
  {
    std::ofstream out(garbageExr, std::ios::binary);
    for (int i = 0; i < 1000; ++i) out << static_cast<char>((i * 7919) % 251);
  }
  msg = panoramaErrorOf([&] { Panorama::load(garbageExr); });
  EXPECT_NE(msg.find(garbageExr), std::string::npos) << msg;

  const std::string truncated = dir.file("truncated.exr");
  {
    std::ifstream in(kCityPath, std::ios::binary);
    std::string head(20000, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    std::ofstream(truncated, std::ios::binary) << head;
  }
  msg = panoramaErrorOf([&] { Panorama::load(truncated); });
  EXPECT_NE(msg.find(truncated), std::string::npos) << msg;

  const std::string empty = dir.file("empty.jpg");
  std::ofstream(empty, std::ios::binary).close();
  msg = panoramaErrorOf([&] { Panorama::load(empty); });
  EXPECT_NE(msg.find(empty), std::string::npos) << msg;

  msg = panoramaErrorOf([&] { Panorama::load(dir.path()); });
  EXPECT_NE(msg.find("directory"), std::string::npos) << msg;

  msg = panoramaErrorOf([] { Panorama::fromImage(cv::Mat(), "blank"); });
  EXPECT_NE(msg.find("blank"), std::string::npos) << msg;
  EXPECT_NE(msg.find("empty"), std::string::npos) << msg;
  msg = panoramaErrorOf([] { Panorama::fromImage(cv::Mat(100, 100, CV_8UC1), "sq"); });
  EXPECT_NE(msg.find("sq: "), std::string::npos) << msg;
  EXPECT_NE(msg.find("100x100"), std::string::npos) << msg;
  msg = panoramaErrorOf([] { Panorama::fromImage(cv::Mat(4, 8, CV_64FC1), "dbl"); });
  EXPECT_NE(msg.find("dbl: unsupported"), std::string::npos) << msg;
}

TEST(Panorama, PyramidHalvesAndKeepsTheMean) {
  const Panorama p = Panorama::fromImage(periodicTexture(256, 5));
  ASSERT_EQ(p.levelCount(), 9);  // 512x256 ... 2x1
  const double mean0 = cv::mean(p.grey())[0];
  for (int k = 0; k < p.levelCount(); ++k) {
    const cv::Mat& level = p.level(k);
    EXPECT_EQ(level.type(), CV_8UC1);
    EXPECT_EQ(level.rows, 256 >> k);
    EXPECT_EQ(level.cols, 2 * level.rows);
    EXPECT_NEAR(cv::mean(level)[0], mean0, 0.5) << "level " << k;
  }
  EXPECT_EQ(&p.level(0), &p.grey());
  EXPECT_EQ(&p.level(3), &p.level(3));  // cached

  // A 2x2 block averages exactly; 1-px stripes average out to grey.
  cv::Mat stripes(64, 128, CV_8UC1);
  for (int x = 0; x < 128; ++x) stripes.col(x).setTo(x % 2 ? 255 : 0);
  const Panorama s = Panorama::fromImage(stripes);
  EXPECT_EQ(cv::norm(s.level(1), cv::Mat(32, 64, CV_8UC1, cv::Scalar(128)), cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(s.level(4), cv::Mat(4, 8, CV_8UC1, cv::Scalar(128)), cv::NORM_INF), 0);

  // Odd heights round up (area-weighted boxes that still tile the image).
  const Panorama odd = Panorama::fromImage(periodicTexture(75, 6));
  const std::vector<int> rows = {75, 38, 19, 10, 5, 3, 2, 1};
  ASSERT_EQ(odd.levelCount(), static_cast<int>(rows.size()));
  const double oddMean0 = cv::mean(odd.grey())[0];
  for (int k = 0; k < odd.levelCount(); ++k) {
    EXPECT_EQ(odd.level(k).rows, rows[static_cast<size_t>(k)]);
    EXPECT_EQ(odd.level(k).cols, 2 * rows[static_cast<size_t>(k)]);
    EXPECT_NEAR(cv::mean(odd.level(k))[0], oddMean0, 0.5) << "level " << k;
  }
}

TEST(Panorama, CopiesShareThePyramid) {
  const Panorama a = Panorama::fromImage(periodicTexture(64, 8));
  const Panorama b = a;  // copied before any level was built
  EXPECT_EQ(cv::norm(b.level(2), a.level(2), cv::NORM_INF), 0);
  EXPECT_EQ(b.level(2).data, a.level(2).data);
}

TEST(PanoramaCamera, ChoosesTheLevelFromTheFootprint) {
  auto at = [](int width) {
    return share(Panorama::fromImage(cv::Mat::zeros(width / 2, width, CV_8UC1)));
  };
  const CameraIntrinsics paper = CameraIntrinsics::paperCamera();
  EXPECT_EQ(PanoramaCamera(at(1024), paper).pyramidLevel(), 0);  // 0.24 panorama px per pixel
  EXPECT_EQ(PanoramaCamera(at(8192), paper).pyramidLevel(), 0);  // 1.95
  const CameraIntrinsics thumb = CameraIntrinsics::fromFov(64, 48, 51.0, 39.0);
  EXPECT_EQ(PanoramaCamera(at(1024), thumb).pyramidLevel(), 1);  // 2.43
  EXPECT_EQ(PanoramaCamera(at(4096), thumb).pyramidLevel(), 3);  // 9.72
  // Never past the last level (64x32 has 6).
  EXPECT_EQ(PanoramaCamera(at(64), CameraIntrinsics::fromFov(2, 2, 179.0)).pyramidLevel(), 5);
}

TEST(PanoramaCamera, RejectsBadArguments) {
  const auto pano = share(Panorama::fromImage(cv::Mat::zeros(8, 16, CV_8UC1)));
  EXPECT_THROW(PanoramaCamera(nullptr, CameraIntrinsics::paperCamera()), std::invalid_argument);
  CameraIntrinsics bad = CameraIntrinsics::paperCamera();
  bad.fx = -1;
  EXPECT_THROW(PanoramaCamera(pano, bad), std::invalid_argument);
}

TEST(PanoramaCamera, DotRendersWhereTheCameraProjectsIt) {
  const int w = 2048, h = 1024;
  const Vec2 dotPx(700, 300);  // azimuth 56.95 deg (left), elevation 37.3 deg
  cv::Mat img = cv::Mat::zeros(h, w, CV_8UC1);
  img.at<uint8_t>(static_cast<int>(dotPx.y()), static_cast<int>(dotPx.x())) = 255;
  const PanoramaCamera camera(share(Panorama::fromImage(img)), CameraIntrinsics::paperCamera());
  ASSERT_EQ(camera.pyramidLevel(), 0);
  const PinholeCamera pinhole(camera.intrinsics());
  const Vec3 dotWorld = Panorama::directionFromPixel(dotPx, w, h);
  const EulerZXY dotAngles{0, radToDeg(std::asin(dotWorld.y())),
                           radToDeg(std::atan2(-dotWorld.x(), -dotWorld.z()))};
  test::Random rnd(21);
  for (int n = 0; n < 12; ++n) {
    const EulerZXY e{rnd.uniform(-180, 180), dotAngles.pitchDeg + rnd.uniform(-10, 10),
                     dotAngles.azimuthDeg + rnd.uniform(-10, 10)};
    const Mat3 R_VW = fromEuler(e);
    const Projection expected = pinhole.project(R_VW * dotWorld);
    ASSERT_TRUE(pinhole.isInside(expected.pixel, 5));
    const cv::Mat view = camera.render(R_VW);
    // remap() places samples to 1/32 panorama px, here 1/16 px of the view.
    EXPECT_LT((centroid(view) - expected.pixel).norm(), 0.1)
        << "at " << expected.pixel.transpose() << ", roll " << e.rollDeg;
  }

  // Signs, against the conventions: a dot straight ahead at azimuth 0, elevation 0.
  cv::Mat ahead = cv::Mat::zeros(h, w, CV_8UC1);
  ahead.at<uint8_t>(h / 2, w / 2) = 255;  // u = 1024 is azimuth -0.09 deg, v = 512 el. -0.09
  const PanoramaCamera aheadCamera(share(Panorama::fromImage(ahead)), camera.intrinsics());
  const Vec2 level = centroid(aheadCamera.render(Mat3::Identity()));
  // Half a panorama pixel (0.088 deg) right of and below the centre: fx tan = 1.029 px.
  EXPECT_NEAR(level.x(), 319.5 + 1.029, 0.05);
  EXPECT_NEAR(level.y(), 239.5 + 1.040, 0.05);
  // Turning the camera left moves the scene right; pitching up moves it down.
  const Vec2 left = centroid(aheadCamera.render(fromEuler(0, 0, 10)));
  EXPECT_GT(left.x(), level.x() + 100);
  EXPECT_NEAR(left.y(), level.y(), 2);
  const Vec2 up = centroid(aheadCamera.render(fromEuler(0, 10, 0)));
  EXPECT_GT(up.y(), level.y() + 100);
  EXPECT_NEAR(up.x(), level.x(), 1);
  // Rolling counter-clockwise turns the scene clockwise: a point left of centre goes up.
  const Vec2 rolled = centroid(aheadCamera.render(fromEuler(20, 0, -10)));
  const Vec2 unrolled = centroid(aheadCamera.render(fromEuler(0, 0, -10)));
  EXPECT_LT(unrolled.x(), 319.5 - 100);
  EXPECT_LT(rolled.y(), unrolled.y() - 20);
}

TEST(PanoramaCamera, MapIsWithinTwoHundredthsOfAPixelOfTheExactMap) {
  CameraIntrinsics distorted = CameraIntrinsics::fromFov(320, 240, 51.0, 39.0);
  distorted.distortion = {-0.28, 0.09, 0.0012, -0.0008, -0.012};
  struct Case {
    int panoramaWidth;
    CameraIntrinsics intrinsics;
  };
  const std::vector<Case> cases = {
      {1024, CameraIntrinsics::paperCamera()},                // city.exr and the paper's camera
      {2048, distorted},                                      // a real lens
      {2048, CameraIntrinsics::fromFov(320, 240, 88.0)},      // 1.95 px per pixel at level 0
      {4096, CameraIntrinsics::fromFov(64, 48, 51.0, 39.0)},  // a thumbnail, from level 3
      {512, CameraIntrinsics::fromFov(200, 150, 120.0)},      // wide, strong perspective
      {1024, CameraIntrinsics::fromFov(101, 77, 60.0)},       // partial cells at the edges
  };
  std::vector<Mat3> orientations = {Mat3::Identity(),       fromEuler(0, 0, 180),
                                    fromEuler(0, 90, 0),    fromEuler(0, -90, 0),
                                    fromEuler(30, 89, 180), fromEuler(-10, -88, 179.9),
                                    fromEuler(0, 70, 180),  fromEuler(90, 0, 180)};
  test::Random rnd(31);
  for (int n = 0; n < 8; ++n) orientations.push_back(rnd.rotation());
  for (int n = 0; n < 4; ++n) orientations.push_back(fromEuler(rnd.euler(30)));
  for (size_t n = 0; n < cases.size(); ++n) {
    const Case& c = cases[n];
    const PanoramaCamera camera(
        share(Panorama::fromImage(cv::Mat::zeros(c.panoramaWidth / 2, c.panoramaWidth, CV_8UC1))),
        c.intrinsics);
    const std::vector<Vec3> rays = pixelRays(c.intrinsics);
    double worst = 0;
    for (const Mat3& R : orientations) worst = std::max(worst, worstMapErrorPx(camera, rays, R));
    EXPECT_LE(worst, 0.02) << c.panoramaWidth << " px panorama, " << c.intrinsics.width
                           << " px camera";
    RecordProperty("worst_map_error_px_case" + std::to_string(n), std::to_string(worst));
  }
}

TEST(PanoramaCamera, SeamRendersLikeAnywhereElse) {
  // Looking at azimuth 180 across the seam must give the view at azimuth 0 of the
  // panorama turned by half a turn, which has no seam in sight.
  const cv::Mat img = periodicTexture(512, 41);
  cv::Mat rolled;
  cv::hconcat(img.colRange(512, 1024), img.colRange(0, 512), rolled);
  const CameraIntrinsics k = CameraIntrinsics::paperCamera();
  const PanoramaCamera across(share(Panorama::fromImage(img)), k);
  const PanoramaCamera away(share(Panorama::fromImage(rolled)), k);
  for (const EulerZXY& e : {EulerZXY{0, 0, 180}, EulerZXY{25, -10, 170}, EulerZXY{-5, 30, -171}}) {
    const cv::Mat a = across.render(fromEuler(e));
    const cv::Mat b = away.render(fromEuler(e.rollDeg, e.pitchDeg, e.azimuthDeg - 180));
    EXPECT_LE(cv::norm(a, b, cv::NORM_INF), 1) << e.azimuthDeg;
    // And no column stands out: the steepest step between neighbours is as without seam.
    cv::Mat dxA, dxB;
    cv::absdiff(a.colRange(1, a.cols), a.colRange(0, a.cols - 1), dxA);
    cv::absdiff(b.colRange(1, b.cols), b.colRange(0, b.cols - 1), dxB);
    EXPECT_LE(cv::norm(dxA, cv::NORM_INF), cv::norm(dxB, cv::NORM_INF) + 2);
  }
}

TEST(PanoramaCamera, ThumbnailsAverageInsteadOfAliasing) {
  // 1-px stripes: sampled point-wise at 1/10 resolution they alias into bars of 0 and 255.
  cv::Mat stripes(2048, 4096, CV_8UC1);
  for (int x = 0; x < stripes.cols; ++x) stripes.col(x).setTo(x % 2 ? 255 : 0);
  const PanoramaCamera thumb(share(Panorama::fromImage(stripes)),
                             CameraIntrinsics::fromFov(64, 48, 51.0, 39.0));
  ASSERT_EQ(thumb.pyramidLevel(), 3);
  cv::Scalar mean, stddev;
  cv::meanStdDev(thumb.render(fromEuler(0, 10, 33)), mean, stddev);
  EXPECT_NEAR(mean[0], 127.5, 1.0);
  EXPECT_LT(stddev[0], 1.0);
}

TEST(PanoramaCamera, RenderReusesTheOutputBuffer) {
  const PanoramaCamera camera(share(Panorama::fromImage(periodicTexture(128, 2))),
                              CameraIntrinsics::fromFov(160, 120, 60.0));
  cv::Mat out(120, 160, CV_8UC1);
  const uint8_t* data = out.data;
  camera.render(fromEuler(1, 2, 3), out);
  EXPECT_EQ(out.data, data);
  EXPECT_EQ(cv::norm(out, camera.render(fromEuler(1, 2, 3)), cv::NORM_INF), 0);
  cv::Mat wrong(10, 10, CV_32FC1);
  camera.render(Mat3::Identity(), wrong);
  EXPECT_EQ(wrong.size(), cv::Size(160, 120));
  EXPECT_EQ(wrong.type(), CV_8UC1);
}

TEST(PanoramaCamera, ConcurrentCamerasBuildThePyramidOnce) {
  const auto pano = share(Panorama::fromImage(periodicTexture(512, 9)));
  const CameraIntrinsics thumb = CameraIntrinsics::fromFov(40, 30, 51.0);
  const Mat3 R = fromEuler(3, 4, 5);
  cv::Mat results[4];
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      const PanoramaCamera camera(pano, thumb);
      for (int n = 0; n < 5; ++n) camera.render(R, results[t]);
    });
  for (std::thread& t : threads) t.join();
  const PanoramaCamera reference(pano, thumb);
  ASSERT_GT(reference.pyramidLevel(), 0);
  for (const cv::Mat& r : results) EXPECT_EQ(cv::norm(r, reference.render(R), cv::NORM_INF), 0);
}

// Three periodic textures as B, G, R: a colourful panorama whose grey is their BGR2GRAY.
cv::Mat periodicColourTexture(int height) {
  cv::Mat bgr;
  cv::merge(std::vector<cv::Mat>{periodicTexture(height, 11), periodicTexture(height, 12),
                                 periodicTexture(height, 13)},
            bgr);
  return bgr;
}

// The colour view is the grey view in colour: the grey is bit for bit render()'s, and the
// colour's grey is within rounding of it at every level (full resolution and a thumbnail).
TEST(PanoramaCamera, ColourRenderIsTheGreyRenderInColour) {
  const auto panorama = share(Panorama::fromImage(periodicColourTexture(256)));
  for (const CameraIntrinsics& k :
       {CameraIntrinsics::fromFov(160, 120, 40.0), CameraIntrinsics::fromFov(40, 30, 90.0)}) {
    const PanoramaCamera camera(panorama, k);
    for (const Mat3& R : {fromEuler(0, 0, 0), fromEuler(10, -20, 135), fromEuler(-5, 60, -179)}) {
      cv::Mat grey, colour;
      camera.renderWithColour(R, grey, colour);
      ASSERT_EQ(colour.type(), CV_8UC3);
      ASSERT_EQ(colour.size(), cv::Size(k.width, k.height));
      EXPECT_EQ(cv::norm(grey, camera.render(R), cv::NORM_INF), 0) << camera.pyramidLevel();
      cv::Mat colourGrey;
      cv::cvtColor(colour, colourGrey, cv::COLOR_BGR2GRAY);
      EXPECT_LE(cv::norm(colourGrey, grey, cv::NORM_INF), 2) << camera.pyramidLevel();
      // And it has colour: the channels differ.
      std::vector<cv::Mat> c;
      cv::split(colour, c);
      EXPECT_GT(cv::norm(c[0], c[2], cv::NORM_L1) / static_cast<double>(grey.total()), 5);
    }
  }
  // A grey panorama has no colour view.
  const PanoramaCamera grey(share(Panorama::fromImage(periodicTexture(64, 3))),
                            CameraIntrinsics::fromFov(32, 24, 60.0));
  cv::Mat g, colour(3, 3, CV_8UC3);
  grey.renderWithColour(Mat3::Identity(), g, colour);
  EXPECT_TRUE(colour.empty());
  EXPECT_EQ(cv::norm(g, grey.render(Mat3::Identity()), cv::NORM_INF), 0);
}

TEST(PanoramaCamera, PureColourPanoramaRendersThatColour) {
  const auto panorama =
      share(Panorama::fromImage(cv::Mat(64, 128, CV_8UC3, cv::Scalar(30, 160, 220))));
  const PanoramaCamera camera(panorama, CameraIntrinsics::fromFov(64, 48, 70.0));
  cv::Mat grey, colour;
  camera.renderWithColour(fromEuler(3, 40, 77), grey, colour);
  std::vector<cv::Mat> c;
  cv::split(colour, c);
  EXPECT_EQ(cv::countNonZero(c[0] != 30), 0);
  EXPECT_EQ(cv::countNonZero(c[1] != 160), 0);
  EXPECT_EQ(cv::countNonZero(c[2] != 220), 0);
  // 0.114 * 30 + 0.587 * 160 + 0.299 * 220 = 163.1
  EXPECT_EQ(cv::countNonZero(grey != 163), 0);
}

TEST(RealPanorama, CityLoadsAsSensibleGrey) {
  const Panorama city = Panorama::load(kCityPath);
  EXPECT_EQ(city.width(), 1024);
  EXPECT_EQ(city.height(), 512);
  EXPECT_EQ(city.grey().type(), CV_8UC1);
  EXPECT_EQ(city.name(), kCityPath);
  cv::Scalar mean, stddev;
  cv::meanStdDev(city.grey(), mean, stddev);
  EXPECT_GT(mean[0], 40);
  EXPECT_LT(mean[0], 215);
  EXPECT_GT(stddev[0], 20);
  const double pixels = static_cast<double>(city.grey().total());
  const double white = cv::countNonZero(city.grey() == 255) / pixels;
  const double black = cv::countNonZero(city.grey() == 0) / pixels;
  EXPECT_GE(white, 0.005);  // about the 1% above the 99th percentile
  EXPECT_LT(white, 0.05);
  EXPECT_LT(black, 0.05);
}

TEST(RealPanorama, CityRendersARealView) {
  const PanoramaCamera camera(share(Panorama::load(kCityPath)), CameraIntrinsics::paperCamera());
  const cv::Mat view = camera.render(fromEuler(0, 5, 30));
  ASSERT_EQ(view.size(), cv::Size(640, 480));
  cv::Scalar mean, stddev;
  cv::meanStdDev(view, mean, stddev);
  EXPECT_GT(stddev[0], 15);
  // Texture: edges all over, not a smooth gradient or a blank.
  cv::Mat gx;
  cv::Sobel(view, gx, CV_32F, 1, 0);
  EXPECT_GT(cv::mean(cv::abs(gx))[0], 3);  // 6.7 here; a blurred view has less than 1
  int texturedTiles = 0;
  for (int y = 0; y < 480; y += 80)
    for (int x = 0; x < 640; x += 80) {
      cv::Scalar m, s;
      cv::meanStdDev(view(cv::Rect(x, y, 80, 80)), m, s);
      texturedTiles += s[0] > 5;
    }
  EXPECT_GE(texturedTiles, 24);  // of 48
}

// The real panoramas' colour (tone-mapped per channel) against their grey (tone-mapped
// luminance): the two encodings differ where colours are saturated (the sunset's sky), little
// elsewhere.
TEST(RealPanorama, ColourViewsLookLikeTheirGreyViews) {
  for (const char* name : {"city", "courtyard", "sunset"}) {
    const std::string path = std::string(VANTAGE_DATA_DIR) + "/" + name + ".exr";
    const PanoramaCamera camera(share(Panorama::load(path)), CameraIntrinsics::paperCamera());
    ASSERT_TRUE(camera.panorama().hasColour()) << name;
    double worstMean = 0, worstWithin2 = 1;
    for (const double azimuthDeg : {-150.0, -90.0, -30.0, 30.0, 90.0, 150.0}) {
      cv::Mat grey, colour, colourGrey, diff;
      camera.renderWithColour(fromEuler(0, 5, azimuthDeg), grey, colour);
      cv::cvtColor(colour, colourGrey, cv::COLOR_BGR2GRAY);
      cv::absdiff(colourGrey, grey, diff);
      worstMean = std::max(worstMean, cv::mean(diff)[0]);
      worstWithin2 =
          std::min(worstWithin2, cv::countNonZero(diff <= 2) / static_cast<double>(diff.total()));
    }
    std::printf(
        "%s: colour's grey against the grey over 6 views: mean |diff| <= %.2f, >= %.1f%% "
        "within 2 levels\n",
        name, worstMean, 100 * worstWithin2);
    EXPECT_LT(worstMean, 4.0) << name;  // city 0.27, courtyard 1.62, sunset 2.94
    EXPECT_GT(worstWithin2, 0.6) << name;
  }
}

}  // namespace
}  // namespace vantage
