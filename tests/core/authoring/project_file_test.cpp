#include "core/authoring/project_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tests/core/recording_fixture.h"

namespace vantage {
namespace {

using json = nlohmann::json;
using test::readText;
using test::TempDir;
using test::writeText;
using ::testing::HasSubstr;
using ::testing::Not;

// A project with every setting away from its default.
Project sampleProject() {
  Project p;
  p.name = "Rooftop west";
  p.sitePath = "sites/rooftop.site.json";
  ModelPlacement placed;
  placed.units = LengthUnit::kMillimetre;
  placed.up = UpAxis::kZ;
  placed.positionM = Vec3(1.5, -2.25, 30.125);
  placed.azimuthDeg = 12.5;
  placed.pitchDeg = -1.25;
  placed.rollDeg = 0.5;
  p.models = {{"models/tower.gltf", {}}, {"models/bridge.glb", placed}};
  p.source.kind = SourceKind::kLive;
  p.source.simulator.panorama = "courtyard.exr";
  p.source.simulator.sensorProfile = "mems";
  p.source.simulator.seed = 18446744073709551615ull;  // the largest seed survives
  p.source.simulator.durationSec = 120.5;
  p.source.simulator.fps = 25.0;
  p.source.simulator.initialAzimuthDeg = -37.25;
  p.source.recordingPath = "recordings/morning";
  p.source.live.camera = "rtsp://10.0.0.5/stream";
  p.source.live.udpPort = 6001;
  p.source.live.bindAddress = "0.0.0.0";
  return p;
}

void expectEqual(const Project& a, const Project& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.sitePath, b.sitePath);
  EXPECT_TRUE(a.models == b.models);
  EXPECT_EQ(a.source.kind, b.source.kind);
  EXPECT_EQ(a.source.simulator.panorama, b.source.simulator.panorama);
  EXPECT_EQ(a.source.simulator.sensorProfile, b.source.simulator.sensorProfile);
  EXPECT_EQ(a.source.simulator.seed, b.source.simulator.seed);
  EXPECT_EQ(a.source.simulator.durationSec, b.source.simulator.durationSec);
  EXPECT_EQ(a.source.simulator.fps, b.source.simulator.fps);
  EXPECT_EQ(a.source.simulator.initialAzimuthDeg, b.source.simulator.initialAzimuthDeg);
  EXPECT_EQ(a.source.recordingPath, b.source.recordingPath);
  EXPECT_EQ(a.source.live.camera, b.source.live.camera);
  EXPECT_EQ(a.source.live.udpPort, b.source.live.udpPort);
  EXPECT_EQ(a.source.live.bindAddress, b.source.live.bindAddress);
}

// The smallest valid document: only the required keys.
json minimalDocument() {
  return json{{"format", "vantage-project"},
              {"version", 1},
              {"name", "demo"},
              {"site", "site.json"},
              {"source", {{"kind", "simulator"}}}};
}

// The message loading `doc` as "project.json" gives (fails the test when it loads).
std::string errorOf(const json& doc) {
  try {
    parseProject(doc.dump(), "project.json");
  } catch (const ProjectFileError& e) {
    return e.what();
  }
  ADD_FAILURE() << "loaded: " << doc.dump();
  return "";
}

// An environment variable set for one scope, restored after.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value) {
      ::setenv(name, value, 1);
    } else {
      ::unsetenv(name);
    }
  }
  ~ScopedEnv() {
    if (old_) {
      ::setenv(name_.c_str(), old_->c_str(), 1);
    } else {
      ::unsetenv(name_.c_str());
    }
  }

 private:
  std::string name_;
  std::optional<std::string> old_;
};

TEST(ProjectFile, SaveThenLoadGivesTheSameProject) {
  TempDir tmp;
  const std::string path = (tmp / "rooftop.vantage.json").string();
  const Project original = sampleProject();
  saveProject(original, path);
  expectEqual(loadProject(path), original);

  // And the defaults survive too.
  const Project defaults;
  saveProject(defaults, path);
  expectEqual(loadProject(path), defaults);
}

TEST(ProjectFile, WritesTheDocumentedKeys) {
  const json doc = json::parse(serializeProject(sampleProject()));
  EXPECT_EQ(doc["format"], "vantage-project");
  EXPECT_EQ(doc["version"], 1);
  EXPECT_EQ(doc["site"], "sites/rooftop.site.json");
  EXPECT_EQ(doc["source"]["kind"], "live");
  EXPECT_EQ(doc["source"]["simulator"]["sensor_profile"], "mems");
  EXPECT_EQ(doc["source"]["recording"]["path"], "recordings/morning");
  EXPECT_EQ(doc["source"]["live"]["udp_port"], 6001);
  EXPECT_EQ(doc["source"]["live"]["bind_address"], "0.0.0.0");
  // A model as it is in its file stays a plain path; a placed one says how it is placed.
  EXPECT_EQ(doc["models"][0], "models/tower.gltf");
  EXPECT_EQ(doc["models"][1]["path"], "models/bridge.glb");
  EXPECT_EQ(doc["models"][1]["units"], "mm");
  EXPECT_EQ(doc["models"][1]["up_axis"], "z");
  EXPECT_EQ(doc["models"][1]["position_m"][2], 30.125);
  EXPECT_EQ(doc["models"][1]["azimuth_deg"], 12.5);
}

