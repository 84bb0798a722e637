// The one error style of the authoring tool's actions: an action either did what it was asked
// (with its value, if it has one) or says why not, in words for the operator ("calibrate
// first (Space)", "site.json: /landmarks/3/template: expected 50x50, got 49x50"). The file
// readers and writers below throw their typed errors; the actions catch them at this
// boundary, so no exception reaches the frame loop.
#pragma once

#include <cassert>
#include <optional>
#include <string>
#include <utility>

namespace vantage {

// Why an action did nothing; converts to any Result.
struct Failure {
  std::string why;
};

// The value of an action that has none.
struct Done {};

// Invariant: exactly one of a value and a (non-empty) reason.
template <typename T = Done>
class Result {
 public:
  Result(T value) : value_(std::move(value)) {}             // NOLINT: done, with its value
  Result(Failure failure) : why_(std::move(failure.why)) {  // NOLINT: not done
    assert(!why_.empty());
  }

  bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }
  const T& value() const {
    assert(ok());
    return *value_;
  }
  const T& operator*() const { return value(); }
  const T* operator->() const { return &value(); }
  // Why it was not done; empty when ok().
  const std::string& why() const { return why_; }

 private:
  std::optional<T> value_;
  std::string why_;
};

// The result of an action without a value.
using Status = Result<Done>;

}  // namespace vantage
