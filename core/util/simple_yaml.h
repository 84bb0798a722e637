// The simple YAML that camera calibration files are written in: EuRoC's sensor.yaml, Kalibr's
// camchain and OpenCV's cv::FileStorage YAML. "key: value" lines nest by indentation;
// [lists] may run over several lines; '#' starts a comment; a tag alone ("!!opencv-matrix")
// opens a nested map like an empty value; "%YAML" directives and "---" are skipped. Block
// sequence items ("- ...") are skipped too (Kalibr's T_cam_imu rows, which no reader here
// needs). Keys come out flattened as "parent.child", values as their text.
#pragma once

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace vantage {

// Text that is not this simple YAML: what() is "line N: what is wrong".
class SimpleYamlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SimpleYaml {
 public:
  // Throws SimpleYamlError for a duplicate key, a [list] not closed, or bytes that are not
  // text (NUL and other control characters but tab, CR and LF).
  static SimpleYaml parse(std::string_view text);

  bool has(const std::string& key) const { return values_.count(key) != 0; }
  // The value's text as written (a list with its brackets); nullopt when the key is missing.
  std::optional<std::string> raw(const std::string& key) const;
  // The value without its quotes ("..." or '...') and a leading tag.
  std::optional<std::string> text(const std::string& key) const;
  // The items of a [list] value, trimmed and split at its top-level commas; nullopt when the
  // key is missing or its value is not a [list].
  std::optional<std::vector<std::string>> list(const std::string& key) const;
  // Every flattened key with a value, sorted.
  std::vector<std::string> keys() const;

 private:
  std::map<std::string, std::string> values_;
};

}  // namespace vantage
