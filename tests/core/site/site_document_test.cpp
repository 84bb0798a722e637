#include "core/site/site_document.h"

#include <gtest/gtest.h>

namespace vantage {
namespace {

Landmark landmark(int id, const std::string& label) {
  Landmark lm;
  lm.id = id;
  lm.label = label;
  lm.tmpl = cv::Mat(8, 8, CV_8UC1, cv::Scalar(id));
  return lm;
}

TEST(SiteDocument, UndoRedoRestoresEveryStep) {
  SiteDocument doc;
  EXPECT_FALSE(doc.canUndo());
  EXPECT_FALSE(doc.dirty());
  doc.execute(commands::addLandmark(landmark(0, "spire")));
  doc.execute(commands::addLandmark(landmark(1, "crane")));
  doc.execute(commands::renameLandmark(0, "church spire"));
  doc.execute(commands::setLandmarkEnabled(1, false));
  doc.execute(commands::removeLandmark(0));
  ASSERT_EQ(doc.site().landmarks.size(), 1u);
  EXPECT_FALSE(doc.site().landmarks[0].enabled);
  EXPECT_EQ(doc.undoDescription(), "Delete landmark 0");

  doc.undo();  // the deleted landmark comes back in its place, renamed
  ASSERT_EQ(doc.site().landmarks.size(), 2u);
  EXPECT_EQ(doc.site().landmarks[0].label, "church spire");
  doc.undo();
  EXPECT_TRUE(doc.site().landmarks[1].enabled);
  doc.undo();
  EXPECT_EQ(doc.site().landmarks[0].label, "spire");
  doc.undo();
  doc.undo();
  EXPECT_TRUE(doc.site().landmarks.empty());
  EXPECT_FALSE(doc.canUndo());

  for (int i = 0; i < 5; ++i) doc.redo();
  ASSERT_EQ(doc.site().landmarks.size(), 1u);
  EXPECT_EQ(doc.site().landmarks[0].id, 1);
  EXPECT_FALSE(doc.canRedo());
}

TEST(SiteDocument, NewEditDiscardsRedo) {
  SiteDocument doc;
  doc.execute(commands::addLandmark(landmark(0, "a")));
  doc.undo();
  EXPECT_TRUE(doc.canRedo());
  doc.execute(commands::addLandmark(landmark(5, "b")));
  EXPECT_FALSE(doc.canRedo());
  ASSERT_EQ(doc.site().landmarks.size(), 1u);
  EXPECT_EQ(doc.site().landmarks[0].id, 5);
}

TEST(SiteDocument, ThetaSVNudgesMergeIntoOneStepAndFollowEq11) {
  SiteDocument doc;
  SensorCalibration c = SensorCalibration::fromAlignment(30.0, fromEuler(1, 2, 50), 0.0);
  doc.execute(commands::setCalibration(c, {true, "2026-12-13T07:00:00Z", "test"}));
  const double thetaTW0 = doc.site().calibration.thetaTWDeg;
  for (int i = 1; i <= 10; ++i) doc.execute(commands::setThetaSV(0.1 * i));
  EXPECT_NEAR(doc.site().calibration.thetaSVDeg, 1.0, 1e-12);
  EXPECT_NEAR(doc.site().calibration.thetaTWDeg, thetaTW0 + 1.0, 1e-9);
  doc.undo();  // all ten nudges at once
  EXPECT_NEAR(doc.site().calibration.thetaSVDeg, 0.0, 1e-12);
  EXPECT_NEAR(doc.site().calibration.thetaTWDeg, thetaTW0, 1e-9);
  doc.undo();
  EXPECT_FALSE(doc.site().calibrationInfo.calibrated);
}

TEST(SiteDocument, DirtyFollowsTheSavedState) {
  SiteDocument doc;
  doc.execute(commands::setSiteInfo("Rooftop", ""));
  EXPECT_TRUE(doc.dirty());
  doc.markSaved();
  EXPECT_FALSE(doc.dirty());
  doc.execute(commands::setThetaSV(0.1));
  doc.execute(commands::setThetaSV(0.2));  // merges, but not into the saved step
  EXPECT_TRUE(doc.dirty());
  doc.undo();
  EXPECT_FALSE(doc.dirty());  // back at the saved state
  doc.undo();
  EXPECT_TRUE(doc.dirty());
  doc.execute(commands::setSiteInfo("Other", ""));  // the saved state is now unreachable
  doc.undo();
  EXPECT_TRUE(doc.dirty());
  const uint64_t rev = doc.revision();
  doc.redo();
  EXPECT_GT(doc.revision(), rev);
}

TEST(SiteDocument, AGroupOfCommandsIsOneUndoStep) {
  SiteDocument doc;
  doc.execute(commands::addLandmark(landmark(0, "spire")));
  doc.markSaved();
  {
    SiteDocument::Group group(doc, "Accept 3 suggested landmarks");
    doc.execute(commands::addLandmark(landmark(1, "crane")));
    EXPECT_TRUE(doc.dirty());  // the group's edits count before it closes
    doc.execute(commands::addLandmark(landmark(2, "mast")));
    doc.execute(commands::renameLandmark(0, "church spire"));
  }
  ASSERT_EQ(doc.site().landmarks.size(), 3u);
  EXPECT_TRUE(doc.dirty());
  EXPECT_EQ(doc.undoDescription(), "Accept 3 suggested landmarks");

  const uint64_t rev = doc.revision();
  doc.undo();  // one undo restores all three
  EXPECT_GT(doc.revision(), rev);
  ASSERT_EQ(doc.site().landmarks.size(), 1u);
  EXPECT_EQ(doc.site().landmarks[0].label, "spire");
  EXPECT_FALSE(doc.dirty());  // back at the saved state
  EXPECT_EQ(doc.undoDescription(), "Add landmark 0 'spire'");
  EXPECT_EQ(doc.redoDescription(), "Accept 3 suggested landmarks");

  doc.redo();  // one redo reapplies all three
  ASSERT_EQ(doc.site().landmarks.size(), 3u);
  EXPECT_EQ(doc.site().landmarks[0].label, "church spire");
  EXPECT_EQ(doc.site().landmarks[2].label, "mast");
  EXPECT_TRUE(doc.dirty());
  EXPECT_FALSE(doc.canRedo());
  doc.markSaved();
  EXPECT_FALSE(doc.dirty());
  doc.undo();
  EXPECT_TRUE(doc.dirty());
  doc.redo();
  EXPECT_FALSE(doc.dirty());

  // Nested groups are one step; an empty group records nothing.
  doc.beginGroup("outer");
  doc.beginGroup("inner");
  doc.execute(commands::setLandmarkEnabled(1, false));
  doc.endGroup();
  doc.execute(commands::setLandmarkEnabled(2, false));
  doc.endGroup();
  EXPECT_EQ(doc.undoDescription(), "outer");
  { SiteDocument::Group empty(doc, "nothing"); }
  EXPECT_EQ(doc.undoDescription(), "outer");
  doc.undo();
  EXPECT_TRUE(doc.site().landmarks[1].enabled);
  EXPECT_TRUE(doc.site().landmarks[2].enabled);
  EXPECT_FALSE(doc.dirty());
}

TEST(SiteDocument, InvalidEditChangesNothing) {
  SiteDocument doc;
  doc.execute(commands::addLandmark(landmark(0, "a")));
  EXPECT_THROW(doc.execute(commands::addLandmark(landmark(0, "dup"))), std::invalid_argument);
  EXPECT_THROW(doc.execute(commands::removeLandmark(42)), std::invalid_argument);
  EXPECT_THROW(doc.execute(commands::renameLandmark(42, "x")), std::invalid_argument);
  EXPECT_EQ(doc.site().landmarks.size(), 1u);
  EXPECT_EQ(doc.undoDescription(), "Add landmark 0 'a'");
}

}  // namespace
}  // namespace vantage
