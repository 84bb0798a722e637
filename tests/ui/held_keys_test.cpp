// A held key counts the time it was really down in each frame, whatever the frame rate.
#include "ui/held_keys.h"

#include <gtest/gtest.h>

namespace vantage::ui {
namespace {

KeyEvent press(int key, double tSec, bool repeat = false) {
  KeyEvent e;
  e.key = key;
  e.tSec = tSec;
  e.repeat = repeat;
  return e;
}
KeyEvent release(int key, double tSec) {
  KeyEvent e = press(key, tSec);
  e.release = true;
  return e;
}

// 0.6 s of a key at 5 frames/s: 0.6 s in all, not the 0.8 s of the four frames that saw it.
TEST(HeldKeys, AKeyHeldAcrossSlowFramesCountsItsRealTime) {
  const int I = keys::letter('I');
  HeldKeys h;
  EXPECT_EQ(h.heldSec(I, 0.0), 0.0);
  double total = 0.0;
  // Frames at 0.2 s intervals; pressed at 0.15, repeats, released at 0.75.
  const std::vector<std::vector<KeyEvent>> frames = {
      {press(I, 0.15)}, {press(I, 0.35, true)}, {press(I, 0.55, true)}, {release(I, 0.75)}, {}};
  for (size_t f = 0; f < frames.size(); ++f) {
    h.take(frames[f]);
    total += h.heldSec(I, 0.2 * static_cast<double>(f + 1));
  }
  EXPECT_NEAR(total, 0.6, 1e-12);
}

TEST(HeldKeys, PressAndReleaseWithinOneFrameStillCounts) {
  const int J = keys::letter('J');
  HeldKeys h;
  h.heldSec(J, 1.0);
  h.take({press(J, 1.02), release(J, 1.07), press(J, 1.10), release(J, 1.12)});
  EXPECT_NEAR(h.heldSec(J, 1.2), 0.07, 1e-12);
  EXPECT_EQ(h.heldSec(J, 1.4), 0.0);
}

TEST(HeldKeys, AKeyStillDownKeepsCountingUntilReleasedOrCleared) {
  const int L = keys::letter('L');
  HeldKeys h;
  h.take({press(L, 2.0)});
  EXPECT_NEAR(h.heldSec(L, 2.5), 0.5, 1e-12);
  EXPECT_NEAR(h.heldSec(L, 3.0), 0.5, 1e-12);
  h.clear();
  EXPECT_EQ(h.heldSec(L, 4.0), 0.0);
}

}  // namespace
}  // namespace vantage::ui
