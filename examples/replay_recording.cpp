// A C++ application on the installed field runtime (find_package(Vantage), Vantage::runtime):
// opens a site, feeds a recording's sensor samples and frames in time order as a live
// application would hand them over, and prints the corrected orientation twice a second;
// at the end, its error against the recording's truth when the recording has one.
//
//   replay_recording SITE RECORDING
//
// Offline the frames come faster than real time, so each is matched before the next one is
// handed in (FieldRuntime::flush); live, a frame that arrives while the matcher is busy
// replaces the one waiting.
#include <cstdio>
#include <exception>
#include <optional>

#include "core/field/field_runtime.h"
#include "core/io/recording.h"

using namespace vantage;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s SITE RECORDING\n", argv[0]);
    return 2;
  }
  try {
    std::unique_ptr<FieldRuntime> runtime = FieldRuntime::open(argv[1]);
    const Recording recording = Recording::open(argv[2]);
    FrameReader frames(recording);
    const std::vector<SensorSample>& samples = recording.sensor();
    const std::vector<int64_t>& frameTimes = recording.frameTimesNs();

    size_t nextSample = 0;
    int64_t nextPrintNs = frameTimes.empty() ? 0 : frameTimes.front();
    double lastErrorDeg = -1;
    for (size_t f = 0; f < frameTimes.size(); ++f) {
      const int64_t t = frameTimes[f];
      // The samples up to the frame's time, then the frame.
      for (; nextSample < samples.size() && samples[nextSample].tNs <= t; ++nextSample)
        runtime->addSensorSample(samples[nextSample]);
      runtime->flush();
      std::string why;
      if (runtime->addFrame(t, frames.read(static_cast<int64_t>(f)), &why) != FieldInput::kTaken)
        std::fprintf(stderr, "frame %zu refused: %s\n", f, why.c_str());
      runtime->flush();

      const std::optional<FieldPose> pose = runtime->poseAt(t);
      if (!pose) continue;
      if (const std::optional<TruthSample> truth = interpolateTruth(recording.truth(), t))
        lastErrorDeg = radToDeg(truth->R_VW.angularDistance(pose->R_VW));
      if (t >= nextPrintNs) {
        nextPrintNs += 500'000'000;
        const EulerZXY e = toEuler(toMatrix(pose->R_VW));
        std::printf(
            "t %7.3f s  R_VW azimuth %8.3f pitch %7.3f roll %7.3f deg  landmarks used %d  "
            "correction %.3f deg\n",
            static_cast<double>(t - frameTimes.front()) * 1e-9, e.azimuthDeg, e.pitchDeg, e.rollDeg,
            pose->landmarksUsed, pose->correctionDeg);
      }
    }
    const FieldStatus s = runtime->status(frameTimes.empty() ? 0 : frameTimes.back());
    std::printf("%lld frames, %lld matched, %lld updates, %lld samples\n",
                static_cast<long long>(s.frames), static_cast<long long>(s.framesProcessed),
                static_cast<long long>(s.updates), static_cast<long long>(s.samples));
    if (lastErrorDeg >= 0)
      std::printf("error against the truth at the end: %.4f deg\n", lastErrorDeg);
    return s.updates > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
