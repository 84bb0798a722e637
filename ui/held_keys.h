// How long keys were held during each UI frame, from the press and release times of the
// key events, so that a held key turns the head by rate x the time it was really down: at
// a low frame rate, sampling "is it down now" once per frame counts the whole frame before
// the press and after the release.
#pragma once

#include <map>
#include <vector>

#include "ui/keys.h"

namespace vantage::ui {

class HeldKeys {
 public:
  // The frame's key events (presses, repeats and releases, with their times).
  void take(const std::vector<KeyEvent>& events);
  // Seconds `key` was down between the previous call's nowSec and this one's; call once per
  // frame for every key asked about, after take().
  double heldSec(int key, double nowSec);
  // Forgets every key (the window lost focus: releases may never arrive).
  void clear() { keys_.clear(); }

 private:
  struct Key {
    std::vector<std::pair<double, double>> spans;  // [down, up) since last asked; up < 0: held
    double lastAskedSec = -1.0;
  };
  std::map<int, Key> keys_;
};

}  // namespace vantage::ui
