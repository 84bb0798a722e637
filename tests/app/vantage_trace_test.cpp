// vantage-trace run as a modeller runs it: a rough trace of a synthetic building is snapped
// to its edges and built into a model whose corners are the building's.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/sensor/panorama.h"
#include "core/vision/wireframe.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct CliRun {
  int exitCode;
  std::string output;
};

CliRun run(const std::string& args) {
  const std::string cmd = std::string(VANTAGE_TRACE_EXE) + " " + args + " 2>&1";
  CliRun r{0, ""};
  FILE* pipe = popen(cmd.c_str(), "r");
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) r.output.append(buf, n);
  const int status = pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

constexpr int kW = 1024, kH = 512;
// A dark facade, 60 m wide and 80 m high, 200 m ahead (along -z) and a little to the left.
const Vec3 kCorners[4] = {Vec3(-50, -15, -200), Vec3(-50, 65, -200), Vec3(10, 65, -200),
                          Vec3(10, -15, -200)};

// The facade on a bright sky, 4 x 4 samples a pixel.
cv::Mat facadePanorama() {
  cv::Mat img(kH, kW, CV_8UC1);
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      int dark = 0;
      for (int k = 0; k < 16; ++k) {
        const Vec3 d = Panorama::directionFromPixel(
            Vec2(u - 0.375 + 0.25 * (k % 4), v - 0.375 + 0.25 * (k / 4)), kW, kH);
        if (d.z() >= -1e-9) continue;
        const Vec3 p = d * (-200.0 / d.z());
        dark += p.x() >= -50 && p.x() <= 10 && p.y() >= -15 && p.y() <= 65;
      }
      img.at<uint8_t>(v, u) = static_cast<uint8_t>(210 - 150 * dark / 16);
    }
  }
  return img;
}

TEST(VantageTrace, RefineSnapsARoughTraceAndBuildMakesTheModel) {
  const fs::path dir =
      fs::temp_directory_path() / ("vantage_trace_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string pano = (dir / "facade.png").string();
  ASSERT_TRUE(cv::imwrite(pano, facadePanorama()));

  // Traced by eye: each corner up to 1.5 px off. The bottom corners are traced above the
  // facade's bottom (the refined polyline keeps them on the vertical edges).
  json points = json::array();
  const Vec2 errorsPx[4] = {Vec2(1.2, -20.0), Vec2(-1.0, 1.5), Vec2(1.4, -1.1), Vec2(-1.3, -20.0)};
  for (int i = 0; i < 4; ++i) {
    const Vec2 px = Panorama::pixelFromDirection(kCorners[i], kW, kH) + errorsPx[i];
    points.push_back({px.x(), px.y()});
  }
  const json trace = {
      {"name", "facade"},
      {"panorama", {{"file", "facade.png"}, {"width", kW}, {"height", kH}}},
      {"polylines",
       json::array({json{{"label", "facade outline"}, {"distanceM", 200.0}, {"points", points}}})}};
  const std::string tracePath = (dir / "facade.trace.json").string();
  std::ofstream(tracePath) << trace.dump(2);

  CliRun r = run("refine " + tracePath + " --panorama " + pano);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("points moved"), std::string::npos) << r.output;
  json refined;
  std::ifstream(tracePath) >> refined;
  const auto& got = refined["polylines"][0]["refinedPoints"];
  ASSERT_EQ(got.size(), 4u);
  for (int i : {1, 2}) {  // the top corners: where the fitted edges meet
    const Vec2 truth = Panorama::pixelFromDirection(kCorners[i], kW, kH);
    EXPECT_NEAR(got[i][0].get<double>(), truth.x(), 0.1) << i;
    EXPECT_NEAR(got[i][1].get<double>(), truth.y(), 0.1) << i;
  }
  for (int i : {0, 3}) {  // the bottom ends: on their vertical edge
    const Vec2 truth = Panorama::pixelFromDirection(kCorners[i], kW, kH);
    EXPECT_NEAR(got[i][0].get<double>(), truth.x(), 0.1) << i;
  }

  const std::string model = (dir / "facade.gltf").string();
  r = run("build " + tracePath + " --out " + model);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const Wireframe w = loadWireframe(model);
  ASSERT_EQ(w.segments.size(), 3u);
  // The roof line's ends are the facade's top corners, seen from the viewpoint.
  EXPECT_LT(radToDeg(std::acos(
                std::min(1.0, w.segments[1].aW.normalized().dot(kCorners[1].normalized())))),
            0.03);
  EXPECT_LT(radToDeg(std::acos(
                std::min(1.0, w.segments[1].bW.normalized().dot(kCorners[2].normalized())))),
            0.03);
  EXPECT_NEAR(w.segments[1].aW.norm(), 200.0, 1e-3);

  // Bad input names the file and the field.
  std::ofstream(dir / "bad.json") << R"({"panorama": {"width": 1024, "height": 512},
      "polylines": [{"distanceM": -5, "points": [[1, 2], [3, 4]]}]})";
  r = run("build " + (dir / "bad.json").string() + " --out " + model);
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("/polylines/0/distanceM"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

// A crop corner far outside any panorama is refused at once (it used to loop forever).
TEST(VantageTrace, ExportRefusesACropCornerOutOfRange) {
  const fs::path dir =
      fs::temp_directory_path() / ("vantage_trace_range_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string pano = (dir / "pano.png").string();
  cv::imwrite(pano, cv::Mat(64, 128, CV_8UC1, cv::Scalar(128)));
  const CliRun r =
      run("export " + pano + " --out " + (dir / "crop.png").string() + " --u0 1e300 --v0 -1e300");
  EXPECT_NE(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("--u0"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "crop.png"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vantage
