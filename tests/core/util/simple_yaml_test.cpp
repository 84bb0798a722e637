#include "core/util/simple_yaml.h"

#include <gtest/gtest.h>

#include <string>

namespace vantage {
namespace {

std::string errorOf(const std::string& text) {
  try {
    SimpleYaml::parse(text);
  } catch (const SimpleYamlError& e) {
    return e.what();
  }
  ADD_FAILURE() << "parsed: " << text;
  return "";
}

// Kalibr writes its camchain with yaml.dump: block sequences at the key's indentation, leaf
// lists in flow style.
TEST(SimpleYaml, ReadsAKalibrCamchain) {
  const SimpleYaml y = SimpleYaml::parse(
      "cam0:\n"
      "  T_cam_imu:\n"
      "  - [0.01, -0.99, 0.004, -0.02]\n"
      "  - [0.0, 0.0, 0.0, 1.0]\n"
      "  cam_overlaps: []\n"
      "  camera_model: pinhole\n"
      "  distortion_coeffs: [-0.28, 0.07, 0.0002, 1.8e-05]\n"
      "  intrinsics: [458.654, 457.296, 367.215, 248.375] # fu fv pu pv\n"
      "  resolution: [752, 480]\n"
      "  rostopic: /cam0/image_raw\n"
      "cam1:\n"
      "  intrinsics: [1, 2, 3, 4]\n");
  EXPECT_EQ(y.text("cam0.camera_model"), "pinhole");
  EXPECT_EQ(y.text("cam0.rostopic"), "/cam0/image_raw");
  const auto k = y.list("cam0.intrinsics");
  ASSERT_TRUE(k);
  EXPECT_EQ(*k, (std::vector<std::string>{"458.654", "457.296", "367.215", "248.375"}));
  EXPECT_EQ(y.list("cam0.cam_overlaps")->size(), 0u);
  EXPECT_EQ(y.list("cam0.resolution")->at(1), "480");
  EXPECT_EQ(y.list("cam1.intrinsics")->size(), 4u);
  EXPECT_FALSE(y.has("cam0.T_cam_imu"));      // a block sequence: skipped
  EXPECT_FALSE(y.list("cam0.camera_model"));  // not a list
}

// cv::FileStorage writes a tag that opens the matrix's map, and long lists over lines.
TEST(SimpleYaml, ReadsOpenCvFileStorageYaml) {
  const SimpleYaml y = SimpleYaml::parse(
      "%YAML:1.0\n"
      "---\n"
      "calibration_time: \"Mon 01 Jan 2024 10:00:00 # not a comment\"\n"
      "image_width: 640\n"
      "camera_matrix: !!opencv-matrix\n"
      "   rows: 3\n"
      "   cols: 3\n"
      "   dt: d\n"
      "   data: [ 5.3591573396163199e+02, 0., 3.4228315473308373e+02, 0.,\n"
      "       5.3591573396163199e+02, 2.3557082909788173e+02, 0., 0., 1. ]\n"
      "avg_reprojection_error: .Nan\n");
  EXPECT_EQ(y.text("calibration_time"), "Mon 01 Jan 2024 10:00:00 # not a comment");
  EXPECT_EQ(y.text("camera_matrix.rows"), "3");
  const auto data = y.list("camera_matrix.data");
  ASSERT_TRUE(data);
  ASSERT_EQ(data->size(), 9u);
  EXPECT_EQ((*data)[4], "5.3591573396163199e+02");
  EXPECT_EQ((*data)[8], "1.");
  EXPECT_EQ(y.text("avg_reprojection_error"), ".Nan");
  EXPECT_EQ(y.text("image_width"), "640");
}

TEST(SimpleYaml, NestsByIndentationAndKeepsListsWhole) {
  const SimpleYaml y =
      SimpleYaml::parse("a:\n  b:\n    c: 1\n  d: [[1, 2], [3, 4]]\ne: 'x, y'\ntime: 12:30\n");
  EXPECT_EQ(y.text("a.b.c"), "1");
  EXPECT_EQ(*y.list("a.d"), (std::vector<std::string>{"[1, 2]", "[3, 4]"}));
  EXPECT_EQ(y.text("e"), "x, y");
  EXPECT_EQ(y.text("time"), "12:30");
  EXPECT_EQ(y.keys(), (std::vector<std::string>{"a.b.c", "a.d", "e", "time"}));
}

TEST(SimpleYaml, RefusesWhatItCannotReadWithTheLine) {
  EXPECT_EQ(errorOf("a: 1\nb: 2\na: 3\n"), "line 3: duplicate key 'a' (also on line 1)");
  EXPECT_EQ(errorOf("x:\n  data: [1, 2,\n  3\n"),
            "line 2: 'x.data': list not closed with ']' before the end of the text");
  EXPECT_EQ(errorOf(std::string("a: 1\nb: \x01\n")), "line 2: not text (a byte \\x01)");
  EXPECT_EQ(errorOf(std::string("a: 1\0", 5)), "line 1: not text (a byte \\x00)");
}

TEST(SimpleYaml, EmptyTextHasNoKeys) {
  EXPECT_TRUE(SimpleYaml::parse("").keys().empty());
  EXPECT_TRUE(SimpleYaml::parse("# only a comment\n\n").keys().empty());
}

}  // namespace
}  // namespace vantage
