// A JSON value that a header can hold without including <nlohmann/json.hpp>, the heaviest
// header of the build (3-6 s of compile time in every file that includes it, more than
// Eigen and OpenCV together): the value lives behind a pointer, copied with its holder.
// Files that read or build the value include <nlohmann/json.hpp> themselves.
#pragma once

#include <memory>
#include <nlohmann/json_fwd.hpp>

namespace vantage {

class JsonValue {
 public:
  JsonValue();                             // null
  JsonValue(const nlohmann::json& value);  // implicit, as the json it replaces
  // Copies (a move copies too: the value is never absent).
  JsonValue(const JsonValue& other);
  JsonValue& operator=(const JsonValue& other);
  ~JsonValue();

  const nlohmann::json& get() const { return *value_; }
  nlohmann::json& get() { return *value_; }
  bool operator==(const JsonValue& other) const;

 private:
  std::unique_ptr<nlohmann::json> value_;  // never null
};

}  // namespace vantage
