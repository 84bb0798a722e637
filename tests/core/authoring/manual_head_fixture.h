// The simulator's head turned by hand in a headless session, as the operator's keys turn it:
// poses relative to theta_VW^0, each reached by one turn from the last, then frames stepped.
#pragma once

#include <gtest/gtest.h>

#include "core/authoring/authoring_session.h"

namespace vantage::test {

struct HeadPose {
  double rollDeg = 0.0, pitchDeg = 0.0, azimuthDeg = 0.0;  // azimuth from theta_VW^0
};

// Steps a paused source `frames` frames and takes each one.
inline void stepFrames(AuthoringSession& s, int frames) {
  for (int i = 0; i < frames; ++i) {
    s.source().stepOne();
    ASSERT_TRUE(s.waitForFrame(0.0)) << s.source().error();
  }
}

// Turns the manual head from `at` to `to`, then steps `frames` frames; `at` becomes `to`.
inline void turnHeadTo(AuthoringSession& s, HeadPose& at, const HeadPose& to, int frames) {
  s.source().turnHead(to.azimuthDeg - at.azimuthDeg, to.pitchDeg - at.pitchDeg,
                      to.rollDeg - at.rollDeg);
  at = to;
  stepFrames(s, frames);
}

}  // namespace vantage::test