TEST(ProjectFile, OptionalKeysTakeTheirDefaults) {
  const Project p = parseProject(minimalDocument().dump());
  expectEqual(p, [] {
    Project expected;
    expected.name = "demo";
    return expected;
  }());
}

TEST(ProjectFile, AcceptsADeviceIndexWrittenAsANumber) {
  json doc = minimalDocument();
  doc["source"]["live"] = {{"camera", 2}};
  EXPECT_EQ(parseProject(doc.dump()).source.live.camera, "2");
}

// A shared project that names a GStreamer pipeline as its camera (and claims an opt-in):
// it loads, keeps the string, and opening its live source runs nothing.
TEST(ProjectFile, APipelineCameraInAProjectIsNeverOpened) {
  TempDir tmp;
  const std::string target = (tmp / "written-by-the-pipeline.bin").string();
  json doc = minimalDocument();
  doc["source"]["kind"] = "live";
  doc["source"]["live"] = {
      {"camera",
       "videotestsrc num-buffers=30 ! video/x-raw,width=640,height=480 ! tee name=t ! "
       "queue ! filesink location=" +
           target + " t. ! queue ! videoconvert ! appsink"},
      {"udp_port", 0},
      {"allow_pipeline", true},
      {"allowPipeline", true}};
  writeText(tmp / "project.json", doc.dump());
  Project p = loadProject((tmp / "project.json").string());
  EXPECT_THAT(p.source.live.camera, HasSubstr("filesink location=" + target));
  EXPECT_FALSE(p.source.live.allowPipeline);  // only the operator sets it
  EXPECT_THAT(serializeProject(p), Not(HasSubstr("allow")));
  try {
    openLiveSource(p.source.live);
    FAIL() << "opened";
  } catch (const LiveSourceError& e) {
    EXPECT_THAT(e.what(), HasSubstr("looks like a GStreamer pipeline"));
  }
  EXPECT_FALSE(std::filesystem::exists(target));
}

