// The calibration assistant on the courtyard (projects/courtyard), driven as the operator
// drives it: capture during the hold with theta_SV 0, then at 8 head orientations (the
// manual head, looking up and down, tilted) each model vertex in view clicked where the
// building corner is seen: its projection at the true pose plus the click's own error
// (Gaussian, 1 px). Issue bar: theta_SV within 0.3 deg, 1 sigma <= 0.3 deg.
#include "core/authoring/assistant_observations.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <vector>

#include "core/authoring/authoring_session.h"
#include "tests/core/authoring/manual_head_fixture.h"
#include "tests/core/demo_project_fixture.h"

namespace vantage {
namespace {

using test::stepFrames;
using test::TempDir;
using Pose = test::HeadPose;

// Eight views about the garage, the outbuilding and the house, pitched and tilted.
const std::vector<Pose> kViews = {{-10, -4, -25}, {10, 8, -12}, {8, -5, 0},    {-8, 10, 12},
                                  {0, 12, 25},    {12, 2, 35},  {-12, 6, -35}, {6, -3, 5}};

TEST(AssistantObservations, FitsThetaSVOnTheCourtyardFromEightViews) {
  for (uint64_t seed : {1u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    TempDir dir;
    test::useStateDir(dir);
    AuthoringSessionOptions o;
    o.startPaused = true;
    o.recentFilesPath = "";
    AuthoringSession s(o);
    const std::string path = test::copyReadyProject(dir, "courtyard");
    Project project = loadProject(path);
    project.source.simulator.seed = seed;
    saveProject(project, path);
    ASSERT_TRUE(s.open(path));
    stepFrames(s, 3);
    ASSERT_TRUE(s.calibration().capture());
    const double trueThetaSV = s.source().simulatorTruth()->thetaSVDeg;
    s.setManualHead(true);
    stepFrames(s, 2);
    const PinholeCamera camera(s.site().camera);
    std::mt19937 rng(static_cast<unsigned>(seed));
    std::normal_distribution<double> clickPx(0.0, 1.0);

    Pose at;
    int views = 0;
    for (const Pose& p : kViews) {
      test::turnHeadTo(s, at, p, 3);
      int clicked = 0;
      for (const WireframeVertex& v : s.wireframes().vertices()) {
        const Vec3 d = v.pointW - s.site().viewpointW;
        const Projection drawn = camera.project(s.calibration().overlayR_VW() * d);
        const Projection seen = camera.project(*s.source().frameTruthR_VW() * d);
        if (!drawn.inImage() || !seen.inImage()) continue;
        if (!s.assistant().pickVertex(drawn.pixel, 0.5) ||
            *s.assistant().pickedVertex() != v.pointId)
          continue;
        ASSERT_TRUE(s.assistant().addObservation(seen.pixel + Vec2(clickPx(rng), clickPx(rng))));
        ++clicked;
      }
      views += clicked > 0;
    }
    EXPECT_EQ(views, static_cast<int>(kViews.size()));
    const AssistantReadiness ready = s.assistant().readiness();
    EXPECT_TRUE(ready.advice.empty()) << ready.advice;
    ASSERT_TRUE(s.assistant().fit(CalibrationRefinement::kThetaSV));
    const CalibrationFit& fit = *s.assistant().lastFit();
    ASSERT_TRUE(fit.ok) << fit.why;
    std::printf(
        "courtyard seed %llu: %d observations of %d points in %d views, rms %.2f -> %.2f px, "
        "theta_SV %.3f (truth %.3f, error %+.3f) +- %.3f deg\n",
        static_cast<unsigned long long>(seed), fit.observations, fit.points, views, fit.rmsBeforePx,
        fit.rmsAfterPx, fit.calibration.thetaSVDeg, trueThetaSV,
        fit.calibration.thetaSVDeg - trueThetaSV, fit.thetaSVStdDeg);
    EXPECT_NEAR(fit.calibration.thetaSVDeg, trueThetaSV, 0.3);
    EXPECT_LE(fit.thetaSVStdDeg, 0.3);
  }
}

}  // namespace
}  // namespace vantage
