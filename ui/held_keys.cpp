#include "ui/held_keys.h"

#include <algorithm>

namespace vantage::ui {

void HeldKeys::take(const std::vector<KeyEvent>& events) {
  for (const KeyEvent& e : events) {
    Key& k = keys_[e.key];
    const bool held = !k.spans.empty() && k.spans.back().second < 0;
    if (e.release) {
      if (held) k.spans.back().second = e.tSec;
    } else if (!held) {
      k.spans.push_back({e.tSec, -1.0});  // a repeat of a key already down changes nothing
    }
  }
}

double HeldKeys::heldSec(int key, double nowSec) {
  const auto it = keys_.find(key);
  if (it == keys_.end()) return 0.0;
  Key& k = it->second;
  const double from = k.lastAskedSec < 0 ? -1e300 : k.lastAskedSec;
  k.lastAskedSec = nowSec;
  double total = 0.0;
  for (const auto& [down, up] : k.spans) {
    const double end = up < 0 ? nowSec : up;
    total += std::max(0.0, std::min(end, nowSec) - std::max(down, from));
  }
  // Keep only a span still held, from now on.
  const bool held = !k.spans.empty() && k.spans.back().second < 0;
  k.spans.clear();
  if (held) k.spans.push_back({nowSec, -1.0});
  return total;
}

}  // namespace vantage::ui
