// Messages for the operator (a failed open, a save error, a refused action), oldest first;
// the view pops them.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "core/authoring/action_result.h"
#include "core/util/message_text.h"

namespace vantage {

class OperatorMessages {
 public:
  // Messages quote file text (names, paths, bad values): control characters are escaped.
  void report(const std::string& message) { messages_.push_back(displaySafe(message)); }
  // Reports a failed result as "context: why"; true when it succeeded.
  template <typename T>
  bool check(const Result<T>& result, const std::string& context) {
    if (!result) report(context + ": " + result.why());
    return result.ok();
  }
  std::vector<std::string> take() {
    std::vector<std::string> out;
    out.swap(messages_);
    return out;
  }

 private:
  std::vector<std::string> messages_;
};

}  // namespace vantage
