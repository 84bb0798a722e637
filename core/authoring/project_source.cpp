#include "core/authoring/project_source.h"

#include "core/io/live_source.h"
#include "core/io/recording.h"
#include "core/replay/replay.h"
#include "core/util/message_text.h"

namespace vantage {

SimulatorOptions simulatorOptionsFor(const SimulatorSettings& settings,
                                     const std::string& projectPath, const Site& site) {
  SimulatorOptions o;
  o.panoramaPath = findPanorama(settings.panorama, projectPath);
  o.camera = site.camera;
  o.fps = settings.fps;
  o.durationSec = settings.durationSec;
  o.seed = settings.seed;
  o.sensor = sensorProfile(settings.sensorProfile);
  if (settings.tiltErrorDeg >= 0) o.sensor.tiltErrorDeg = settings.tiltErrorDeg;
  o.head.initialAzimuthDeg = settings.initialAzimuthDeg;
  o.head.holdSec = settings.holdSec;
  return o;
}

std::unique_ptr<Source> openProjectSource(const SourceSettings& settings,
                                          const std::string& projectPath, const Site& site,
                                          std::shared_ptr<const HeadPoseProvider> headPose,
                                          std::vector<std::string>* warnings) {
  switch (settings.kind) {
    case SourceKind::kSimulator: {
      SimulatorOptions o = simulatorOptionsFor(settings.simulator, projectPath, site);
      o.headPose = std::move(headPose);
      return std::make_unique<Simulator>(o);
    }
    case SourceKind::kRecording: {
      const std::string dir = resolveProjectPath(projectPath, settings.recordingPath);
      Recording recording = Recording::open(dir);
      // Landmarks captured from frames of another camera would be saved with wrong
      // directions: refused as vantage-track refuses them.
      if (std::string m = cameraMismatch(site.camera, inQuotes(site.name), recording.meta().camera,
                                         "recording " + dir);
          !m.empty())
        throw SourceMismatchError(m);
      if (warnings) {
        for (const std::string& w : recording.warnings())
          warnings->push_back("recording " + dir + ": " + w);
      }
      return makeRecordingSource(std::move(recording));
    }
    case SourceKind::kLive: {
      LiveSourceOptions live = settings.live;
      live.intrinsics = site.camera;
      return openLiveSource(live);
    }
  }
  return nullptr;
}

}  // namespace vantage
