// The simulator a project describes: the head and sensor settings the tool adds to the
// project file (hold_s, manual_head, tilt_error_deg) read, written and applied.
#include "core/authoring/project_source.h"

#include <gtest/gtest.h>

#include "core/io/recording.h"
#include "core/site/site_file.h"
#include "tests/core/recording_fixture.h"

namespace vantage {
namespace {

const char* kProject = R"({
  "format": "vantage-project", "version": 1, "name": "p", "site": "site.json",
  "source": {"kind": "simulator",
             "simulator": {"panorama": "city.exr", "seed": 7, "initial_azimuth_deg": -70,
                           "hold_s": 12.5, "manual_head": true, "tilt_error_deg": 0}}
})";

TEST(ProjectSource, HeadAndSensorSettingsRoundTripAndApply) {
  test::TempDir dir;
  const std::string path = (dir / "project.json").string();
  { std::ofstream(path) << kProject; }
  const Project p = loadProject(path);
  EXPECT_DOUBLE_EQ(p.source.simulator.holdSec, 12.5);
  EXPECT_TRUE(p.source.simulator.manualHead);
  EXPECT_DOUBLE_EQ(p.source.simulator.tiltErrorDeg, 0.0);
  saveProject(p, path);
  const Project back = loadProject(path);
  EXPECT_DOUBLE_EQ(back.source.simulator.holdSec, 12.5);
  EXPECT_TRUE(back.source.simulator.manualHead);
  EXPECT_DOUBLE_EQ(back.source.simulator.tiltErrorDeg, 0.0);

  Site site;
  site.camera = CameraIntrinsics::fromFov(320, 240, 60.0);
  const SimulatorOptions o = simulatorOptionsFor(back.source.simulator, path, site);
  EXPECT_EQ(o.seed, 7u);
  EXPECT_EQ(o.camera.width, 320);
  EXPECT_DOUBLE_EQ(o.head.initialAzimuthDeg, -70.0);
  EXPECT_DOUBLE_EQ(o.head.holdSec, 12.5);
  EXPECT_DOUBLE_EQ(o.sensor.tiltErrorDeg, 0.0);

  // Not given: the profile's tilt error and the scripted head's 3 s hold.
  const SimulatorOptions d = simulatorOptionsFor(SimulatorSettings{}, path, site);
  EXPECT_DOUBLE_EQ(d.sensor.tiltErrorDeg, sensorProfile("fog").tiltErrorDeg);
  EXPECT_DOUBLE_EQ(d.head.holdSec, 3.0);
}

TEST(ProjectSource, BadHeadSettingsNameTheirPointer) {
  test::TempDir dir;
  const std::string path = (dir / "project.json").string();
  {
    std::ofstream(path) << R"({"format": "vantage-project", "version": 1, "name": "p",
      "site": "s.json", "source": {"kind": "simulator",
      "simulator": {"hold_s": -1, "manual_head": "yes", "tilt_error_deg": 45}}})";
  }
  try {
    loadProject(path);
    FAIL() << "loaded";
  } catch (const ProjectFileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("/source/simulator/hold_s"), std::string::npos) << what;
    EXPECT_NE(what.find("/source/simulator/manual_head"), std::string::npos) << what;
    EXPECT_NE(what.find("/source/simulator/tilt_error_deg"), std::string::npos) << what;
  }
}

// A 320x240 recording on a 640x480 site would give landmarks directions ~8 deg off: the
// tool's recording source refuses it, naming both cameras, as vantage-track does.
TEST(ProjectSource, ARecordingOfAnotherCameraIsRefused) {
  test::TempDir dir;
  RecordingMeta meta;
  meta.camera = CameraIntrinsics::fromFov(320, 240, 51.0);
  meta.source = "test";
  {
    RecordingWriter writer((dir / "rec").string(), meta);
    writer.addSensor({0, Quat::Identity()});
    writer.addFrame(0, cv::Mat(240, 320, CV_8UC1, cv::Scalar(90)));
    writer.finish();
  }
  SourceSettings settings;
  settings.kind = SourceKind::kRecording;
  settings.recordingPath = "rec";
  const std::string project = (dir / "project.json").string();
  Site site;
  site.camera = CameraIntrinsics::paperCamera();
  try {
    openProjectSource(settings, project, site);
    FAIL() << "opened";
  } catch (const SourceMismatchError& e) {
    EXPECT_NE(std::string(e.what()).find("camera mismatch: site"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("640x480"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("320x240"), std::string::npos) << e.what();
  }
  site.camera = meta.camera;
  EXPECT_NE(openProjectSource(settings, project, site), nullptr);
}

// What the recording reader finds suspect reaches the caller (the tool shows it).
TEST(ProjectSource, ARecordingsWarningsAreHandedOn) {
  test::TempDir dir;
  RecordingMeta meta;
  meta.camera = CameraIntrinsics::fromFov(320, 240, 51.0);
  meta.source = "test";
  {
    RecordingWriter writer((dir / "rec").string(), meta);
    writer.addSensor({0, Quat::Identity()});
    writer.addFrame(0, cv::Mat(240, 320, CV_8UC1, cv::Scalar(90)));
    writer.finish();
  }
  std::string csv = test::readText(dir / "rec" / "sensor.csv");
  csv.pop_back();
  test::writeText(dir / "rec" / "sensor.csv", csv);
  SourceSettings settings;
  settings.kind = SourceKind::kRecording;
  settings.recordingPath = "rec";
  Site site;
  site.camera = meta.camera;
  std::vector<std::string> warnings;
  ASSERT_NE(openProjectSource(settings, (dir / "project.json").string(), site, {}, &warnings),
            nullptr);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("sensor.csv:2: the last row has no line end"), std::string::npos)
      << warnings[0];
}

}  // namespace
}  // namespace vantage
