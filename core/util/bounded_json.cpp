#include "core/util/bounded_json.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "core/util/json_pointer.h"
#include "core/util/message_text.h"

namespace vantage {

namespace {

using json = nlohmann::json;

// A SAX handler that builds the document like nlohmann's own DOM parser, within the limits,
// and says where the first problem is as a JSON Pointer.
class DomBuilder : public nlohmann::json_sax<json> {
 public:
  DomBuilder(const JsonLimits& limits, JsonProblem& problem) : limits_(limits), problem_(problem) {}

  json root;
  bool failed() const { return failed_; }

  bool null() override { return put(json(nullptr)); }
  bool boolean(bool v) override { return put(json(v)); }
  bool number_integer(number_integer_t v) override { return put(json(v)); }
  bool number_unsigned(number_unsigned_t v) override { return put(json(v)); }
  bool number_float(number_float_t v, const string_t& text) override {
    if (!std::isfinite(v)) return fail(here(), "number " + quote(text) + " is out of range");
    return put(json(v));
  }
  bool string(string_t& v) override {
    if (v.size() > limits_.maxStringBytes) {
      return fail(here(), "string of " + std::to_string(v.size()) +
                              " bytes, more than the limit of " +
                              std::to_string(limits_.maxStringBytes));
    }
    return put(json(std::move(v)));
  }
  bool binary(binary_t&) override { return fail(here(), "binary values are not JSON"); }
  bool start_object(std::size_t) override { return open(json::object()); }
  bool start_array(std::size_t) override { return open(json::array()); }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }
  bool key(string_t& k) override {
    if (k.size() > limits_.maxKeyBytes) {
      return fail(here(), "key of " + std::to_string(k.size()) + " bytes, more than the limit of " +
                              std::to_string(limits_.maxKeyBytes));
    }
    if (stack_.back()->contains(k)) {
      problem_.duplicateKey = k;
      return fail(child(pointer(), k), "duplicate key (each key may appear once per object)");
    }
    key_ = std::move(k);
    haveKey_ = true;
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& e) override {
    // "[json.exception.parse_error.101] parse error at line 1, column 9: ..." without the tag.
    std::string message = e.what();
    const size_t tag = message.find("] ");
    if (message.compare(0, 1, "[") == 0 && tag != std::string::npos) message.erase(0, tag + 2);
    return fail(here(), "invalid JSON: " + printable(message, 300));
  }

 private:
  // The pointer of the innermost open container.
  std::string pointer() const {
    std::string p;
    for (size_t i = 1; i < tokens_.size(); ++i) p += "/" + escapeToken(tokens_[i]);
    return p;
  }
  // The token of the value the parser reads next.
  std::string nextToken() const {
    const json& top = *stack_.back();
    return top.is_array() ? std::to_string(top.size()) : key_;
  }
  // Where the parser is: the value it reads next, or the object whose next key it reads.
  std::string here() const {
    if (stack_.empty()) return "";
    if (stack_.back()->is_object() && !haveKey_) return pointer();
    return child(pointer(), nextToken());
  }

  bool fail(std::string pointer, std::string message) {
    if (!failed_) {
      problem_.pointer = std::move(pointer);
      problem_.message = std::move(message);
    }
    failed_ = true;
    return false;
  }

  json* insert(json&& v) {
    if (stack_.empty()) {
      root = std::move(v);
      return &root;
    }
    json& top = *stack_.back();
    if (top.is_array()) {
      top.push_back(std::move(v));
      return &top.back();
    }
    haveKey_ = false;
    return &top.emplace(key_, std::move(v)).first.value();
  }
  bool count() {
    if (++values_ <= limits_.maxValues) return true;
    return fail(here(), "more than " + std::to_string(limits_.maxValues) + " JSON values");
  }
  bool put(json&& v) {
    if (!count()) return false;
    insert(std::move(v));
    return true;
  }
  bool open(json&& container) {
    if (stack_.size() >= static_cast<size_t>(limits_.maxDepth)) {
      return fail(here(), "nested deeper than " + std::to_string(limits_.maxDepth) + " levels");
    }
    if (!count()) return false;
    std::string token = stack_.empty() ? "" : nextToken();
    stack_.push_back(insert(std::move(container)));
    tokens_.push_back(std::move(token));
    return true;
  }
  bool close() {
    stack_.pop_back();
    tokens_.pop_back();
    return true;
  }

  const JsonLimits& limits_;
  JsonProblem& problem_;
  std::vector<json*> stack_;  // open containers; each is the last value of its parent
  std::vector<std::string> tokens_;
  std::string key_;
  bool haveKey_ = false;  // key_ names the next value of the innermost object
  size_t values_ = 0;
  bool failed_ = false;
};

}  // namespace

std::optional<nlohmann::json> parseJsonBounded(std::string_view text, const JsonLimits& limits,
                                               JsonProblem* problem) {
  JsonProblem local;
  JsonProblem& p = problem ? *problem : local;
  p = {};
  if (text.size() > limits.maxBytes) {
    p.message = "the document is " + std::to_string(text.size()) +
                " bytes, more than the limit of " + std::to_string(limits.maxBytes);
    return std::nullopt;
  }
  DomBuilder builder(limits, p);
  const bool ok = json::sax_parse(text.begin(), text.end(), &builder);
  if (!ok && !builder.failed()) p.message = "invalid JSON";
  if (!ok || builder.failed()) return std::nullopt;
  return std::move(builder.root);
}

}  // namespace vantage