TEST(ProjectFile, MalformedDocumentsNameThePointer) {
  struct Case {
    const char* what;
    std::function<void(json&)> edit;
    std::string message;  // the whole message
  };
  const std::vector<Case> cases = {
      {"not an object", [](json& d) { d = json::array(); },
       "project.json: expected an object, got an array"},
      {"missing format", [](json& d) { d.erase("format"); }, "project.json: /format: missing"},
      {"another format", [](json& d) { d["format"] = "vantage-site"; },
       "project.json: /format: expected \"vantage-project\", got 'vantage-site': not a Vantage "
       "project file"},
      {"newer version", [](json& d) { d["version"] = 2; },
       "project.json: /version: the file is version 2, newer than this reader, which reads "
       "version 1: a newer Vantage is needed"},
      {"version as text", [](json& d) { d["version"] = "1"; },
       "project.json: /version: expected an integer, got a string"},
      {"version 0", [](json& d) { d["version"] = 0; },
       "project.json: /version: expected an integer from 1 to 9223372036854775807, got 0"},
      {"missing name", [](json& d) { d.erase("name"); }, "project.json: /name: missing"},
      {"missing site", [](json& d) { d.erase("site"); }, "project.json: /site: missing"},
      {"empty site", [](json& d) { d["site"] = ""; },
       "project.json: /site: expected a non-empty string"},
      {"models not an array", [](json& d) { d["models"] = "a.gltf"; },
       "project.json: /models: expected an array, got a string"},
      {"model not a string",
       [](json& d) {
         d["models"] = {"a.gltf", 3};
       },
       "project.json: /models/1: expected a path string or an object, got a number"},
      {"model without a path",
       [](json& d) {
         d["models"] = {{{"units", "mm"}}};
       },
       "project.json: /models/0/path: missing"},
      {"unknown unit",
       [](json& d) {
         d["models"] = {{{"path", "a.gltf"}, {"units", "yd"}}};
       },
       "project.json: /models/0/units: expected one of \"m\", \"cm\", \"mm\", \"ft\", "
       "\"in\", got 'yd'"},
      {"up axis x",
       [](json& d) {
         d["models"] = {{{"path", "a.gltf"}, {"up_axis", "x"}}};
       },
       "project.json: /models/0/up_axis: expected \"y\" or \"z\", got 'x'"},
      {"short position",
       [](json& d) {
         d["models"] = {{{"path", "a.gltf"}, {"position_m", {1, 2}}}};
       },
       "project.json: /models/0/position_m: expected [x, y, z] in metres"},
      {"turn as text",
       [](json& d) {
         d["models"] = {{{"path", "a.gltf"}, {"azimuth_deg", "90"}}};
       },
       "project.json: /models/0/azimuth_deg: expected a number, got a string"},
      {"missing source", [](json& d) { d.erase("source"); }, "project.json: /source: missing"},
      {"missing kind", [](json& d) { d["source"].erase("kind"); },
       "project.json: /source/kind: missing"},
      {"unknown kind", [](json& d) { d["source"]["kind"] = "camera"; },
       "project.json: /source/kind: unknown source kind 'camera' (expected \"simulator\", "
       "\"recording\" or \"live\")"},
      {"empty panorama for the simulator",
       [](json& d) {
         d["source"]["simulator"] = {{"panorama", ""}};
       },
       "project.json: /source/simulator/panorama: expected a non-empty string"},
      {"negative seed",
       [](json& d) {
         d["source"]["simulator"] = {{"seed", -1}};
       },
       "project.json: /source/simulator/seed: expected an unsigned integer, got -1"},
      {"seed as text",
       [](json& d) {
         d["source"]["simulator"] = {{"seed", "7"}};
       },
       "project.json: /source/simulator/seed: expected an unsigned integer, got a string"},
      {"fractional seed",
       [](json& d) {
         d["source"]["simulator"] = {{"seed", 1.5}};
       },
       "project.json: /source/simulator/seed: expected an unsigned integer, got 1.5"},
      {"zero fps",
       [](json& d) {
         d["source"]["simulator"] = {{"fps", 0}};
       },
       "project.json: /source/simulator/fps: expected a number above 0, got 0"},
      {"duration as text",
       [](json& d) {
         d["source"]["simulator"] = {{"duration_s", "1h"}};
       },
       "project.json: /source/simulator/duration_s: expected a number, got a string"},
      {"unknown profile",
       [](json& d) {
         d["source"]["simulator"] = {{"sensor_profile", "imu"}};
       },
       "project.json: /source/simulator/sensor_profile: unknown sensor profile 'imu' (known: "
       "\"fog\", \"mems\")"},
      {"simulator not an object", [](json& d) { d["source"]["simulator"] = 1; },
       "project.json: /source/simulator: expected an object, got a number"},
      {"recording without path",
       [](json& d) {
         d["source"]["kind"] = "recording";
         d["source"]["recording"] = json::object();
       },
       "project.json: /source/recording/path: missing"},
      {"recording kind, no recording", [](json& d) { d["source"]["kind"] = "recording"; },
       "project.json: /source/recording: missing"},
      {"port out of range",
       [](json& d) {
         d["source"]["live"] = {{"udp_port", 70000}};
       },
       "project.json: /source/live/udp_port: expected an integer from 0 to 65535, got 70000"},
      {"port as text",
       [](json& d) {
         d["source"]["live"] = {{"udp_port", "5555"}};
       },
       "project.json: /source/live/udp_port: expected an integer, got a string"},
      {"bad address",
       [](json& d) {
         d["source"]["live"] = {{"bind_address", "localhost"}};
       },
       "project.json: /source/live/bind_address: expected an IPv4 address such as \"127.0.0.1\" "
       "or \"0.0.0.0\", got 'localhost'"},
      {"negative camera",
       [](json& d) {
         d["source"]["live"] = {{"camera", -1}};
       },
       "project.json: /source/live/camera: expected an integer from 0 to 2147483647, got -1"},
      {"camera as bool",
       [](json& d) {
         d["source"]["live"] = {{"camera", true}};
       },
       "project.json: /source/live/camera: expected a device index or a path/URL string, got a "
       "boolean"},
  };
  for (const Case& c : cases) {
    json doc = minimalDocument();
    c.edit(doc);
    EXPECT_EQ(errorOf(doc), c.message) << c.what;
  }
}

TEST(ProjectFile, ReportsEveryProblemOnItsOwnLine) {
  json doc = minimalDocument();
  doc["source"]["simulator"] = {{"seed", -1}, {"fps", "fast"}};
  doc.erase("site");
  EXPECT_EQ(errorOf(doc),
            "project.json: /site: missing\n"
            "project.json: /source/simulator/seed: expected an unsigned integer, got -1\n"
            "project.json: /source/simulator/fps: expected a number, got a string");
}

