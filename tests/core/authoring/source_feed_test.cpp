// The tool's source feed hands the image view the colour frame when the source has one (the
// simulator on a colour panorama, a colour recording), and the grey frame the matcher sees
// when asked for it or when there is no colour.
#include "core/authoring/source_feed.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/authoring/authoring_session.h"
#include "core/authoring/project_source.h"
#include "core/io/recording.h"
#include "core/sim/simulator.h"
#include "core/site/site_file.h"
#include "tests/core/demo_project_fixture.h"

namespace vantage {
namespace {

using test::TempDir;

// The colour frame's grey against the grey frame: mean absolute difference.
double colourGreyDiff(const cv::Mat& colour, const cv::Mat& grey) {
  cv::Mat g, diff;
  cv::cvtColor(colour, g, cv::COLOR_BGR2GRAY);
  cv::absdiff(g, grey, diff);
  return cv::mean(diff)[0];
}

// How much the channels differ (0 for a grey image shown as colour).
double channelSpread(const cv::Mat& bgr) {
  std::vector<cv::Mat> c;
  cv::split(bgr, c);
  return cv::norm(c[0], c[2], cv::NORM_L1) / static_cast<double>(bgr.total());
}

TEST(SourceFeed, TheToolsSimulatorGivesTheViewColour) {
  TempDir dir;
  test::useStateDir(dir);
  AuthoringSessionOptions o;
  o.startPaused = true;
  o.recentFilesPath = "";
  AuthoringSession s(o);
  ASSERT_TRUE(s.open(test::copyDemoProject(dir)));
  while (!s.source().hasFrame()) {
    s.source().stepOne();
    ASSERT_TRUE(s.waitForFrame(0.0)) << s.source().error();
  }
  const SourceFeed& feed = s.source();
  ASSERT_EQ(feed.frameImage().type(), CV_8UC1);
  ASSERT_EQ(feed.frameColour().type(), CV_8UC3);
  EXPECT_EQ(feed.frameColour().size(), feed.frameImage().size());
  EXPECT_GT(channelSpread(feed.frameColour()), 3.0);
  EXPECT_LT(colourGreyDiff(feed.frameColour(), feed.frameImage()), 4.0);
  EXPECT_EQ(feed.frameForView(true).data, feed.frameColour().data);
  EXPECT_EQ(feed.frameForView(false).data, feed.frameImage().data);

  // The grey frame is the simulator's without colour, bit for bit.
  SimulatorOptions so =
      simulatorOptionsFor(s.files().project().source.simulator, s.files().projectPath(), s.site());
  Simulator plain(so);
  ASSERT_TRUE(plain.seek(feed.frameIndex()));
  SourceStep step;
  ASSERT_TRUE(plain.next(step));
  EXPECT_TRUE(step.colour.empty());
  EXPECT_EQ(cv::norm(step.image, feed.frameImage(), cv::NORM_INF), 0);
}

TEST(SourceFeed, AColourRecordingGivesTheViewColourAndAGreyOneDoesNot) {
  TempDir dir;
  test::useStateDir(dir);
  const std::string projectPath = test::copyDemoProject(dir);
  const Project project = loadProject(projectPath);
  const Site site = loadSite((dir / "site.json").string());
  for (const bool colour : {true, false}) {
    SimulatorOptions so = simulatorOptionsFor(project.source.simulator, projectPath, site);
    so.durationSec = 0.2;
    so.renderColour = colour;
    Simulator sim(so);
    const std::string recPath = (dir / (colour ? "colour" : "grey")).string();
    {
      RecordingWriter writer(recPath, sim.recordingMeta(FrameStorage::kPngSequence));
      SourceStep step;
      while (sim.next(step)) writer.add(step);
      writer.finish();
    }
    SourceSettings settings;
    settings.kind = SourceKind::kRecording;
    settings.recordingPath = recPath;
    SourceFeedOptions fo;
    fo.startPaused = true;
    SourceFeed feed(settings, projectPath, site, fo, nullptr);
    feed.stepOne();
    ASSERT_TRUE(feed.waitNewest()) << feed.error();
    ASSERT_EQ(feed.frameImage().type(), CV_8UC1);
    if (colour) {
      ASSERT_EQ(feed.frameColour().type(), CV_8UC3);
      EXPECT_GT(channelSpread(feed.frameColour()), 3.0);
      EXPECT_LT(colourGreyDiff(feed.frameColour(), feed.frameImage()), 4.0);
      EXPECT_EQ(feed.frameForView(true).data, feed.frameColour().data);
    } else {
      EXPECT_TRUE(feed.frameColour().empty());
      EXPECT_EQ(feed.frameForView(true).data, feed.frameImage().data);  // grey: nothing else
    }
  }
}

}  // namespace
}  // namespace vantage
