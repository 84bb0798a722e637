#include "core/util/simple_yaml.h"

#include <utility>

#include "core/util/message_text.h"
#include "core/util/text.h"

namespace vantage {

namespace {

[[noreturn]] void fail(int line, const std::string& what) {
  throw SimpleYamlError("line " + std::to_string(line) + ": " + what);
}

// The line up to its comment: '#' at the start or after a blank, outside quotes.
std::string_view withoutComment(std::string_view line) {
  char quote = 0;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#' && (i == 0 || line[i - 1] == ' ' || line[i - 1] == '\t')) {
      return line.substr(0, i);
    }
  }
  return line;
}

std::string_view unquoted(std::string_view v) {
  if (v.size() >= 2 && (v.front() == '"' || v.front() == '\'') && v.back() == v.front())
    return v.substr(1, v.size() - 2);
  return v;
}

// '[' minus ']' outside quotes.
int bracketBalance(std::string_view s) {
  int depth = 0;
  char quote = 0;
  for (const char c : s) {
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[') {
      ++depth;
    } else if (c == ']') {
      --depth;
    }
  }
  return depth;
}

// The colon that ends a key: the first ':' followed by a blank or the line's end, outside
// quotes (so "rostopic: /cam0/image_raw" and "time: 12:30" split at the first one).
size_t keyColon(std::string_view s) {
  char quote = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == ':' && (i + 1 == s.size() || s[i + 1] == ' ' || s[i + 1] == '\t')) {
      return i;
    }
  }
  return std::string_view::npos;
}

}  // namespace

SimpleYaml SimpleYaml::parse(std::string_view text) {
  SimpleYaml out;
  std::map<std::string, int> definedAt;
  std::vector<std::pair<size_t, std::string>> parents;  // (indent, flattened key)
  std::string openKey, openValue;                       // a [list] still open
  int openLine = 0;
  auto define = [&](const std::string& key, std::string value, int line) {
    if (const auto it = definedAt.find(key); it != definedAt.end())
      fail(line,
           "duplicate key " + inQuotes(key) + " (also on line " + std::to_string(it->second) + ")");
    definedAt[key] = line;
    out.values_[key] = std::move(value);
  };

  int lineNo = 0;
  for (size_t from = 0; from <= text.size();) {
    const size_t nl = text.find('\n', from);
    const std::string_view whole =
        text.substr(from, nl == std::string_view::npos ? std::string_view::npos : nl - from);
    from = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++lineNo;
    for (const char ch : whole) {
      const unsigned char c = static_cast<unsigned char>(ch);
      if ((c < 0x20 && c != '\t' && c != '\r') || c == 0x7f)
        fail(lineNo, "not text (a byte " + printable(std::string_view(&ch, 1)) + ")");
    }
    const std::string_view line = withoutComment(whole);
    if (!openKey.empty()) {
      openValue += " ";
      openValue += trim(line);
      if (bracketBalance(openValue) <= 0) {
        define(openKey, openValue, openLine);
        openKey.clear();
      }
      continue;
    }
    const std::string_view content = trim(line);
    if (content.empty() || content.front() == '%' || content.rfind("---", 0) == 0 ||
        content == "..." || content.front() == '-')
      continue;
    const size_t indent = line.find_first_not_of(" \t");
    const size_t colon = keyColon(content);
    if (colon == std::string_view::npos) continue;  // a bare scalar: nothing to name it by
    const std::string key(unquoted(trim(content.substr(0, colon))));
    std::string_view value = trim(content.substr(colon + 1));
    while (!parents.empty() && parents.back().first >= indent) parents.pop_back();
    std::string full = parents.empty() ? key : parents.back().second + "." + key;
    // A tag alone opens a map (OpenCV's "camera_matrix: !!opencv-matrix").
    if (!value.empty() && value.front() == '!' && value.find(' ') == std::string_view::npos)
      value = {};
    if (value.empty()) {
      if (definedAt.count(full))
        fail(lineNo, "duplicate key " + inQuotes(full) + " (also on line " +
                         std::to_string(definedAt[full]) + ")");
      definedAt[full] = lineNo;
      parents.emplace_back(indent, std::move(full));
    } else if (value.front() == '[' && bracketBalance(value) > 0) {
      openKey = std::move(full);
      openValue = std::string(value);
      openLine = lineNo;
    } else {
      define(full, std::string(value), lineNo);
    }
  }
  if (!openKey.empty())
    fail(openLine, inQuotes(openKey) + ": list not closed with ']' before the end of the text");
  return out;
}

std::optional<std::string> SimpleYaml::raw(const std::string& key) const {
  const auto it = values_.find(key);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::optional<std::string> SimpleYaml::text(const std::string& key) const {
  const auto it = values_.find(key);
  if (it == values_.end()) return std::nullopt;
  std::string_view v = it->second;
  if (!v.empty() && v.front() == '!') {  // "!!str value"
    const size_t blank = v.find(' ');
    v = blank == std::string_view::npos ? std::string_view{} : trim(v.substr(blank));
  }
  return std::string(unquoted(v));
}

std::optional<std::vector<std::string>> SimpleYaml::list(const std::string& key) const {
  const auto it = values_.find(key);
  if (it == values_.end()) return std::nullopt;
  const std::string_view v = trim(it->second);
  if (v.size() < 2 || v.front() != '[' || v.back() != ']') return std::nullopt;
  const std::string_view inner = trim(v.substr(1, v.size() - 2));
  std::vector<std::string> items;
  if (inner.empty()) return items;
  int depth = 0;
  char quote = 0;
  size_t start = 0;
  for (size_t i = 0; i < inner.size(); ++i) {
    const char c = inner[i];
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[') {
      ++depth;
    } else if (c == ']') {
      --depth;
    } else if (c == ',' && depth == 0) {
      items.emplace_back(trim(inner.substr(start, i - start)));
      start = i + 1;
    }
  }
  items.emplace_back(trim(inner.substr(start)));
  return items;
}

std::vector<std::string> SimpleYaml::keys() const {
  std::vector<std::string> out;
  for (const auto& [key, value] : values_) out.push_back(key);
  return out;
}

}  // namespace vantage