TEST(ProjectFile, RefusesBrokenJsonAndDuplicateKeys) {
  EXPECT_THROW(
      {
        try {
          parseProject("{\"format\": \"vantage-project\",", "p.json");
        } catch (const ProjectFileError& e) {
          EXPECT_THAT(e.what(), HasSubstr("p.json: invalid JSON: parse error at line 1"));
          throw;
        }
      },
      ProjectFileError);
  std::string text = minimalDocument().dump();
  text.insert(1, "\"name\": \"first\", ");
  EXPECT_THROW(
      {
        try {
          parseProject(text, "p.json");
        } catch (const ProjectFileError& e) {
          EXPECT_STREQ(e.what(),
                       "p.json: duplicate key 'name' (each key may appear once per object)");
          throw;
        }
      },
      ProjectFileError);
}

TEST(ProjectFile, MissingFileNamesIt) {
  TempDir tmp;
  const std::string path = (tmp / "absent.json").string();
  try {
    loadProject(path);
    FAIL() << "loaded";
  } catch (const ProjectFileError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": cannot open: No such file or directory");
  }
}

TEST(ProjectFile, SaveRefusesWhatWouldNotLoadAndKeepsTheOldFile) {
  TempDir tmp;
  const std::string path = (tmp / "p.json").string();
  saveProject(sampleProject(), path);
  const std::string before = readText(path);
  Project bad = sampleProject();
  bad.source.simulator.fps = std::numeric_limits<double>::quiet_NaN();
  try {
    saveProject(bad, path);
    FAIL() << "saved";
  } catch (const ProjectFileError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": /source/simulator/fps: expected a number, got null");
  }
  EXPECT_EQ(readText(path), before);
}

TEST(ProjectFile, ResolvesPathsAgainstTheProjectFolder) {
  EXPECT_EQ(resolveProjectPath("/data/p/project.json", "site.json"), "/data/p/site.json");
  EXPECT_EQ(resolveProjectPath("/data/p/project.json", "../m/a.gltf"), "/data/m/a.gltf");
  EXPECT_EQ(resolveProjectPath("/data/p/project.json", "/abs/site.json"), "/abs/site.json");
  const std::string cwd = std::filesystem::current_path().string();
  EXPECT_EQ(resolveProjectPath("project.json", "site.json"), cwd + "/site.json");
}

TEST(FindPanorama, APathThatExistsComesFirst) {
  TempDir project, data;
  writeText(project / "city.exr", "near");
  writeText(data / "city.exr", "far");
  ScopedEnv env("VANTAGE_DATA_DIR", data.path().c_str());
  const std::string projectPath = (project / "p.json").string();
  EXPECT_EQ(findPanorama("city.exr", projectPath), (project / "city.exr").string());
  EXPECT_EQ(findPanorama((project / "city.exr").string(), "/elsewhere/p.json"),
            (project / "city.exr").string());
}

TEST(FindPanorama, TheEnvironmentOverridesTheBuildDataFolder) {
  TempDir project, data;
  writeText(data / "city.exr", "override");
  const std::string projectPath = (project / "p.json").string();
  {
    ScopedEnv env("VANTAGE_DATA_DIR", data.path().c_str());
    EXPECT_EQ(findPanorama("city.exr", projectPath), (data / "city.exr").string());
    // A name with folders is looked up by its file name.
    EXPECT_EQ(findPanorama("panoramas/city.exr", projectPath), (data / "city.exr").string());
  }
  const std::string builtIn = std::string(VANTAGE_DATA_DIR) + "/city.exr";
  if (!std::filesystem::exists(builtIn)) GTEST_SKIP() << builtIn << " is not set up";
  ScopedEnv env("VANTAGE_DATA_DIR", nullptr);
  EXPECT_EQ(findPanorama("city.exr", projectPath),
            std::filesystem::path(builtIn).lexically_normal().string());
}

TEST(FindPanorama, AMissingOneListsEveryPlaceLookedIn) {
  TempDir project, data;
  const std::string projectPath = (project / "p.json").string();
  ScopedEnv env("VANTAGE_DATA_DIR", data.path().c_str());
  try {
    findPanorama("nowhere.exr", projectPath);
    FAIL() << "found";
  } catch (const ProjectFileError& e) {
    const std::string builtIn =
        (std::filesystem::path(VANTAGE_DATA_DIR) / "nowhere.exr").lexically_normal().string();
    EXPECT_EQ(std::string(e.what()),
              "panorama 'nowhere.exr' not found; looked in: " + (project / "nowhere.exr").string() +
                  "; " + (data / "nowhere.exr").string() + " ($VANTAGE_DATA_DIR); " + builtIn +
                  " (the data folder of the build)");
  }
  ScopedEnv unset("VANTAGE_DATA_DIR", nullptr);
  try {
    findPanorama("nowhere.exr", projectPath);
    FAIL() << "found";
  } catch (const ProjectFileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("$VANTAGE_DATA_DIR (not set)"));
    EXPECT_THAT(e.what(), Not(HasSubstr((data / "nowhere.exr").string())));
  }
}

}  // namespace
}  // namespace vantage
